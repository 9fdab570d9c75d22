"""One slot of the MDP as a pure function of (config, tables, layout, state, action) (section II)."""

from __future__ import annotations

from typing import NamedTuple

import torch

from rsma_torchrl.envs.action_space import (
    ALTITUDE_BRANCH,
    CLIMB_DELTA,
    DURATION_BRANCH,
    MOVE_BRANCH,
    MOVE_DELTA,
    ActionBranches,
    offload_branches,
    power_branches,
)
from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.grid import grid_position, grid_spacing, start_grid
from rsma_torchrl.envs.physics.channel import channel_gain
from rsma_torchrl.envs.physics.computing import processed_data
from rsma_torchrl.envs.physics.multiple_access import all_orders, priority_weights, uplink_rates
from rsma_torchrl.envs.physics.propulsion import propulsion_energy


class GroundTerminals(NamedTuple):
    """The GTs: positions [..., K, 2] in m, task cycles C_k [..., K] (kcycles), data D_k [..., K] (kbit)."""

    gt_position: torch.Tensor
    task_cycles: torch.Tensor
    task_data: torch.Tensor


class UavState(NamedTuple):
    """The UAV and episode state: grid cell [..., 2], altitude level [...], last duration [...] (s),
    slots played [...], processed data per GT so far [..., K] (kbit)."""

    cell: torch.Tensor
    altitude: torch.Tensor
    last_duration: torch.Tensor
    slot: torch.Tensor
    processed_total: torch.Tensor


class SlotTables(NamedTuple):
    """Constant lookup tables of a scenario, built once per device."""

    move: torch.Tensor
    climb: torch.Tensor
    power_fractions: torch.Tensor
    permutations: torch.Tensor | None
    priority_weights: torch.Tensor
    grid_spacing: torch.Tensor
    grid_points: torch.Tensor


class SlotOutcome(NamedTuple):
    """What one slot produced, per env: docs/system_model.md section 7's 'next' metrics (no trailing [1] dims)."""

    reward: torch.Tensor
    energy: torch.Tensor
    duration: torch.Tensor
    rate: torch.Tensor
    processed: torch.Tensor
    efficiency: torch.Tensor
    violation: torch.Tensor
    boundary: torch.Tensor
    terminated: torch.Tensor


def build_tables(cfg: ScenarioConfig, device: torch.device | str | None = None) -> SlotTables:
    branches = ActionBranches.from_config(cfg)
    return SlotTables(
        move=torch.tensor(MOVE_DELTA, dtype=torch.long, device=device),
        climb=torch.tensor(CLIMB_DELTA, dtype=torch.long, device=device),
        power_fractions=torch.tensor(branches.power_fractions, dtype=torch.float32, device=device),
        permutations=all_orders(cfg.num_messages, device) if cfg.decoding == "optimal" else None,
        priority_weights=priority_weights(cfg, device),
        grid_spacing=grid_spacing(cfg, device),
        grid_points=torch.tensor(cfg.n_cells, device=device),
    )


def initial_state(cfg: ScenarioConfig, batch_shape: torch.Size, device: torch.device | str | None) -> UavState:
    """The UAV at (start_x, start_y, start_h), slot 0, nothing processed."""
    start_x, start_y, start_level = start_grid(cfg)
    cell = torch.tensor([start_x, start_y], device=device)
    altitude = torch.tensor(start_level, device=device)
    return UavState(
        cell=cell.expand(*batch_shape, 2).clone(),
        altitude=altitude.expand(batch_shape).clone(),
        last_duration=torch.zeros(batch_shape, device=device),
        slot=torch.zeros(batch_shape, dtype=torch.long, device=device),
        processed_total=torch.zeros(*batch_shape, cfg.num_gts, device=device),
    )


def lookup(table: torch.Tensor, index: torch.Tensor) -> torch.Tensor:
    """``table[index]`` for a table's rows [..., *table.shape[1:]], as one index_select (2-4x the advanced
    indexing it equals at large batches)."""
    return table.index_select(0, index.reshape(-1)).reshape(index.shape + table.shape[1:])


def uav_position(cfg: ScenarioConfig, tables: SlotTables, cell: torch.Tensor, altitude: torch.Tensor) -> torch.Tensor:
    """UAV x, y, h in metres [..., 3] from grid cell and altitude level."""
    return grid_position(cfg, cell, altitude, tables.grid_spacing)


SPEED_TOLERANCE = 1e-6  # m/s: one grid step at the shortest duration is exactly the limit with the defaults


