"""A trained agent measured against the exact DP of its layout: where the gap to the optimum comes from.

On a set of transitions (states from the replay buffer, or from the optimum's own path) it gives
(a) the critic against the exact action value Q*_n(s, a) = r(s, a) + gamma V*_{n+1}(s') of backward
induction with the agent's discount, (b) how often the policy's mode picks the optimum's option in each
branch, (c) the policy's entropy, (e) for the diffusion actor with the paper's tanh of its noise estimate,
how much of that tanh is saturated; and on the agent's own evaluation episode, (d) the return it loses in
each branch: the episode replayed with that one branch taken from the optimum's policy.

The action value is exact because the slot reward and the next state depend only on the UAV position,
the slot and the action (the C2 penalty of the last slot aside, which the DP ignores, see
``solvers.dynamic_programming``); the transition's own reward is r(s, a). SAC's critics learn the soft
value, which adds the discounted entropy bonus alpha H to Q*: a positive bias of that size is expected.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.envs.utils import ExplorationType, set_exploration_type

from rsma_torchrl.envs.action_space import (
    ALTITUDE_BRANCH,
    CLIMB_DELTA,
    MOVE_BRANCH,
    ActionBranches,
    offload_branches,
    power_branches,
)
from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.physics.slot import GroundTerminals
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.modules.diffusion import TANH_SATURATION, ReverseDiffusion
from rsma_torchrl.objectives.agent import Agent
from rsma_torchrl.solvers.allocation import AllocationTable
from rsma_torchrl.solvers.dynamic_programming import DPSolution, index_action, solve
from rsma_torchrl.solvers.optimum import cached_allocation_table
from rsma_torchrl.solvers.policies import TablePolicy, flat_state
from rsma_torchrl.solvers.solvability import solvable
from rsma_torchrl.trainers.builders import make_agent, make_env, make_eval_env
from rsma_torchrl.trainers.checkpoint import CheckpointError, read_checkpoint
from rsma_torchrl.trainers.evaluation import evaluate
from rsma_torchrl.trainers.member_outputs import member_dirs
from rsma_torchrl.trainers.training_config import TrainingConfig


@dataclass
class DPReference:
    """The DP of one layout: the optimum's policy (undiscounted, what optimality measures) and the values
    under the agent's discount (for Q*)."""

    cfg: ScenarioConfig
    table: AllocationTable
    optimal: DPSolution
    discounted: DPSolution

    @property
    def gamma(self) -> float:
        return self.discounted.discount


def dp_reference(cfg: ScenarioConfig, terminals: GroundTerminals, gamma: float) -> DPReference:
    """Solve both DPs of one placement (terminals of one env), with the allocation table from the disk cache."""
    table = cached_allocation_table(cfg, terminals)
    return DPReference(cfg, table, solve(cfg, table, 1.0), solve(cfg, table, gamma))


def optimal_actions(ref: DPReference, uav_position: torch.Tensor, slot: torch.Tensor) -> torch.Tensor:
    """The optimum's index action [..., 3 + 2K] at UAV positions [..., 3] (m) and slots [..., 1]."""
    state = flat_state(ref.cfg, uav_position.cpu())
    n = slot.squeeze(-1).cpu().clamp(max=ref.cfg.num_slots - 1)
    return index_action(ref.cfg, ref.table, ref.optimal.model, state, ref.optimal.policy[n, state].long())


def q_star(ref: DPReference, transitions: TensorDictBase) -> torch.Tensor:
    """Q*_n(s, a) [B] of each transition's (state, action): its one-step reward r(s, a) plus gamma V*_{n+1} of
    the position the action's move reaches (V*_N = 0 ends the episode). An n-step row keeps its one-step
    reward in ("next", "original_reward")."""
    cfg, model = ref.cfg, ref.discounted.model
    next_keys = transitions["next"].keys()
    reward = transitions["next", "original_reward" if "original_reward" in next_keys else "reward"]
    index = ActionBranches.from_config(cfg).decode(transitions["action"]).cpu()
    state = flat_state(cfg, transitions["uav_position"].cpu())
    reached = model.next_state[index[:, MOVE_BRANCH] * len(CLIMB_DELTA) + index[:, ALTITUDE_BRANCH], state]
    slot = (transitions["slot"].squeeze(-1).cpu() + 1).clamp(max=cfg.num_slots)
    return reward.squeeze(-1).cpu().double() + ref.gamma * ref.discounted.values[slot, reached]


