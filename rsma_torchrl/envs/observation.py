"""The normalised observation vector of docs/system_model.md section 2."""

from __future__ import annotations

import torch

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.physics.slot import GroundTerminals, SlotTables, UavState, uav_position


def observation_size(cfg: ScenarioConfig) -> int:
    """2K (GT positions) + 3 (UAV x, y, h) + 1 (last duration) + 1 (slot) + K (task progress), and with
    ``observe_tasks`` 2K more (C_k, D_k)."""
    return (5 if cfg.observe_tasks else 3) * cfg.num_gts + 5


CONTEXT_SIZE = 5  # the observation's features of the UAV and the slot: x, y, h, last duration, slot


def gt_feature_size(observe_tasks: bool) -> int:
    """Each GT's features in ``observation_parts``: its x, y, task progress, and with ``observe_tasks`` C_k, D_k."""
    return 5 if observe_tasks else 3


def observation_parts(observation: torch.Tensor, num_gts: int, observe_tasks: bool
                      ) -> tuple[torch.Tensor, torch.Tensor]:
    """The flat observation [..., 3K + 5] (or [..., 5K + 5]) as each GT's features [..., K, F] (``gt_feature_size``)
    and the UAV's and slot's [..., 5]: the one place that reads the per-terminal structure of the flat vector, so
    that an actor over GTs (``modules.set_actor``) and the flat vector stay one layout."""
    k = num_gts
    expected = (5 if observe_tasks else 3) * k + CONTEXT_SIZE
    if observation.shape[-1] != expected:
        raise ValueError(f"observation of size {observation.shape[-1]} is invalid for K = {k} GTs "
                         f"(observe_tasks={observe_tasks}): expected {expected}")
    positions = observation[..., :2 * k].unflatten(-1, (k, 2))
    context = observation[..., 2 * k:2 * k + CONTEXT_SIZE]
    rest = observation[..., 2 * k + CONTEXT_SIZE:].unflatten(-1, (-1, k)).transpose(-1, -2)  # progress, C, D
    return torch.cat([positions, rest], dim=-1), context


def scaled(value: torch.Tensor, low: float, high: float) -> torch.Tensor:
    """(value - low) / (high - low): a task size in its range's [0, 1]; 0 for a range of one value."""
    return (value - low) / (high - low) if high > low else torch.zeros_like(value)


def task_progress(state: UavState, terminals: GroundTerminals) -> torch.Tensor:
    """min(1, processed_k / D_k) [..., K]."""
    return (state.processed_total / terminals.task_data).clamp(max=1.0)


def observation(cfg: ScenarioConfig, tables: SlotTables, terminals: GroundTerminals, state: UavState,
                uav: torch.Tensor | None = None, progress: torch.Tensor | None = None) -> torch.Tensor:
    """GT positions / area, UAV x/area_x, y/area_y, (h - h_min)/(h_max - h_min), last duration / t_max,
    n / N and each GT's task progress, all in [0, 1]: [..., 3K + 5] float32; with ``observe_tasks`` also
    each GT's C_k and D_k scaled by task_cycles_range and task_data_range: [..., 5K + 5].

    The clamp only removes float32 rounding (e.g. 3 * (0.1 / 3) / 0.1 = 1.0000001), so the
    observation never leaves the spec's [0, 1] bounds. ``uav`` and ``progress``: the state's ``uav_position`` and
    ``task_progress`` where the caller has them already."""
    area = tables.grid_spacing * (tables.grid_points - 1)
    uav = uav_position(cfg, tables, state.cell, state.altitude) if uav is None else uav
    uav_norm = torch.cat([uav[..., :2] / area, (uav[..., 2:] - cfg.h_min) / (cfg.h_max - cfg.h_min)], dim=-1)
    parts = [
        (terminals.gt_position / area).flatten(-2),
        uav_norm,
        (state.last_duration / cfg.t_max)[..., None],
        (state.slot.to(torch.float32) / cfg.num_slots)[..., None],
        task_progress(state, terminals) if progress is None else progress,
    ]
    if cfg.observe_tasks:
        parts += [scaled(terminals.task_cycles, *cfg.task_cycles_range),
                  scaled(terminals.task_data, *cfg.task_data_range)]
    return torch.cat(parts, dim=-1).clamp(0.0, 1.0)
