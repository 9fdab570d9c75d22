"""The normalised observation vector of docs/system_model.md section 2."""

from __future__ import annotations

import torch

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.physics.slot import GroundTerminals, SlotTables, UavState, uav_position

CONTEXT_SIZE = 5  # the observation's features of the UAV and the slot: x, y, h, last duration, slot
# with observe_scenario, the context also holds these fields, the ones the benchmark families vary (bar K)
SCENARIO_FEATURES = ("bandwidth_hz", "f_uav", "f_gt", "p_max_mw", "r_min")
_PAPER = {name: getattr(ScenarioConfig(), name) for name in SCENARIO_FEATURES}  # each one's paper value


def context_size(observe_scenario: bool) -> int:
    """The observation's features that are no GT's: the UAV's and the slot's, and with ``observe_scenario`` the
    scenario's ``SCENARIO_FEATURES``."""
    return CONTEXT_SIZE + (len(SCENARIO_FEATURES) if observe_scenario else 0)


def observation_size(cfg: ScenarioConfig) -> int:
    """2K (GT positions) + 3 (UAV x, y, h) + 1 (last duration) + 1 (slot) + K (task progress), with
    ``observe_tasks`` 2K more (C_k, D_k) and with ``observe_scenario`` 5 more (``scenario_features``)."""
    return gt_feature_size(cfg.observe_tasks) * cfg.num_gts + context_size(cfg.observe_scenario)


def gt_feature_size(observe_tasks: bool) -> int:
    """Each GT's features in ``observation_parts``: its x, y, task progress, and with ``observe_tasks`` C_k, D_k."""
    return 5 if observe_tasks else 3


def observation_parts(observation: torch.Tensor, num_gts: int, observe_tasks: bool, observe_scenario: bool = False
                      ) -> tuple[torch.Tensor, torch.Tensor]:
    """The flat observation [..., 3K + 5] (5K + 5 with ``observe_tasks``, 5 more with ``observe_scenario``) as each
    GT's features [..., K, F] (``gt_feature_size``) and the context [..., C] (``context_size``: the UAV's, the
    slot's and the scenario's): the one place that reads the per-terminal structure of the flat vector, so that an
    actor over GTs (``modules.set_actor``) and the flat vector stay one layout."""
    k, c = num_gts, context_size(observe_scenario)
    expected = gt_feature_size(observe_tasks) * k + c
    if observation.shape[-1] != expected:
        raise ValueError(f"observation of size {observation.shape[-1]} is invalid for K = {k} GTs "
                         f"(observe_tasks={observe_tasks}, observe_scenario={observe_scenario}): expected {expected}")
    positions = observation[..., :2 * k].unflatten(-1, (k, 2))
    context = observation[..., 2 * k:2 * k + c]
    rest = observation[..., 2 * k + c:].unflatten(-1, (-1, k)).transpose(-1, -2)  # progress, C, D
    return torch.cat([positions, rest], dim=-1), context


def num_gts_of(size: int, observe_tasks: bool, observe_scenario: bool) -> int:
    """The K of a flat observation of ``size`` features (``observation_size`` inverted)."""
    return (size - context_size(observe_scenario)) // gt_feature_size(observe_tasks)


def scenario_features(cfg: ScenarioConfig) -> torch.Tensor:
    """Each of ``SCENARIO_FEATURES`` as x / (x + x_default) [5] float32, x_default the paper's value (0.5 there):
    in [0, 1) for every valid value, increasing in it, so one policy tells the families' scenarios apart."""
    return torch.tensor([getattr(cfg, name) / (getattr(cfg, name) + paper) for name, paper in _PAPER.items()],
                        dtype=torch.float32)


def scaled(value: torch.Tensor, low: float, high: float) -> torch.Tensor:
    """(value - low) / (high - low): a task size in its range's [0, 1]; 0 for a range of one value."""
    return (value - low) / (high - low) if high > low else torch.zeros_like(value)


def task_progress(state: UavState, terminals: GroundTerminals) -> torch.Tensor:
    """min(1, processed_k / D_k) [..., K]."""
    return (state.processed_total / terminals.task_data).clamp(max=1.0)


def observation(cfg: ScenarioConfig, tables: SlotTables, terminals: GroundTerminals, state: UavState,
                uav: torch.Tensor | None = None, progress: torch.Tensor | None = None) -> torch.Tensor:
    """GT positions / area, UAV x/area_x, y/area_y, (h - h_min)/(h_max - h_min), last duration / t_max,
    n / N, with ``observe_scenario`` the ``scenario_features``, then each GT's task progress, all in [0, 1]:
    [..., 3K + 5] float32; with ``observe_tasks`` also each GT's C_k and D_k scaled by task_cycles_range and
    task_data_range: [..., 5K + 5] (5 more with ``observe_scenario``).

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
    ]
    if cfg.observe_scenario:
        parts.append(scenario_features(cfg).to(uav.device).expand(*uav.shape[:-1], len(SCENARIO_FEATURES)))
    parts.append(task_progress(state, terminals) if progress is None else progress)
    if cfg.observe_tasks:
        parts += [scaled(terminals.task_cycles, *cfg.task_cycles_range),
                  scaled(terminals.task_data, *cfg.task_data_range)]
    return torch.cat(parts, dim=-1).clamp(0.0, 1.0)
