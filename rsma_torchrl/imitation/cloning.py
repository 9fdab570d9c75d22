"""Behaviour cloning and DAgger with the exact DP as the expert: one policy for every layout of a scenario.

The demonstrations are the DP's optimal episodes on the demonstration layouts; each DAgger round runs the policy on
the same layouts and adds every state it visits with the DP's optimal action there (the DP has the optimal action
of every (slot, position) of a layout, not only of its own path). The policy is judged after cloning and after
every round on the held-out layouts, each against its own optimum. With validation layouts (``validation`` > 0) the
run keeps the stage best there, judged on layouts disjoint from both, so the held-out score stays unbiased.
"""

from __future__ import annotations

import copy
import time
from collections.abc import Callable
from dataclasses import dataclass

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModule, TensorDictModuleBase
from torchrl.data import LazyTensorStorage, ReplayBuffer

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.imitation.config import ImitationConfig
from rsma_torchrl.imitation.demonstrations import (
    episodes,
    expert_labels,
    layout_policies,
    layouts_env,
    layouts_placements,
)
from rsma_torchrl.objectives.configs import ActorConfig, DiffusionActorConfig
from rsma_torchrl.objectives.evaluation_policy import EvaluationPolicy
from rsma_torchrl.objectives.imitation import FactorizedBCLoss
from rsma_torchrl.objectives.policies import check_shared, shared_policies
from rsma_torchrl.solvers.parallel import solve_tables
from rsma_torchrl.trainers.evaluation import eval_optima, evaluate, per_episode
from rsma_torchrl.trainers.run_result import ImitationCosts, ImitationStage, LayoutValues, RunResult

DEMONSTRATION_KEYS = ("observation", "action")  # what a demonstration row holds for cloning


@dataclass(frozen=True)
class Imitation:
    """What ``imitate`` learned: the policy (the kept stage's) and its deterministic evaluation policy, the curve
    (one row per stage: cloning, then each DAgger round), the held-out layouts and what the run cost."""

    policy: TensorDictModule
    acting: TensorDictModuleBase
    curve: list[dict]
    held_out_seeds: tuple[int, ...]
    costs: ImitationCosts
    wall_s: float

    def result(self, agent: str) -> RunResult:
        """The run's eval.json: the kept stage's held-out optimality (mean and worst layout), per layout and per
        stage, and the costs."""
        kept = self.curve[self.costs.kept_stage]
        return RunResult(agent, self.wall_s, {"optimality": kept["optimality"],
                                              "optimality_worst": kept["optimality_worst"]},
                         held_out=LayoutValues(self.held_out_seeds, self.costs.kept.values), imitation=self.costs)


@dataclass
class _Part:
    """One scenario of the run (one K of a mix): its demonstration layouts' env and expert, its held-out and
    validation layouts with their optima, its buffer, and the shared policy acting at its K."""

    env: RsmaMecEnv
    expert: TensorDictModuleBase
    demonstrations: TensorDictBase
    held_out: RsmaMecEnv
    optima: torch.Tensor
    validation: RsmaMecEnv | None
    validation_optima: torch.Tensor | None
    buffer: ReplayBuffer | None = None
    policy: TensorDictModule | None = None
    acting: TensorDictModuleBase | None = None


