"""Exact backward induction over (altitude level, grid cell, slot) for a fixed layout, and the
one-step greedy policy, both on the per-position best choices of ``allocation``.

The slot reward depends only on the new position, the move's speed and the slot's offloading /
power choice, so with the best choice per position (AllocationTable) the MDP over the UAV's
position is deterministic and small (n_alt * n_x * n_y states, 5 * 3 * n_duration motions).
The one term this ignores is C2, judged on the episode's totals at the last slot: the
solution reports whether its trajectory satisfies it.
"""

from __future__ import annotations

from dataclasses import dataclass

import torch

from rsma_torchrl.envs.action_space import CLIMB_DELTA, MOVE_DELTA
from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.grid import start_grid
from rsma_torchrl.envs.physics.propulsion import propulsion_power
from rsma_torchrl.envs.physics.slot import speed_violation
from rsma_torchrl.solvers.allocation import AllocationTable


@dataclass
class MotionModel:
    """Next state [15, S] of each (move, climb) from each flat state, and the reward of every motion
    (move, climb, duration) [15 * n_duration, S] with the best choice at the next position."""

    next_state: torch.Tensor
    reward: torch.Tensor
    use_compliant: torch.Tensor
    shape: tuple[int, int, int]


def motion_model(cfg: ScenarioConfig, table: AllocationTable) -> MotionModel:
    n_alt, n_x, n_y = table.throughput_ok.shape
    a, x, y = torch.meshgrid(torch.arange(n_alt), torch.arange(n_x), torch.arange(n_y), indexing="ij")
    a, x, y = a.flatten(), x.flatten(), y.flatten()
    durations = torch.arange(1, cfg.n_duration + 1, dtype=torch.float32) * cfg.duration_step
    throughput_ok, throughput_all = table.throughput_ok.flatten(), table.throughput_all.flatten()
    nexts, rewards, compliant = [], [], []
    for dx, dy in MOVE_DELTA:
        for dz in CLIMB_DELTA:
            (na, nx, ny), horizontal, vertical = motion_step(cfg, (a, x, y), (dx, dy, dz), (n_alt, n_x, n_y))
            nxt = (na * n_x + nx) * n_y + ny
            nexts.append(nxt)
            for t in durations:
                reward, use_ok = slot_choice(cfg, throughput_ok[nxt], throughput_all[nxt], horizontal, vertical, t)
                rewards.append(reward)
                compliant.append(use_ok)
    return MotionModel(torch.stack(nexts), torch.stack(rewards), torch.stack(compliant), (n_alt, n_x, n_y))


def motion_step(cfg: ScenarioConfig, state: tuple[torch.Tensor, ...], delta: tuple, shape: tuple[int, int, int]):
    """Where a move and climb (dx, dy, dz) take grid states (altitude level, cell x, cell y), staying put where the
    move would leave the area (or the climb the altitude range): the next state and the metres flown
    horizontally and vertically."""
    (a, x, y), (dx, dy, dz), (n_alt, n_x, n_y) = state, delta, shape
    tx, ty, ta = x + dx, y + dy, a + dz
    inside = (tx >= 0) & (tx < n_x) & (ty >= 0) & (ty < n_y)
    in_range = (ta >= 0) & (ta < n_alt)
    horizontal = inside.float() * (abs(dx) * cfg.grid_x + abs(dy) * cfg.grid_y)
    vertical = in_range.float() * abs(dz) * cfg.h_step
    return (torch.where(in_range, ta, a), torch.where(inside, tx, x), torch.where(inside, ty, y)), horizontal, vertical


def slot_choice(cfg: ScenarioConfig, throughput_ok: torch.Tensor, throughput_all: torch.Tensor,
                horizontal: torch.Tensor, vertical: torch.Tensor, duration: torch.Tensor | float
                ) -> tuple[torch.Tensor, torch.Tensor]:
    """A motion's slot reward with the best choice at its new position (best throughput A among C10-compliant
    choices and among all: ``throughput_ok``, ``throughput_all``), and whether that is the compliant one: the
    compliant choice over the energy, unless the move speeds (C4/C5) or any choice with the penalty earns more."""
    v_h, v_v = horizontal / duration, vertical / duration
    power = propulsion_power(v_h, v_v, cfg)
    ok, any_choice = throughput_ok / power, throughput_all / power - cfg.penalty_scale * cfg.penalty
    use_ok = ~speed_violation(v_h, v_v, cfg) & (ok >= any_choice)
    return torch.where(use_ok, ok, any_choice), use_ok