def speed_violation(v_h: torch.Tensor, v_v: torch.Tensor, cfg: ScenarioConfig) -> torch.Tensor:
    """C4 (v_h > V_h) or C5 (v_v > V_v), with a float tolerance."""
    return (v_h > cfg.v_h_max + SPEED_TOLERANCE) | (v_v > cfg.v_v_max + SPEED_TOLERANCE)


def rate_violation(offload: torch.Tensor, rate: torch.Tensor, cfg: ScenarioConfig) -> torch.Tensor:
    """C10: some offloading GT with R_k / B < R_min ([..., K] -> [...])."""
    return (offload & (rate / cfg.bandwidth_hz < cfg.r_min)).any(-1)


def constraint_violation(
    v_h: torch.Tensor,
    v_v: torch.Tensor,
    rate: torch.Tensor,
    offload: torch.Tensor,
    processed_total: torch.Tensor,
    task_data: torch.Tensor,
    last_slot: torch.Tensor,
    cfg: ScenarioConfig,
) -> torch.Tensor:
    """Any of C4 (v_h > V_h), C5 (v_v > V_v), C10 (offloading GT with R_k/B < R_min) and, in the
    last slot only, C2 (a GT whose episode total is below D_k)."""
    c2 = last_slot & (processed_total < task_data).any(-1)
    return speed_violation(v_h, v_v, cfg) | rate_violation(offload, rate, cfg) | c2


def slot_reward(efficiency: torch.Tensor, violation: torch.Tensor, cfg: ScenarioConfig):
    """r = lambda1 sum_k processed_k / E - lambda2 PV, PV = c0 if any constraint flag is set; ``efficiency`` is
    sum_k processed_k / E."""
    return cfg.reward_scale * efficiency - cfg.penalty_scale * cfg.penalty * violation


def step_slot(
    cfg: ScenarioConfig,
    tables: SlotTables,
    terminals: GroundTerminals,
    state: UavState,
    action: torch.Tensor,
    generator: torch.Generator | None = None,
) -> tuple[UavState, SlotOutcome]:
    """Apply index action [..., branches] (docs/system_model.md section 3 order) for one slot; returns the new state.

    Moves off the grid and climbs out of [h_min, h_max] become I and set ``boundary``. The
    channel is evaluated at the new position (the paper's slot n+1).
    """
    k = cfg.num_gts
    target = state.cell + lookup(tables.move, action[..., MOVE_BRANCH])
    inside = ((target >= 0) & (target < tables.grid_points)).all(-1)
    cell = torch.where(inside[..., None], target, state.cell)
    climbed = state.altitude + lookup(tables.climb, action[..., ALTITUDE_BRANCH])
    in_range = (climbed >= 0) & (climbed < cfg.n_altitudes)
    altitude = torch.where(in_range, climbed, state.altitude)
    boundary = ~inside | ~in_range

    duration = (action[..., DURATION_BRANCH] + 1).to(torch.float32) * cfg.duration_step
    start = uav_position(cfg, tables, state.cell, state.altitude)
    end = uav_position(cfg, tables, cell, altitude)
    v_h = torch.linalg.vector_norm(end[..., :2] - start[..., :2], dim=-1) / duration
    v_v = (end[..., 2] - start[..., 2]).abs() / duration
    energy = propulsion_energy(v_h, v_v, duration, cfg)

    offload = action[..., offload_branches(k)] == 1
    fractions = lookup(tables.power_fractions, action[..., power_branches(k)])
    gain = channel_gain(end, terminals.gt_position, cfg)
    t = duration[..., None]
    optimal_inputs = (offload, terminals.task_cycles, terminals.task_data, t) if cfg.decoding == "optimal" else None
    rate = uplink_rates(gain, offload, fractions, cfg, generator, tables.permutations, optimal_inputs,
                        tables.priority_weights)
    processed = processed_data(offload, rate / cfg.rate_unit, terminals.task_cycles, terminals.task_data, t,
                               cfg.f_uav, cfg.f_gt)

    slot = state.slot + 1
    processed_total = state.processed_total + processed
    terminated = slot >= cfg.num_slots
    violation = constraint_violation(v_h, v_v, rate, offload, processed_total, terminals.task_data, terminated, cfg)
    efficiency = processed.sum(-1) / energy
    reward = slot_reward(efficiency, violation, cfg)
    new_state = UavState(cell, altitude, duration, slot, processed_total)
    outcome = SlotOutcome(
        reward=reward,
        energy=energy,
        duration=duration,
        rate=rate,
        processed=processed,
        efficiency=efficiency,
        violation=violation,
        boundary=boundary,
        terminated=terminated,
    )
    return new_state, outcome
