"""CleanRL-style PPO on ``gymnasium.make_vec("RsmaMec-v0")``: one file, plain torch, no TorchRL.

    python examples/ppo_vector_env.py --num-envs 64 --total-timesteps 200000
    python examples/ppo_vector_env.py --family scarce        # RsmaMec-scarce-v0, then scored on its held-out layouts
    python examples/ppo_vector_env.py --family scarce --save cleanrl-ppo-1m --total-timesteps 1000000

The vector env steps all copies in one batched call, so a rollout of 64 x 100 steps costs about as
much as a handful of single-env steps. The policy is one categorical per action branch
(``MultiDiscrete``); advantages are GAE; the update is the clipped PPO objective. The vector env
autoresets on the next step (gymnasium's NEXT_STEP mode): that step's action is ignored, so it is
left out of the update. Prints the mean
episode return every iteration and, at the end, the mean return of the last iteration's episodes. With
``--family`` it trains on that benchmark family's env (``RsmaMec-<family>-v0``, new layouts every episode) and
then scores its greedy policy on the family's held-out layouts (``rsma_torchrl.benchmark.score_gym``); ``--save
NAME`` writes those scores as a leaderboard entry (from a clean checkout), its training cost the training's wall time.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
import torch
from torch import nn

from rsma_torchrl.benchmark import gym_id, save_scores, score_gym
from rsma_torchrl.envs import GYM_ID


def parse_args() -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--num-envs", type=int, default=64)
    p.add_argument("--num-steps", type=int, default=100, help="rollout steps per env per iteration")
    p.add_argument("--total-timesteps", type=int, default=200_000)
    p.add_argument("--num-slots", type=int, default=100, help="episode length of the scenario (not with --family)")
    p.add_argument("--family", help="a benchmark family: train on RsmaMec-<family>-v0, score on its held-out layouts")
    p.add_argument("--save", metavar="NAME", help="with --family: save the scores as leaderboard entry NAME")
    p.add_argument("--lr", type=float, default=3e-4)
    p.add_argument("--gamma", type=float, default=0.95)
    p.add_argument("--gae-lambda", type=float, default=0.95)
    p.add_argument("--epochs", type=int, default=4)
    p.add_argument("--minibatches", type=int, default=4)
    p.add_argument("--clip", type=float, default=0.2)
    p.add_argument("--ent-coef", type=float, default=0.01)
    p.add_argument("--seed", type=int, default=0)
    return p.parse_args()


class Agent(nn.Module):
    """Shared-nothing MLPs: a value head and the concatenated logits of every branch."""

    def __init__(self, obs_dim: int, nvec: np.ndarray) -> None:
        super().__init__()
        self.nvec = [int(n) for n in nvec]
        self.critic = nn.Sequential(nn.Linear(obs_dim, 128), nn.Tanh(), nn.Linear(128, 128), nn.Tanh(),
                                    nn.Linear(128, 1))
        self.actor = nn.Sequential(nn.Linear(obs_dim, 128), nn.Tanh(), nn.Linear(128, 128), nn.Tanh(),
                                   nn.Linear(128, sum(self.nvec)))

    def value(self, obs: torch.Tensor) -> torch.Tensor:
        return self.critic(obs).squeeze(-1)

    def act(self, obs: torch.Tensor, action: torch.Tensor | None = None):
        branches = [torch.distributions.Categorical(logits=logits)
                    for logits in self.actor(obs).split(self.nvec, dim=-1)]
        if action is None:
            action = torch.stack([b.sample() for b in branches], dim=-1)
        log_prob = torch.stack([b.log_prob(a) for b, a in zip(branches, action.unbind(-1))], dim=-1).sum(-1)
        entropy = torch.stack([b.entropy() for b in branches], dim=-1).sum(-1)
        return action, log_prob, entropy, self.value(obs)

    def greedy(self, obs: np.ndarray) -> np.ndarray:
        """The most likely option of each branch: the deterministic policy that is scored."""
        with torch.no_grad():
            logits = self.actor(torch.as_tensor(obs, dtype=torch.float32))
        return np.array([int(branch.argmax()) for branch in logits.split(self.nvec, dim=-1)])


def main() -> float:
    args = parse_args()
    if args.save and not args.family:
        raise SystemExit("error: --save needs --family: the family whose held-out layouts are scored")
    torch.manual_seed(args.seed)
    if args.family:
        envs = gym.make_vec(gym_id(args.family), num_envs=args.num_envs, vectorization_mode="vector_entry_point")
    else:
        envs = gym.make_vec(GYM_ID, num_envs=args.num_envs, vectorization_mode="vector_entry_point",
                            num_slots=args.num_slots)
    agent = Agent(envs.single_observation_space.shape[0], envs.single_action_space.nvec)
    optimizer = torch.optim.Adam(agent.parameters(), lr=args.lr, eps=1e-5)
    n, e = args.num_steps, args.num_envs
    obs_buf = torch.zeros(n, e, envs.single_observation_space.shape[0])
    act_buf = torch.zeros(n, e, len(envs.single_action_space.nvec), dtype=torch.long)
    logp_buf, rew_buf, done_buf, val_buf = (torch.zeros(n, e) for _ in range(4))
    obs, _ = envs.reset(seed=args.seed)
    obs, done = torch.as_tensor(obs), torch.zeros(e)
    episode_return, finished = np.zeros(e), []
    start, iterations = time.perf_counter(), max(1, args.total_timesteps // (n * e))
    for iteration in range(iterations):
        finished = []
        for t in range(n):
            obs_buf[t], done_buf[t] = obs, done
            with torch.no_grad():
                action, logp, _, value = agent.act(obs)
            act_buf[t], logp_buf[t], val_buf[t] = action, logp, value
            next_obs, reward, terminated, truncated, _ = envs.step(action.numpy())
            rew_buf[t] = torch.as_tensor(reward, dtype=torch.float32)
            episode_return += reward
            ended = terminated | truncated
            finished += episode_return[ended].tolist()
            episode_return[ended] = 0.0
            obs, done = torch.as_tensor(next_obs), torch.as_tensor(ended, dtype=torch.float32)
        with torch.no_grad():  # GAE; a NEXT_STEP autoreset step (reward 0) follows every episode end
            advantages, last = torch.zeros(n, e), torch.zeros(e)
            next_value = agent.value(obs)
            for t in reversed(range(n)):
                not_done = 1.0 - (done if t == n - 1 else done_buf[t + 1])
                following = next_value if t == n - 1 else val_buf[t + 1]
                delta = rew_buf[t] + args.gamma * following * not_done - val_buf[t]
                last = delta + args.gamma * args.gae_lambda * not_done * last
                advantages[t] = last
            returns = advantages + val_buf
        flat = [x.reshape(n * e, *x.shape[2:]) for x in (obs_buf, act_buf, logp_buf, advantages, returns)]
        real = (done_buf.reshape(-1) == 0).nonzero().squeeze(-1)  # drop the autoreset steps (action ignored)
        for _ in range(args.epochs):
            for idx in real[torch.randperm(len(real))].chunk(args.minibatches):
                b_obs, b_act, b_logp, b_adv, b_ret = (x[idx] for x in flat)
                _, logp, entropy, value = agent.act(b_obs, b_act)
                ratio = (logp - b_logp).exp()
                b_adv = (b_adv - b_adv.mean()) / (b_adv.std() + 1e-8)
                policy_loss = -torch.min(ratio * b_adv, ratio.clamp(1 - args.clip, 1 + args.clip) * b_adv).mean()
                loss = policy_loss + 0.5 * (value - b_ret).square().mean() - args.ent_coef * entropy.mean()
                optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.parameters(), 0.5)
                optimizer.step()
        mean = float(np.mean(finished)) if finished else float("nan")
        steps = (iteration + 1) * n * e
        print(f"iteration {iteration + 1}/{iterations}: {steps} steps, mean episode return {mean:.1f}, "
              f"{steps / (time.perf_counter() - start):.0f} steps/s")
    training_s = time.perf_counter() - start
    print(f"final mean episode return {mean:.2f}")
    if args.family:
        rows = score_gym(agent.greedy, args.family)
        print(f"{args.family}: mean optimality {np.mean([r['optimality'] for r in rows]):.4f} on "
              f"{len(rows)} held-out layouts")
        if args.save:
            policy = (f"examples/ppo_vector_env.py on {gym_id(args.family)}, {steps} steps, {args.num_envs} envs, "
                      f"seed {args.seed}")
            print(save_scores([r | {"policy": policy} for r in rows], args.family, args.save, "one policy (RL)",
                              training_s / 60))
    return mean


if __name__ == "__main__":
    main()