def v_star(ref: DPReference, transitions: TensorDictBase) -> torch.Tensor:
    """V*_n(s) [B] of each transition's state under the agent's discount."""
    state = flat_state(ref.cfg, transitions["uav_position"].cpu())
    return ref.discounted.values[transitions["slot"].squeeze(-1).cpu(), state]


def critic_values(agent: Agent, transitions: TensorDictBase) -> tuple[str, torch.Tensor] | None:
    """What the agent's critic says of the transitions (``objectives.critics``): ('Q', SAC's critics combined as
    its loss combines them or DQN's Q(s, a)) or ('V', PPO's state value); each [B]."""
    critic, observation = agent.critic, transitions.select("observation")
    if critic is None:
        return None
    if critic.kind == "Q":
        return "Q", critic.action_value(observation, transitions["action"])
    return "V", critic.state_value(observation)


def critic_greedy(agent: Agent, transitions: TensorDictBase, nvec: tuple[int, ...], optimal: torch.Tensor
                  ) -> torch.Tensor | None:
    """The option [B, branches] the critic values most in each branch with the other branches at the optimum's
    index action ``optimal`` [B, branches] (SAC's critics combined per option as its loss combines them).
    Where the critic's Q is a sum over branches the others do not matter and this is its greedy joint action.
    Where it misses the optimum's option, the critic misleads the actor; where the policy's mode alone misses
    it, the actor does not follow the critic. None for PPO."""
    if agent.critic is None or agent.critic.kind != "Q":
        return None
    onehot = torch.cat([torch.nn.functional.one_hot(optimal[:, b], n) for b, n in enumerate(nvec)], dim=-1)
    values = agent.critic.conditional_option_values(transitions.select("observation"), onehot)
    return torch.stack([part.argmax(-1) for part in values.split(list(nvec), dim=-1)], dim=-1)


def policy_modes(agent: Agent, transitions: TensorDictBase, env: RsmaMecEnv) -> torch.Tensor:
    """The index action [B, 3 + 2K] the agent's deterministic policy takes in each transition's state."""
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        out = agent.eval_policy(transitions.select(*env.observation_spec.keys()).clone())
    return env.action_branches.decode(out["action"]).cpu()


def policy_entropy(agent: Agent, transitions: TensorDictBase) -> torch.Tensor | None:
    """The entropy [B] (nats, summed over branches) of a stochastic policy in each state; None for DQN."""
    policy = agent.collect_policy
    if not hasattr(policy, "get_dist"):
        return None
    with torch.no_grad(), set_exploration_type(ExplorationType.RANDOM):
        return policy.get_dist(transitions.select("observation").clone()).entropy().cpu().double()


def chain_saturation(agent: Agent, transitions: TensorDictBase) -> dict[str, float] | None:
    """(e) The denoiser's outputs x over every step of the chain in the transitions' states (the chain's
    evaluation noise): the fraction where tanh'(x) < 0.02, which cuts the actor loss's gradient through them
    50-fold or more, and the median |x|; None unless the actor is a diffusion chain with ``eps_tanh``."""
    chains = [m for m in agent.eval_policy.modules() if isinstance(m, ReverseDiffusion) and m.eps_tanh]
    if not chains:
        return None
    outputs: list[torch.Tensor] = []
    hook = chains[0].denoiser.out.register_forward_hook(lambda module, args, out: outputs.append(out.detach()))
    try:
        with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
            agent.eval_policy(transitions.select("observation").clone())
    finally:
        hook.remove()
    size = torch.cat([out.flatten() for out in outputs]).abs()
    return {"saturated": float((size > TANH_SATURATION).float().mean()), "median_abs_input": float(size.median())}


def branch_agreement(cfg: ScenarioConfig, names: tuple[str, ...], modes: torch.Tensor, optimal: torch.Tensor
                     ) -> dict[str, float]:
    """The fraction of states where the mode picks the optimum's option, per branch; a GT's power branch
    counts only where the optimum offloads that GT (a local GT's power is never transmitted)."""
    agree = modes == optimal
    mask = torch.ones_like(agree)
    mask[:, power_branches(cfg.num_gts)] = optimal[:, offload_branches(cfg.num_gts)] == 1
    return {name: float(agree[:, b][mask[:, b]].float().mean()) if mask[:, b].any() else float("nan")
            for b, name in enumerate(names)}


