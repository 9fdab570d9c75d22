"""Episodes of the DP expert (and of any reference policy) on many fixed layouts at once, and the expert's labels
of the states another policy visits (DAgger).

Layout i is the layout='fixed' layout of env seed ``seeds[i]`` (``envs.terminals.fixed_layouts``): the layout a
per-layout run with that env seed trains on, so demonstration and held-out layouts are named by their seeds.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.collectors import RandomPolicy
from torchrl.envs.utils import ExplorationType, set_exploration_type

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.envs.terminals import fixed_layouts
from rsma_torchrl.solvers.allocation import AllocationTable
from rsma_torchrl.solvers.dynamic_programming import MotionModel
from rsma_torchrl.solvers.optimum import placements
from rsma_torchrl.solvers.parallel import PlacementJob, pool_map
from rsma_torchrl.solvers.policies import TablePolicy
from rsma_torchrl.solvers.references import SOLVED_POLICIES, reference_policy


def layouts_env(cfg: ScenarioConfig, seeds: Sequence[int]) -> RsmaMecEnv:
    """One env copy per seed, pinned to that seed's fixed layout for every episode."""
    env = RsmaMecEnv(_pinned(cfg), batch_size=len(seeds))
    env.pin_terminals(fixed_layouts(cfg, list(seeds), env.device))
    return env


def _pinned(cfg: ScenarioConfig) -> ScenarioConfig:
    """The scenario of ``layouts_env``: random layouts, which it pins to the seeds' fixed ones."""
    return cfg.replace(layout="random", gt_positions=None, task_cycles=None, task_data=None)


def layouts_placements(cfg: ScenarioConfig, seeds: Sequence[int]) -> list[PlacementJob]:
    """The (scenario, placement) whose allocation table ``eval_optima`` of ``layouts_env(cfg, seeds)`` reads for
    each seed, without building the env; none for no seeds (a run without validation layouts)."""
    if not seeds:
        return []
    return [(_pinned(cfg), one) for one in placements(fixed_layouts(cfg, list(seeds), "cpu"))]


class PerLayout(TensorDictModuleBase):
    """Copy i of a batch acted on by policy i: a reference policy per layout (the DP expert's tables are one
    layout's each) as one module over the [L, ...] batch of ``layouts_env``."""

    in_keys = ["uav_position", "gt_position", "slot"]
    out_keys = ["action"]

    def __init__(self, policies: Sequence[TensorDictModuleBase]) -> None:
        super().__init__()
        self.policies = list(policies)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        if tensordict.shape[0] != len(self.policies):
            raise ValueError(f"a batch of {tensordict.shape[0]} copies is invalid for {len(self.policies)} layouts' "
                             "policies: its first dimension must be the layouts")
        actions = [policy(tensordict[i].select(*policy.in_keys).clone())["action"]
                   for i, policy in enumerate(self.policies)]
        return tensordict.set("action", torch.stack(actions))


def _fixed(cfg: ScenarioConfig) -> ScenarioConfig:
    """The scenario of one layout's expert env (each seed's fixed layout)."""
    return cfg.replace(layout="fixed", gt_positions=None, task_cycles=None, task_data=None)


def layout_policies(name: str, cfg: ScenarioConfig, seeds: Sequence[int], processes: int = 1,
                    ray_address: str | None = None) -> TensorDictModuleBase:
    """The reference policy ``name`` ('dp', 'greedy', 'centroid', 'random', ...) of the fixed layout of each seed,
    the DP's solved for each layout (its allocation table cached on disk), as one module over ``layouts_env``; the
    solved ones side by side with ``processes`` > 1 or a Ray cluster's ``ray_address`` (``solvers.parallel``)."""
    if name == "random":  # one policy for every layout: uniform over the batched env's whole action space
        return RandomPolicy(layouts_env(cfg, seeds).action_spec)
    fixed = _fixed(cfg)
    if name not in SOLVED_POLICIES:
        return PerLayout([layout_policy(name, fixed, seed) for seed in seeds])
    solved = pool_map(layout_policy, [(name, fixed, seed) for seed in seeds], processes, ray_address,
                      f"{name} experts")
    policies, next_state = [], None
    for policy in solved:  # the grid's next states, equal for every layout, held once
        policies.append(compact(policy, next_state))
        next_state = policies[-1].model.next_state
    return PerLayout(policies)


def layout_policy(name: str, fixed: ScenarioConfig, seed: int) -> TensorDictModuleBase:
    """The reference policy ``name`` of the fixed layout of ``seed``, compacted (a worker's task for a DP expert)."""
    return compact(reference_policy(name, RsmaMecEnv(fixed, batch_size=1, seed=seed)))


def compact(policy: TensorDictModuleBase, next_state: torch.Tensor | None = None) -> TensorDictModuleBase:
    """A table policy holding only what it acts with, in the smallest exact dtypes: its motion per (slot, state)
    as uint8 (int16 where a motion index passes 255), the next states as int32 and the choices as int8, without the
    motions' rewards; ``next_state``, another layout's of the same grid, is shared where equal (it depends on the
    grid alone). About 22 MB a layout of the default scenario instead of 160, so hundreds of layouts' experts fit
    in memory. Other policies as they are."""
    if not isinstance(policy, TablePolicy):
        return policy
    table, model = policy.table, policy.model
    small = AllocationTable(table.throughput_ok, table.throughput_all, table.choice_ok.to(torch.int8),
                            table.choice_all.to(torch.int8), table.exact)
    shared = next_state is not None and next_state.shape == model.next_state.shape and bool(
        (next_state == model.next_state).all())
    motion = MotionModel(next_state if shared else model.next_state.to(torch.int32), torch.empty(0),
                         model.use_compliant, model.shape)
    motions = policy.motions.to(torch.uint8 if int(policy.motions.max()) < 256 else torch.int16)
    return TablePolicy(policy.cfg, small, motion, motions)


def episodes(env: RsmaMecEnv, policy: TensorDictModuleBase, deterministic: bool = True) -> TensorDictBase:
    """One episode in every copy: the [L, N] rollout (observation, action, the next reward, done, ...)."""
    mode = ExplorationType.DETERMINISTIC if deterministic else ExplorationType.RANDOM
    with torch.no_grad(), set_exploration_type(mode):
        return env.rollout(env.config.num_slots, policy, break_when_any_done=False)


def expert_labels(expert: PerLayout, rollout: TensorDictBase) -> torch.Tensor:
    """The expert's action at every state of an [L, N] rollout of the same layouts: DAgger's labels [L, N, A]."""
    states = rollout.select(*expert.in_keys).clone()
    with torch.no_grad():
        return torch.stack([expert(states[:, n].clone())["action"] for n in range(rollout.shape[1])], dim=1)
