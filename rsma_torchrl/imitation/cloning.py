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
from rsma_torchrl.imitation.config import ImitationConfig
from rsma_torchrl.imitation.demonstrations import episodes, expert_labels, layout_policies, layouts_env
from rsma_torchrl.objectives.configs import ActorConfig, DiffusionActorConfig
from rsma_torchrl.objectives.evaluation_policy import EvaluationPolicy
from rsma_torchrl.objectives.imitation import FactorizedBCLoss
from rsma_torchrl.objectives.policies import make_policy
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


def imitate(scenario: ScenarioConfig, actor: ActorConfig, config: ImitationConfig, seed: int, mish: str = "fast",
            log: Callable[[dict], None] = print) -> Imitation:
    """Clone the DP's episodes, then run DAgger's rounds; keeps the last stage, or the best on the validation
    layouts."""
    torch.manual_seed(seed)
    start = time.perf_counter()
    env = layouts_env(scenario, config.demonstration_seeds)
    expert = layout_policies("dp", scenario, config.demonstration_seeds)
    solve_s = time.perf_counter() - start
    demonstrations = episodes(env, expert)
    held_out = layouts_env(scenario, config.held_out_seeds)
    optima = eval_optima(held_out)
    validation = layouts_env(scenario, config.validation_seeds) if config.validation else None
    validation_optima = eval_optima(validation) if validation is not None else None
    best = None  # (validation optimality, stage index, weights) of the best stage so far
    policy = make_policy(env, actor, mish=mish)
    acting = EvaluationPolicy(env, policy, noise_seed=actor.eval_seed if isinstance(actor, DiffusionActorConfig)
                              else 0).policy
    loss = FactorizedBCLoss(policy)
    optimizer = torch.optim.Adam(loss.parameters(), lr=config.lr)
    rows = demonstrations.numel() * (config.dagger_rounds + 1)
    buffer = ReplayBuffer(storage=LazyTensorStorage(rows), batch_size=config.batch_size,
                          generator=torch.Generator().manual_seed(seed))
    buffer.extend(demonstrations.reshape(-1).select(*DEMONSTRATION_KEYS))
    steps = 0

    def train(count: int) -> float:
        nonlocal steps
        value = float("nan")
        for _ in range(count):
            bc = loss(buffer.sample())["loss_bc"]
            optimizer.zero_grad(set_to_none=True)
            bc.backward()
            optimizer.step()
            steps += 1
            value = float(bc.detach())
        return value

    def judge(stage: str, round_index: int, bc: float) -> None:
        nonlocal best
        metrics, rollout = evaluate(acting, held_out, optima=optima)
        row = {"stage": stage, "round": round_index, "steps": steps, "samples": len(buffer), "loss_bc": bc,
               "optimality": metrics["optimality"], "optimality_worst": metrics["optimality_worst"],
               "wall_s": time.perf_counter() - start}
        if validation is not None:
            row["validation"] = evaluate(acting, validation, optima=validation_optima)[0]["optimality"]
            if best is None or row["validation"] > best[0]:
                best = (row["validation"], len(curve), copy.deepcopy(policy.state_dict()))
        curve.append(row)
        values = {k: tuple(v) for k, v in per_episode(rollout, optima).items()}
        stages.append(ImitationStage(stage, round_index, steps, values))
        log(row)

    curve, stages = [], []
    judge("clone", 0, train(config.bc_steps))
    for round_index in range(config.dagger_rounds):
        visited = episodes(env, acting if config.deterministic_round(round_index) else policy,
                           deterministic=config.deterministic_round(round_index))
        buffer.extend(_labelled(visited, expert_labels(expert, visited)))
        judge("dagger", round_index + 1, train(config.dagger_steps))
    kept = len(curve) - 1
    if best is not None:
        kept = best[1]
        policy.load_state_dict(best[2])
    costs = ImitationCosts(tuple(stages), kept, config.layouts + config.validation, solve_s, steps, len(buffer))
    return Imitation(policy, acting, curve, tuple(config.held_out_seeds), costs, time.perf_counter() - start)


def _labelled(rollout: TensorDictBase, labels: torch.Tensor) -> TensorDictBase:
    """The states a rollout visited with the expert's actions there, as demonstration rows."""
    return TensorDict({"observation": rollout["observation"], "action": labels}, rollout.shape).reshape(-1)