def imitate(scenario: ScenarioConfig, actor: ActorConfig, config: ImitationConfig, seed: int, mish: str = "fast",
            log: Callable[[dict], None] = print, processes: int = 1, ray_address: str | None = None) -> Imitation:
    """Clone the DP's episodes, then run DAgger's rounds; keeps the last stage, or the best on the validation
    layouts. With ``config.num_gts`` or ``config.families`` (a mix of K or of scenarios, the set actor) every
    scenario is a part with its own layouts, expert and buffer; a gradient step averages one batch of each part's,
    and the held-out score is the parts' mean.
    With ``processes`` > 1 (or a Ray cluster's ``ray_address``) the DP experts and the held-out and validation
    layouts' allocation tables are solved side by side (``solvers.parallel``); the results are the same."""
    torch.manual_seed(seed)
    start = time.perf_counter()
    labelled = config.scenarios(scenario)
    scenarios = list(labelled.values())
    envs = [layouts_env(cfg, config.demonstration_seeds) for cfg in scenarios]
    check_shared(envs, actor)
    if processes > 1 or ray_address is not None:  # the optima's tables, side by side (the experts' come below)
        solve_tables([job for cfg in scenarios for seeds in (config.held_out_seeds, config.validation_seeds)
                      for job in layouts_placements(cfg, seeds)], processes, ray_address)
    parts, solve_s = [], time.perf_counter() - start
    for cfg, env in zip(scenarios, envs):
        solving = time.perf_counter()
        expert = layout_policies("dp", cfg, config.demonstration_seeds, processes, ray_address)
        solve_s += time.perf_counter() - solving
        demonstrations = episodes(env, expert)
        held_out = layouts_env(cfg, config.held_out_seeds)
        optima = eval_optima(held_out)
        validation = layouts_env(cfg, config.validation_seeds) if config.validation else None
        parts.append(_Part(env, expert, demonstrations, held_out, optima, validation,
                           eval_optima(validation) if validation is not None else None))
    best = None  # (validation optimality, stage index, weights) of the best stage so far
    policies = shared_policies([part.env for part in parts], actor, mish=mish)
    losses = []
    for index, (part, policy) in enumerate(zip(parts, policies)):
        part.policy = policy
        part.acting = EvaluationPolicy(part.env, policy, noise_seed=actor.eval_seed
                                       if isinstance(actor, DiffusionActorConfig) else 0).policy
        losses.append(FactorizedBCLoss(policy))
        rows = part.demonstrations.numel() * (config.dagger_rounds + 1)
        part.buffer = ReplayBuffer(storage=LazyTensorStorage(rows), batch_size=config.batch_size,
                                   generator=torch.Generator().manual_seed(seed + index))
        part.buffer.extend(part.demonstrations.reshape(-1).select(*DEMONSTRATION_KEYS))
    policy = policies[0]
    optimizer = torch.optim.Adam(losses[0].parameters(), lr=config.lr)
    steps = 0

    def train(count: int) -> float:
        nonlocal steps
        value = float("nan")
        for _ in range(count):
            each = [loss(part.buffer.sample())["loss_bc"] for loss, part in zip(losses, parts)]
            bc = each[0] if len(each) == 1 else torch.stack(each).mean()
            optimizer.zero_grad(set_to_none=True)
            bc.backward()
            optimizer.step()
            steps += 1
            value = float(bc.detach())
        return value

    def judge(stage: str, round_index: int, bc: float) -> None:
        nonlocal best
        judged = [evaluate(part.acting, part.held_out, optima=part.optima) for part in parts]
        row = {"stage": stage, "round": round_index, "steps": steps,
               "samples": sum(len(part.buffer) for part in parts), "loss_bc": bc,
               "optimality": sum(m["optimality"] for m, _ in judged) / len(parts),
               "optimality_worst": min(m["optimality_worst"] for m, _ in judged), "wall_s": time.perf_counter() - start}
        if len(parts) > 1:
            row |= {f"optimality_{label}": m["optimality"] for label, (m, _) in zip(labelled, judged)}
        if config.validation:
            row["validation"] = sum(evaluate(part.acting, part.validation, optima=part.validation_optima)[0]
                                    ["optimality"] for part in parts) / len(parts)
            if best is None or row["validation"] > best[0]:
                best = (row["validation"], len(curve), copy.deepcopy(policy.state_dict()))
        curve.append(row)
        values = [per_episode(rollout, part.optima) for part, (_, rollout) in zip(parts, judged)]
        stages.append(ImitationStage(stage, round_index, steps,
                                     {k: tuple(v for each in values for v in each[k]) for k in values[0]}))
        log(row)

    curve, stages = [], []
    judge("clone", 0, train(config.bc_steps))
    for round_index in range(config.dagger_rounds):
        deterministic = config.deterministic_round(round_index)
        for part in parts:
            visited = episodes(part.env, part.acting if deterministic else part.policy, deterministic=deterministic)
            part.buffer.extend(_labelled(visited, expert_labels(part.expert, visited)))
        judge("dagger", round_index + 1, train(config.dagger_steps))
    kept = len(curve) - 1
    if best is not None:
        kept = best[1]
        policy.load_state_dict(best[2])
    costs = ImitationCosts(tuple(stages), kept, (config.layouts + config.validation) * len(parts), solve_s, steps,
                           sum(len(part.buffer) for part in parts))
    return Imitation(policy, parts[0].acting, curve, tuple(config.held_out_seeds) * len(parts), costs,
                     time.perf_counter() - start)


def _labelled(rollout: TensorDictBase, labels: torch.Tensor) -> TensorDictBase:
    """The states a rollout visited with the expert's actions there, as demonstration rows."""
    return TensorDict({"observation": rollout["observation"], "action": labels}, rollout.shape).reshape(-1)
