"""How far one Adam step of the discrete SAC actor loss moves each actor's logits, from its initialisation.

    python studies/actor_logit_step.py [--steps 20] [--batch 64]

Adam moves every parameter by about the learning rate per step whatever the gradient's size, so how far the
logits move per step is set by how strongly they depend on the parameters. The diffusion actor's logits are
z_0 of a chain that scales z_T by up to 1 / sqrt(nu_bar_T) = 12.5; at the same learning rate they move about
ten times as far as the MLP actor's. Each row trains one actor (critics fixed at their initialisation) on a
batch of the default scenario's states and prints, with the chain's noise fixed: the mean |logit| and the
policy entropy at the start, and the mean |change of a logit| of the first step and of steps 2..N.
"""

from __future__ import annotations

import argparse

import torch
from torchrl.envs.utils import ExplorationType, set_exploration_type

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.objectives import make_gdrs
from rsma_torchrl.objectives.configs import DiffusionActorConfig, MlpActorConfig, OptimConfig
from rsma_torchrl.trainers.builders import seed_everything

CHAIN = dict(denoising_steps=5, loss_noise="fixed")  # the screen's chain, as first measured
CONFIGURATIONS = {  # name -> make_gdrs keyword arguments
    "MLP actor, lr 5e-4": dict(actor=MlpActorConfig()),
    "diffusion, lr 5e-4": dict(actor=DiffusionActorConfig(**CHAIN)),
    "diffusion, lr 5e-5": dict(actor=DiffusionActorConfig(**CHAIN), optim=OptimConfig(lr_actor=5e-5)),
    "diffusion, logit_scale 0.04, lr 5e-4": dict(actor=DiffusionActorConfig(**CHAIN, logit_scale=0.04)),
    "diffusion, fixed logit_scale 0.1, lr 5e-4": dict(actor=DiffusionActorConfig(**CHAIN, logit_scale=0.1,
                                                                                 learn_logit_scale=False)),
}


def branch_entropy(logits: torch.Tensor, nvec: tuple[int, ...]) -> torch.Tensor:
    """The factorised policy's entropy per state: the sum of its branches' categorical entropies."""
    parts = logits.split(list(nvec), dim=-1)
    return sum(torch.distributions.Categorical(logits=part).entropy() for part in parts)


def logit_moves(agent, states, steps: int) -> tuple[torch.Tensor, list[float]]:
    """The actor's logits on ``states`` at the start (fixed chain noise) and the mean |change| of a logit at
    each of ``steps`` Adam steps of its SAC actor loss."""
    def logits() -> torch.Tensor:
        with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
            return agent.loss.actor_network(states.clone())["logits"]

    before = start = logits()
    moves = []
    for _ in range(steps):
        agent.optimizers["actor"].zero_grad()
        agent.loss(states.clone())["loss_actor"].mean().backward()
        agent.optimizers["actor"].step()
        after = logits()
        moves.append((after - before).abs().mean().item())
        before = after
    return start, moves


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--steps", type=int, default=20, help="Adam steps per actor")
    parser.add_argument("--batch", type=int, default=64, help="states in the batch")
    args = parser.parse_args()
    seed_everything(0)
    env = RsmaMecEnv(ScenarioConfig(), batch_size=args.batch, seed=0)
    states = env.rollout(3, break_when_any_done=False)[:, -1]
    nvec = tuple(env.action_branches.nvec)
    print("| actor | mean abs logit at start | entropy at start (nats) | mean abs logit change, step 1 | steps 2.. |")
    print("|---|---|---|---|---|")
    for name, kwargs in CONFIGURATIONS.items():
        seed_everything(1)
        start, moves = logit_moves(make_gdrs(env, **kwargs), states, args.steps)
        rest = sum(moves[1:]) / max(len(moves) - 1, 1)
        print(f"| {name} | {start.abs().mean().item():.2f} | {branch_entropy(start, nvec).mean().item():.2f} "
              f"| {moves[0]:.3f} | {rest:.3f} |")


if __name__ == "__main__":
    main()