def transition_diagnosis(agent: Agent, env: RsmaMecEnv, ref: DPReference, transitions: TensorDictBase) -> dict:
    """(a) critic bias and RMSE against Q* (or V*), (b) per-branch agreement of the policy's mode and of the
    critic's greedy action with the optimum's, (c) mean entropy, (e) the chain's tanh saturation on [B]
    transitions."""
    result: dict = {"states": transitions.shape[0]}
    nvec = env.action_branches.nvec
    critic = critic_values(agent, transitions)
    if critic is not None:
        kind, value = critic
        target = q_star(ref, transitions) if kind == "Q" else v_star(ref, transitions)
        error = value - target
        result["critic"] = {"kind": kind, "bias": float(error.mean()), "rmse": float(error.pow(2).mean().sqrt()),
                            "target_mean": float(target.mean())}
    optimal = optimal_actions(ref, transitions["uav_position"], transitions["slot"])
    result["agreement"] = branch_agreement(ref.cfg, env.action_branches.names, policy_modes(agent, transitions, env),
                                           optimal)
    greedy = critic_greedy(agent, transitions, nvec, optimal)
    if greedy is not None:
        result["critic_agreement"] = branch_agreement(ref.cfg, env.action_branches.names, greedy, optimal)
    entropy = policy_entropy(agent, transitions)
    result["entropy"] = None if entropy is None else float(entropy.mean())
    result["saturation"] = chain_saturation(agent, transitions)
    return result


class BranchFromOptimum(TensorDictModuleBase):
    """The agent's deterministic action with one branch (``branch``) replaced by the optimum's option there."""

    in_keys = ["observation", "uav_position", "slot"]
    out_keys = ["action"]

    def __init__(self, policy: TensorDictModuleBase, env: RsmaMecEnv, ref: DPReference, branch: int) -> None:
        super().__init__()
        self.policy, self.env, self.ref, self.branch = policy, env, ref, branch

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        index = self.env.action_branches.decode(self.policy(tensordict)["action"])
        optimal = optimal_actions(self.ref, tensordict["uav_position"], tensordict["slot"]).to(index.device)
        index[..., self.branch] = optimal[..., self.branch]
        return tensordict.set("action", self.env.action_branches.encode(index))


def optimal_path(env: RsmaMecEnv, ref: DPReference) -> TensorDictBase:
    """The optimum's own episode in ``env`` (one copy): its N transitions."""
    policy = TablePolicy(ref.cfg, ref.table, ref.optimal.model, ref.optimal.policy)
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        return env.rollout(ref.cfg.num_slots, policy, break_when_any_done=False)[0]


def return_lost_per_branch(agent: Agent, env: RsmaMecEnv, ref: DPReference) -> dict[str, float]:
    """(d) For each branch, the return the agent's evaluation episodes (one per copy of ``env``, all on the
    layout of ``ref``) gain on average when that branch alone follows the optimum's policy (the return the
    agent's own choices in it lose); ``agent`` is their mean return."""
    base = evaluate(agent.eval_policy, env)[0]["return"]
    lost = {"agent": base}
    for b, name in enumerate(env.action_branches.names):
        lost[name] = evaluate(BranchFromOptimum(agent.eval_policy, env, ref, b), env)[0]["return"] - base
    return lost


@dataclass
class MemberRun:
    """One trained agent of a run directory: where it writes, its checkpoint and its replay rows (or None)."""

    directory: Path
    checkpoint: dict
    replay: TensorDictBase | None


def _replay_rows(saved: dict, member: int) -> TensorDictBase | None:
    """Member ``member``'s transitions [N] of a checkpoint's replay rows [N, P] (None without a buffer)."""
    state = saved.get("buffer")
    if not state or not state["num_rows"]:
        return None
    return TensorDict(state["rows"], batch_size=state["batch_shape"])[:, member]


def population_checkpoint(member_dir: Path, saved: dict) -> dict:
    """The population checkpoint that a member's weights-only copy ``saved`` was written with: the one in the
    member directory's parent, where the population writes it (so a moved or copied run directory reads its
    own), else the path the copy recorded; refused if it is of another episode than the copy."""
    path = member_dir.parent / "checkpoint.pt"
    population = read_checkpoint(path if path.is_file() else saved["member_of"])
    if population["counters"]["episodes"] != saved["counters"]["episodes"]:
        raise CheckpointError(f"checkpoint {str(member_dir / 'checkpoint.pt')!r} is invalid for the diagnosis: it "
                              f"is of episode {saved['counters']['episodes']}, its population's checkpoint of "
                              f"episode {population['counters']['episodes']}")
    return population


