"""The slot's offloading and powers solved exactly where a motion takes the UAV: the function, and the env transform
that makes the allocation the env's (``allocation=exact``), so an agent learns the motion alone."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.envs import EnvBase, Transform, TransformedEnv

from rsma_torchrl.envs.action_space import CLIMB_DELTA, MOVE_DELTA, ActionBranches
from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.grid import grid_position, nearest_cell, nearest_level
from rsma_torchrl.envs.physics.channel import channel_gain
from rsma_torchrl.solvers.allocation import best_choices
from rsma_torchrl.solvers.dynamic_programming import motion_step, slot_choice

STATE_KEYS = ("uav_position", "gt_position", "task_cycles", "task_data")  # what the slot's exact allocation reads


def exact_allocation(cfg: ScenarioConfig, index: torch.Tensor, state: TensorDictBase) -> torch.Tensor:
    """Index actions [..., branches] whose offloading and power branches are the slot's exact allocation at the
    position their motion (move, climb, duration) reaches from the state's ``uav_position``: ``best_choices`` there,
    the compliant best or the penalised best as the DP chooses (``slot_choice``); the motion branches are kept."""
    batch = index.shape[:-1]
    index = index.cpu().reshape(-1, index.shape[-1])
    position, gt_position, cycles, data = (state[key].cpu().reshape(index.shape[0], *state[key].shape[len(batch):])
                                           for key in STATE_KEYS)
    cell, level = nearest_cell(cfg, position[..., :2]), nearest_level(cfg, position[..., 2])
    move, climb = torch.tensor(MOVE_DELTA)[index[..., 0]], torch.tensor(CLIMB_DELTA)[index[..., 1]]
    (a, x, y), horizontal, vertical = motion_step(cfg, (level, cell[..., 0], cell[..., 1]),
                                                  (move[..., 0], move[..., 1], climb),
                                                  (cfg.n_altitudes, *cfg.n_cells))
    gain = channel_gain(grid_position(cfg, torch.stack([x, y], dim=-1), a), gt_position, cfg)
    best = [best_choices(cfg, gain[i:i + 1], cycles[i], data[i]) for i in range(len(gain))]
    throughput_ok, throughput_all, choice_ok, choice_all = (torch.cat(part) for part in zip(*best))
    duration = (index[..., 2] + 1).float() * cfg.duration_step
    _, use_ok = slot_choice(cfg, throughput_ok, throughput_all, horizontal, vertical, duration)
    choice = torch.where(use_ok[..., None], choice_ok, choice_all).long()
    return torch.cat([index[..., :3], choice], dim=-1).reshape(*batch, -1)


class ExactAllocation(Transform):
    """The env steps with the action's motion (move, climb, duration) and the slot's exact allocation where that
    motion goes (``exact_allocation``): the action's offloading and power branches are not used. The action the
    agent took stays in its tensordict (torchrl's inverse transforms act on a copy), so the rows it learns from hold
    its own action, whose allocation branches have no effect: for the agent this is the motion-only problem."""

    def __init__(self, cfg: ScenarioConfig) -> None:
        super().__init__(in_keys_inv=["action"], out_keys_inv=["action"])
        self.cfg = cfg
        self.branches = ActionBranches.from_config(cfg)

    def _inv_call(self, tensordict: TensorDictBase) -> TensorDictBase:
        index = exact_allocation(self.cfg, self.branches.decode(tensordict["action"]), tensordict)
        return tensordict.set("action", self.branches.encode(index).to(tensordict.device))


def with_exact_allocation(env: EnvBase) -> TransformedEnv:
    """``env`` (an RsmaMecEnv; its attributes reach through the wrapper) with the ``ExactAllocation`` transform."""
    return TransformedEnv(env, ExactAllocation(env.config))