@dataclass
class DPSolution:
    """Optimal values V_n [N + 1, S], the optimal motion per (slot, state) [N, S] and the motion model."""

    values: torch.Tensor
    policy: torch.Tensor
    model: MotionModel
    discount: float


def solve(cfg: ScenarioConfig, table: AllocationTable, discount: float = 1.0) -> DPSolution:
    """Backward induction V_n(s) = max_a r(s, a) + discount * V_{n+1}(s'), V_N = 0.

    The next state does not depend on the duration, so each (move, climb)'s best duration is chosen once, before
    the induction (ties, like the maximum over motions, go to the first index)."""
    if not 0 <= discount <= 1:
        raise ValueError(f"discount={discount} is invalid: must be in [0, 1]")
    model = motion_model(cfg, table)
    n_move, n_states = model.next_state.shape
    best = model.reward.view(n_move, cfg.n_duration, n_states).double().max(1)
    # state-major [S, moves]: each state's options contiguous
    reward, next_state = best.values.T.contiguous(), model.next_state.T.contiguous()
    motion = (best.indices + cfg.n_duration * torch.arange(n_move)[:, None]).T.contiguous()
    values = torch.zeros(cfg.num_slots + 1, n_states, dtype=torch.float64)
    policy = torch.zeros(cfg.num_slots, n_states, dtype=torch.int16)
    for n in reversed(range(cfg.num_slots)):
        q = values[n + 1].take(next_state).mul_(discount).add_(reward)
        best = q.max(1)
        values[n] = best.values
        policy[n] = motion.gather(1, best.indices[:, None])[:, 0].to(torch.int16)
    return DPSolution(values, policy, model, discount)


def greedy_policy(model: MotionModel) -> torch.Tensor:
    """The motion with the best immediate reward from every state [S] (time-invariant)."""
    return model.reward.argmax(0)


def start_state(cfg: ScenarioConfig) -> int:
    n_x, n_y = cfg.n_cells
    x, y, a = start_grid(cfg)
    return (a * n_x + x) * n_y + y


def index_action(cfg: ScenarioConfig, table: AllocationTable, model: MotionModel, state: torch.Tensor,
                 motion: torch.Tensor) -> torch.Tensor:
    """Full index actions [..., 3 + 2K] for motions (move, climb, duration) taken from flat states."""
    move_climb, duration = motion // cfg.n_duration, motion % cfg.n_duration
    nxt = model.next_state[move_climb, state]
    compliant = model.use_compliant[motion, state]
    choice = torch.where(compliant[..., None], table.choice_ok.reshape(-1, table.choice_ok.shape[-1])[nxt],
                         table.choice_all.reshape(-1, table.choice_all.shape[-1])[nxt])
    head = torch.stack([move_climb // 3, move_climb % 3, duration], dim=-1)
    return torch.cat([head, choice.long()], dim=-1)


def follow(cfg: ScenarioConfig, table: AllocationTable, solution: DPSolution) -> dict[str, torch.Tensor]:
    """The optimal trajectory from the start state: states [N + 1], index actions [N, 3 + 2K], rewards [N]."""
    state = torch.tensor(start_state(cfg))
    states, actions, rewards = [state], [], []
    for n in range(cfg.num_slots):
        motion = solution.policy[n, state].long()
        actions.append(index_action(cfg, table, solution.model, state, motion))
        rewards.append(solution.model.reward[motion, state])
        state = solution.model.next_state[motion // cfg.n_duration, state]
        states.append(state)
    return {"states": torch.stack(states), "actions": torch.stack(actions), "rewards": torch.stack(rewards)}