def member_runs(run_dir: Path) -> list[MemberRun]:
    """The agents of a run: a single run, every member of a population's run directory, or one member's
    directory (its replay rows come from the population's checkpoint)."""
    saved = read_checkpoint(run_dir / "checkpoint.pt")
    if "member_of" in saved:
        return [MemberRun(run_dir, saved, _replay_rows(population_checkpoint(run_dir, saved), saved["member"]))]
    population = saved["config"].get("population", 1)
    if population == 1:
        return [MemberRun(run_dir, saved, _replay_rows(saved, 0))]
    return [MemberRun(directory, read_checkpoint(directory / "checkpoint.pt"), _replay_rows(saved, i))
            for i, directory in enumerate(member_dirs(run_dir, population))]


def _check_diagnosable(config: TrainingConfig) -> None:
    if config.env.random_layouts:
        raise ValueError("env.layout='random' is invalid for the diagnosis: it compares with the DP of one fixed "
                         "layout; diagnose a run trained with env.layout=fixed or explicit")
    if not solvable(config.env):
        raise ValueError(f"env.decoding={config.env.decoding!r} is invalid for the diagnosis: the DP needs a "
                         "deterministic decoding order, 'priority', 'gain' or 'optimal' (exact only for few GTs)")
    if config.allocation == "exact":
        raise ValueError("allocation='exact' is invalid for the diagnosis: it scores every branch of the agent's "
                         "action, and such a run's env solves the offloading and powers itself; diagnose a run "
                         "trained with allocation=agent")


def evenly_spaced(rows: TensorDictBase | None, count: int) -> TensorDictBase | None:
    """``count`` rows spread evenly over ``rows`` (all of them if fewer), None for None."""
    if rows is None:
        return None
    return rows[torch.linspace(0, rows.shape[0] - 1, min(count, rows.shape[0])).long()]


def diagnose_member(member: MemberRun, replay_states: int = 4096, mode_draws: int | None = None) -> dict:
    """The diagnosis of one agent: (a)-(c) on the optimum's path and on replay states for its final weights and
    every snapshot (``checkpoint.snapshots``), and (d) for its final weights on the run's own evaluation envs
    (``eval.episodes`` copies, the chain noise of its evaluations: the agent's return is its eval.json's).
    ``mode_draws`` replaces the run's ``eval.mode_draws`` (a diffusion actor's deterministic action as its mode
    over that many chain runs), for (b) and (d)."""
    config = TrainingConfig.of(member.checkpoint["config"])
    _check_diagnosable(config)
    if mode_draws is not None:
        config = config.replace(eval=dataclasses.replace(config.eval, mode_draws=mode_draws))
    env = make_env(config, 1, config.effective_env_seed)
    agent = make_agent(config, env)
    ref = dp_reference(env.config, GroundTerminals(*(value[0] for value in env.terminals)), config.optim.gamma)
    sources = {"dp_path": optimal_path(env, ref), "replay": evenly_spaced(member.replay, replay_states)}
    sources = {name: rows for name, rows in sources.items() if rows is not None}
    optimum = float(sources["dp_path"]["next", "reward"].sum())
    weights = [(int(path.stem.split("_")[1]), read_checkpoint(path)["agent_state"])
               for path in sorted((member.directory / "snapshots").glob("episode_*.pt"))]
    final_episodes = member.checkpoint["counters"]["episodes"]
    if not weights or weights[-1][0] != final_episodes:
        weights.append((final_episodes, member.checkpoint["agent_state"]))
    over_training = []
    for episodes, state in weights:
        agent.load_weights(state)
        over_training.append({"episodes": episodes, **{name: transition_diagnosis(agent, env, ref, rows)
                                                       for name, rows in sources.items()}})
    lost = return_lost_per_branch(agent, make_eval_env(config), ref)
    agent_return = lost.pop("agent")
    return {"agent": agent.name, "seed": config.seed, "env_seed": config.effective_env_seed,
            "episodes": final_episodes, "gamma": ref.gamma, "mode_draws": config.eval.mode_draws, "optimum": optimum,
            "return": agent_return, "optimality": agent_return / optimum, "return_lost": lost,
            "final": over_training[-1], "over_training": over_training}
