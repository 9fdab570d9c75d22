"""The best offloading / power choice of a slot at every UAV position (the inner problem of the DP).

A slot's reward is lambda1 * sum_k processed_k / E - lambda2 * PV. Processed data and energy
are both proportional to t_n, so for a UAV at a given position the choice only enters through
the processed data per second A = lambda1 * sum_k processed_k / t_n and the C10 flag. For each
position this module keeps the best A over C10-compliant choices and over all choices.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product

import torch

from rsma_torchrl.envs.action_space import ActionBranches
from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.grid import grid_position
from rsma_torchrl.envs.physics.channel import channel_gain
from rsma_torchrl.envs.physics.computing import processed_data
from rsma_torchrl.envs.physics.multiple_access import priority_weights, uplink_rates
from rsma_torchrl.envs.physics.slot import rate_violation

EXHAUSTIVE_LIMIT = 100_000


@dataclass
class AllocationTable:
    """Per position [n_alt, n_x, n_y]: best A (kbit/s) among C10-compliant choices (-inf if none) and among
    all choices, with the choices as index vectors [..., 2K] (offload_k, power_k). ``exact`` is False
    when the choices came from coordinate ascent (too many joint choices to enumerate)."""

    rate_ok: torch.Tensor
    rate_all: torch.Tensor
    choice_ok: torch.Tensor
    choice_all: torch.Tensor
    exact: bool


def _check(cfg: ScenarioConfig) -> None:
    if cfg.decoding not in ("priority", "gain"):
        raise ValueError(f"ScenarioConfig.decoding={cfg.decoding!r} is invalid for the reference solvers: "
                         "they need a deterministic order, 'priority' or 'gain'")


def choice_rates(cfg: ScenarioConfig, gain: torch.Tensor, choices: torch.Tensor, cycles: torch.Tensor,
                 data: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """A (kbit/s) and the C10 flag of every choice at every position's gains [P, K]: [P, C] each.

    ``choices`` (offload_k, power_k) is [C, 2K], shared by all positions, or [P, C, 2K].
    """
    k = cfg.num_gts
    choices = choices.expand(gain.shape[0], *choices.shape[-2:])
    fractions_table = torch.tensor(ActionBranches.from_config(cfg).power_fractions, dtype=gain.dtype)
    offload = choices[..., :k] == 1
    fractions = fractions_table[choices[..., k:]]
    g = gain[:, None, :].expand(-1, choices.shape[1], -1)
    rate = uplink_rates(g, offload, fractions, cfg, weights=priority_weights(cfg))
    one = torch.ones(1, dtype=gain.dtype)
    processed = processed_data(offload, rate / cfg.rate_unit, cycles, data, one, cfg.f_uav, cfg.f_gt)
    c10 = rate_violation(offload, rate, cfg)
    return cfg.reward_scale * processed.sum(-1), c10


def gt_options(cfg: ScenarioConfig) -> torch.Tensor:
    """One GT's distinct (offload, power) options: local (its power is never transmitted, so power 0
    stands for all n_power equivalent actions) or offload at each power tuple: [1 + n_power, 2]."""
    n_power = len(ActionBranches.from_config(cfg).power_fractions)
    return torch.tensor([(0, 0)] + [(1, j) for j in range(n_power)], dtype=torch.long)


def all_choices(cfg: ScenarioConfig) -> torch.Tensor:
    """Every distinct joint choice as (offload_1..K, power_1..K): [(1 + n_power)^K, 2K]. The other
    2^K n_power^K - (1 + n_power)^K joint actions differ only in the power of local GTs."""
    options = gt_options(cfg).tolist()
    k = cfg.num_gts
    rows = [[o for o, _ in combo] + [p for _, p in combo] for combo in product(options, repeat=k)]
    return torch.tensor(rows, dtype=torch.long)


def _best(rate: torch.Tensor, c10: torch.Tensor, choices: torch.Tensor):
    ok = torch.where(c10, torch.full_like(rate, -float("inf")), rate)
    best_ok, best_all = ok.max(-1), rate.max(-1)
    return best_ok.values, best_all.values, choices[best_ok.indices], choices[best_all.indices]


def _coordinate_ascent(cfg, gain, cycles, data, sweeps: int = 4):
    """Per-GT best responses from 'all local', for both objectives: an approximation for large K."""
    k = cfg.num_gts
    options = gt_options(cfg)
    results = []
    for compliant in (True, False):
        current = torch.zeros(gain.shape[0], 2 * k, dtype=torch.long)
        for _ in range(sweeps):
            for gt in range(k):
                cand = current[:, None, :].repeat(1, len(options), 1)
                cand[:, :, gt], cand[:, :, k + gt] = options[:, 0], options[:, 1]
                rate, c10 = choice_rates(cfg, gain, cand, cycles, data)
                score = torch.where(c10, torch.full_like(rate, -float("inf")), rate) if compliant else rate
                pick = score.argmax(-1)
                current = cand[torch.arange(gain.shape[0]), pick]
        rate, c10 = choice_rates(cfg, gain, current[:, None], cycles, data)
        value = torch.where(c10, torch.full_like(rate, -float("inf")), rate) if compliant else rate
        results.append((value[:, 0], current))
    (rate_ok, choice_ok), (rate_all, choice_all) = results
    return rate_ok, rate_all, choice_ok, choice_all


def position_grid(cfg: ScenarioConfig) -> torch.Tensor:
    """UAV x, y, h of every (altitude level, cell x, cell y): [n_alt, n_x, n_y, 3] in m."""
    n_x, n_y = cfg.n_cells
    a, x, y = torch.meshgrid(torch.arange(cfg.n_altitudes), torch.arange(n_x), torch.arange(n_y), indexing="ij")
    return grid_position(cfg, torch.stack([x, y], dim=-1), a)


def allocation_table(cfg: ScenarioConfig, gt_position: torch.Tensor, cycles: torch.Tensor, data: torch.Tensor,
                     chunk_rows: int = 1 << 21) -> AllocationTable:
    """The best choices at every grid position for one layout (gt_position [K, 2], cycles and data [K]).

    Exhaustive over the (1 + n_power)^K distinct choices while that is <= EXHAUSTIVE_LIMIT
    (K <= 4 at the defaults), in chunks of positions; otherwise coordinate ascent (``exact=False``).
    """
    _check(cfg)
    grid = position_grid(cfg)
    flat = grid.reshape(-1, 3)
    gain = channel_gain(flat, gt_position.float(), cfg)
    n_choices = (1 + len(ActionBranches.from_config(cfg).power_fractions)) ** cfg.num_gts
    exact = n_choices <= EXHAUSTIVE_LIMIT
    parts = []
    if exact:
        choices = all_choices(cfg)
        step = max(1, chunk_rows // n_choices)
        for start in range(0, flat.shape[0], step):
            rate, c10 = choice_rates(cfg, gain[start:start + step], choices, cycles, data)
            parts.append(_best(rate, c10, choices))
    else:
        for start in range(0, flat.shape[0], 4096):
            parts.append(_coordinate_ascent(cfg, gain[start:start + 4096], cycles, data))
    shape = grid.shape[:-1]
    rate_ok, rate_all, choice_ok, choice_all = (torch.cat(p) for p in zip(*parts))
    return AllocationTable(rate_ok.reshape(shape), rate_all.reshape(shape), choice_ok.reshape(*shape, -1),
                           choice_all.reshape(*shape, -1), exact)
