"""Reference policies that act in RsmaMecEnv: the DP / greedy table policies, the centroid and hover heuristics."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from rsma_torchrl.envs.action_space import CLIMB, MOVE, ActionBranches
from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.grid import nearest_cell, nearest_level
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.solvers.allocation import AllocationTable
from rsma_torchrl.solvers.dynamic_programming import MotionModel, index_action
from rsma_torchrl.solvers.exact_allocation import STATE_KEYS, exact_allocation


def flat_state(cfg: ScenarioConfig, uav_position: torch.Tensor) -> torch.Tensor:
    """Flat (altitude, cell x, cell y) index of UAV positions [..., 3] in m."""
    n_x, n_y = cfg.n_cells
    cell, a = nearest_cell(cfg, uav_position[..., :2]), nearest_level(cfg, uav_position[..., 2])
    return (a * n_x + cell[..., 0]) * n_y + cell[..., 1]


class TablePolicy(TensorDictModuleBase):
    """Reads ``uav_position`` and ``slot``, writes the one-hot ``action`` of a motion table: [N, S]
    (the DP policy, per slot) or [S] (the greedy policy), with the best choice at the next position."""

    in_keys = ["uav_position", "slot"]
    out_keys = ["action"]

    def __init__(self, cfg: ScenarioConfig, table: AllocationTable, model: MotionModel, motions: torch.Tensor):
        super().__init__()
        self.cfg, self.table, self.model, self.motions = cfg, table, model, motions
        self.branches = ActionBranches.from_config(cfg)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        state = flat_state(self.cfg, tensordict["uav_position"].cpu())
        if self.motions.dim() == 2:
            slot = tensordict["slot"].squeeze(-1).cpu().clamp(max=self.cfg.num_slots - 1)
            motion = self.motions[slot, state].long()
        else:
            motion = self.motions[state].long()
        action = index_action(self.cfg, self.table, self.model, state, motion)
        return tensordict.set("action", self.branches.encode(action).to(tensordict.device))


class ExactAllocationPolicy(TensorDictModuleBase):
    """A policy's motion (move, climb, duration) with the slot's offloading and power solved exactly at the
    position that motion reaches (``exact_allocation``, a few ms at K = 5): the choice the DP policy would make
    after the same motion, without solving the layout or its table."""

    def __init__(self, cfg: ScenarioConfig, policy: TensorDictModuleBase) -> None:
        super().__init__()
        self.cfg, self.policy = cfg, policy
        self.branches = ActionBranches.from_config(cfg)
        self.in_keys = list(dict.fromkeys([*policy.in_keys, *STATE_KEYS]))
        self.out_keys = ["action"]

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        index = self.branches.decode(self.policy(tensordict.clone(False))["action"])
        action = exact_allocation(self.cfg, index, tensordict)
        return tensordict.set("action", self.branches.encode(action).to(tensordict.device))


class CentroidPolicy(TensorDictModuleBase):
    """Fly to the grid cell nearest the GT centroid (x first, then y) at the speed limit, keep the altitude,
    then circle the centroid cell (N, E, S, W); offload every GT at full power."""

    in_keys = ["uav_position", "gt_position", "slot"]
    out_keys = ["action"]

    def __init__(self, cfg: ScenarioConfig) -> None:
        super().__init__()
        self.cfg = cfg
        self.branches = ActionBranches.from_config(cfg)
        cell = max(cfg.grid_x, cfg.grid_y)
        level = min(cfg.n_duration, max(1, int(-(-cell // (cfg.v_h_max * cfg.duration_step)))))
        self.duration_index = level - 1
        self.full_power = self.branches.full_power

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        cfg = self.cfg
        pos = tensordict["uav_position"]
        centre = tensordict["gt_position"].mean(-2)
        target, cell = nearest_cell(cfg, centre), nearest_cell(cfg, pos[..., :2])
        dx, dy = target[..., 0] - cell[..., 0], target[..., 1] - cell[..., 1]
        circle = torch.tensor([MOVE[m] for m in "NESW"], device=pos.device)[tensordict["slot"].squeeze(-1) % 4]
        move = torch.where(dx > 0, MOVE["E"], torch.where(dx < 0, MOVE["W"], torch.where(
            dy > 0, MOVE["N"], torch.where(dy < 0, MOVE["S"], circle))))
        k = cfg.num_gts
        rest = torch.tensor([CLIMB["I"], self.duration_index] + [1] * k + [self.full_power] * k, device=pos.device)
        index = torch.cat([move[..., None], rest.expand(*move.shape, -1)], dim=-1)
        return tensordict.set("action", self.branches.encode(index))


class HoverFullPowerPolicy(TensorDictModuleBase):
    """Hover at the start (move I, altitude I, shortest slot) and offload every GT at full power.

    'Full power' is the first power tuple whose fractions sum to 1 (e.g. (1/4, 3/4)); with the
    default equal split every such tuple gives the same NOMA-equivalent rate.
    """

    in_keys = []
    out_keys = ["action"]

    def __init__(self, env: RsmaMecEnv) -> None:
        super().__init__()
        branches, k = env.action_branches, env.config.num_gts
        index = torch.tensor([MOVE["I"], CLIMB["I"], 0] + [1] * k + [branches.full_power] * k, device=env.device)
        self.register_buffer("action", branches.encode(index))

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        return tensordict.set("action", self.action.expand(*tensordict.batch_size, -1).clone())
