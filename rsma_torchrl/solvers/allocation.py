"""The best offloading / power choice of a slot at every UAV position (the inner problem of the DP).

A slot's reward is lambda1 * sum_k processed_k / E - lambda2 * PV. Processed data and energy
are both proportional to t_n, so for a UAV at a given position the choice only enters through
the processed data per second A = lambda1 * sum_k processed_k / t_n and the C10 flag. For each
position this module keeps the best A over C10-compliant choices and over all choices.

The search is exact and cheap where a GT's rate depends only on its total power (``reducible``): under NOMA and
FDMA always, and under RSMA when each GT's sub-messages are decoded back to back (equal split ratios, or the
gain order), since the chain rule then sums their SIC rates to one, B log2(1 + g_k p_k / (B N0 + later)). A GT's
options collapse to computing locally or offloading at each distinct total power (offloading at total 0 is
dominated by computing locally): 5^K joint choices instead of 16^K at the defaults. Under a fixed decoding
order (or FDMA) those are not enumerated but searched along the order (``frontier.frontier_search``), at a cost
that grows with K and the search's front, never with 5^K. Elsewhere (unequal split ratios under the priority
order) every joint choice is enumerated while there are at most EXHAUSTIVE_LIMIT, and coordinate ascent
(``exact=False``) takes over beyond. All sort the decoding order once per position.

Under ``decoding='optimal'`` the env decodes each slot in the SIC order that maximises its processed data, so
every (position, choice) is scored at its own best order, searched over all M! orders as the env does; the
enumeration counts choices times orders against EXHAUSTIVE_LIMIT.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from itertools import product

import torch

from rsma_torchrl.envs.action_space import ActionBranches
from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.grid import grid_position
from rsma_torchrl.envs.physics.channel import channel_gain
from rsma_torchrl.envs.physics.computing import processed_data
from rsma_torchrl.envs.physics.multiple_access import (
    all_orders,
    decoding_order,
    fdma_rates,
    message_powers,
    message_snr,
    optimal_order,
    priority_weights,
    sic_rates,
    uplink_rates,
)
from rsma_torchrl.envs.physics.slot import rate_violation
from rsma_torchrl.solvers.frontier import frontier_search, gt_order

EXHAUSTIVE_LIMIT = 100_000
SOLVED_DECODING = ("priority", "gain", "optimal")  # the deterministic SIC orders the solvers solve under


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
    if cfg.decoding not in SOLVED_DECODING:
        raise ValueError(f"ScenarioConfig.decoding={cfg.decoding!r} is invalid for the reference solvers: "
                         "they need a deterministic order, 'priority', 'gain' or 'optimal'")


def best_orders(cfg: ScenarioConfig, snr: torch.Tensor, offload: torch.Tensor, cycles: torch.Tensor,
                data: torch.Tensor, repeats: int) -> torch.Tensor:
    """The env's ``decoding='optimal'`` order [P, C, M] of every choice's messages (snr [P, C, M], each GT's
    ``repeats`` messages adjacent in the flat index), searched over every order as ``optimal_order`` does in a
    slot; processed data is proportional to the duration, so the order found at 1 s is the slot's."""
    lead = snr.shape[:-1]
    message_gt = torch.arange(cfg.num_gts).repeat_interleave(repeats)
    return optimal_order(snr, all_orders(snr.shape[-1]), message_gt, offload.expand(*lead, -1),
                         cycles.expand(*lead, -1), data.expand(*lead, -1), torch.ones(*lead, 1, dtype=snr.dtype),
                         cfg)


def choice_rates(cfg: ScenarioConfig, gain: torch.Tensor, choices: torch.Tensor, cycles: torch.Tensor,
                 data: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """A (kbit/s) and the C10 flag of every choice at every position's gains [P, K]: [P, C] each.

    ``choices`` (offload_k, power_k) is [C, 2K], shared by all positions, or [P, C, 2K]. The SIC order is
    the scenario's, computed once per position. Shared choices are looked up once and broadcast against the
    positions, never expanded.
    """
    k = cfg.num_gts
    fractions_table = torch.tensor(ActionBranches.from_config(cfg).power_fractions, dtype=gain.dtype)
    offload = choices[..., :k] == 1
    fractions = fractions_table[choices[..., k:]]
    weights = priority_weights(cfg)
    repeats = cfg.num_submessages if cfg.access == "rsma" else 1
    g = gain[:, None, :]
    order = None
    if cfg.access != "fdma" and cfg.decoding == "optimal":
        snr = message_snr(g, message_powers(fractions, offload, cfg.p_max_w, cfg.access), repeats, cfg)
        order = best_orders(cfg, snr, offload, cycles, data, repeats)
    elif cfg.access != "fdma":
        order = decoding_order(gain, gain.repeat_interleave(repeats, dim=-1), cfg, weights=weights)[:, None, :]
    rate = uplink_rates(g, offload, fractions, cfg, weights=weights, order=order)
    return _score(cfg, offload, rate, cycles, data)


def _score(cfg: ScenarioConfig, offload: torch.Tensor, rate: torch.Tensor, cycles: torch.Tensor,
           data: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """A (kbit/s) and the C10 flag of GT rates [P, C, K] (bit/s)."""
    one = torch.ones(1, dtype=rate.dtype)
    processed = processed_data(offload, rate / cfg.rate_unit, cycles, data, one, cfg.f_uav, cfg.f_gt)
    return cfg.reward_scale * processed.sum(-1), rate_violation(offload, rate, cfg)


def reducible(cfg: ScenarioConfig) -> bool:
    """Whether each GT's rate depends only on its total power: its sub-messages are decoded back to back (the
    optimal order may interleave them under RSMA)."""
    if cfg.access != "rsma":
        return True
    return cfg.decoding == "gain" or (cfg.decoding == "priority" and len(set(cfg.split_ratios)) == 1)


def orders_searched(cfg: ScenarioConfig) -> int:
    """How many SIC orders each choice is scored at: M! under decoding='optimal' (NOMA: K!, FDMA: none), else 1."""
    if cfg.decoding != "optimal" or cfg.access == "fdma":
        return 1
    return math.factorial(cfg.num_gts if reducible(cfg) else cfg.num_messages)


def exact_search(cfg: ScenarioConfig, reduce: bool = True) -> bool:
    """Whether ``allocation_table`` enumerates (exact) rather than ascends by coordinates: the reduced choices
    always, except where every choice is scored at several orders (decoding='optimal'), where choices times orders
    must stay within EXHAUSTIVE_LIMIT."""
    reduced = reduce and reducible(cfg)
    if reduced and orders_searched(cfg) == 1:
        return True
    options = len(total_power_options(cfg)[0]) if reduced else 1 + len(ActionBranches.from_config(cfg).power_fractions)
    return options ** cfg.num_gts * orders_searched(cfg) <= EXHAUSTIVE_LIMIT


def total_power_options(cfg: ScenarioConfig) -> tuple[torch.Tensor, torch.Tensor]:
    """One GT's options when its rate depends on its total power only: (offload, power index) [1 + T, 2], local
    first, then offloading at each distinct total > 0 with the first power tuple of that total; and the totals
    (fractions of P_max) [1 + T]."""
    totals: dict[float, int] = {}
    for index, fractions in enumerate(ActionBranches.from_config(cfg).power_fractions):
        totals.setdefault(round(sum(fractions), 9), index)
    offloading = sorted((total, index) for total, index in totals.items() if total > 0)
    options = torch.tensor([(0, 0)] + [(1, index) for _, index in offloading], dtype=torch.long)
    return options, torch.tensor([0.0] + [total for total, _ in offloading])


def reduced_choice_rates(cfg: ScenarioConfig, gain: torch.Tensor, offload: torch.Tensor, power_w: torch.Tensor,
                         cycles: torch.Tensor, data: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """``choice_rates`` where ``reducible``: A and C10 [P, C] of choices given as offload flags and total
    transmit powers (W) [C, K], each GT's sub-messages decoded together in ``gt_order``."""
    g = gain[:, None, :]
    if cfg.access == "fdma":
        rate = fdma_rates(g, power_w, cfg)
    else:
        snr = message_snr(g, power_w, 1, cfg)
        if cfg.decoding == "optimal":
            order = best_orders(cfg, snr, offload, cycles, data, 1)
        else:
            order = gt_order(cfg, gain)[:, None, :].expand_as(snr)
        rate = sic_rates(snr, order, cfg.bandwidth_hz)
    return _score(cfg, offload, rate, cycles, data)


def frontier_applies(cfg: ScenarioConfig) -> bool:
    """Whether ``frontier_search`` is exact: reducible choices under one order per position (or FDMA's none)."""
    return reducible(cfg) and (cfg.access == "fdma" or cfg.decoding != "optimal")


@functools.cache
def reduced_choices(cfg: ScenarioConfig) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Every reduced joint choice as (offload_1..K, power_1..K) [5^K, 2K] at the defaults, with its offload flags and
    total transmit powers (W) [5^K, K]: only where ``exact_search`` enumerates them (decoding='optimal', at most
    EXHAUSTIVE_LIMIT choices x orders), built once per scenario, never modified."""
    k = cfg.num_gts
    options, totals = total_power_options(cfg)
    picks = torch.cartesian_prod(*[torch.arange(len(options))] * k).reshape(-1, k)
    choices = torch.cat([options[picks, 0], options[picks, 1]], dim=-1)
    return choices, choices[:, :k] == 1, totals[picks].float() * cfg.p_max_w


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


def _frontier_table(cfg, gain, cycles, data, options, totals):
    """``_best`` of positions by ``frontier_search``, its choices scored by the env's own rates
    (``reduced_choice_rates``), which also judge each borderline C10 case; a compliant pick that fails C10 there
    is an error, never a silent entry."""

    def scored(picks: torch.Tensor, rows: torch.Tensor | slice = slice(None)):
        power_w = totals[picks].to(gain.dtype)[:, None, :] * cfg.p_max_w
        rate, c10 = reduced_choice_rates(cfg, gain[rows], picks[:, None, :] > 0, power_w, cycles, data)
        return rate[:, 0], c10[:, 0]

    found = frontier_search(cfg, gain, cycles, data, totals, lambda rows, picks: scored(picks, rows)[1])
    rate_ok, c10_ok = scored(found.ok)
    rate_all, _ = scored(found.best)
    if bool((c10_ok & found.has_ok).any()):
        raise RuntimeError(f"the frontier search's compliant choice fails C10 in the env's rates at "
                           f"{int((c10_ok & found.has_ok).sum())} positions: widen frontier.C10_BAND")
    choice = [torch.cat([options[picks, 0], options[picks, 1]], -1) for picks in (found.ok, found.best)]
    return rate_ok.masked_fill(~found.has_ok, -float("inf")), rate_all, choice[0], choice[1]


def position_grid(cfg: ScenarioConfig) -> torch.Tensor:
    """UAV x, y, h of every (altitude level, cell x, cell y): [n_alt, n_x, n_y, 3] in m."""
    n_x, n_y = cfg.n_cells
    a, x, y = torch.meshgrid(torch.arange(cfg.n_altitudes), torch.arange(n_x), torch.arange(n_y), indexing="ij")
    return grid_position(cfg, torch.stack([x, y], dim=-1), a)


def allocation_table(cfg: ScenarioConfig, gt_position: torch.Tensor, cycles: torch.Tensor, data: torch.Tensor,
                     chunk_rows: int = 1 << 17, reduce: bool = True) -> AllocationTable:
    """The best choices at every grid position for one layout (gt_position [K, 2], cycles and data [K]):
    ``best_choices`` over the grid's gains."""
    _check(cfg)
    grid = position_grid(cfg)
    gain = channel_gain(grid.reshape(-1, 3), gt_position.float(), cfg)
    rate_ok, rate_all, choice_ok, choice_all = best_choices(cfg, gain, cycles, data, chunk_rows, reduce)
    shape = grid.shape[:-1]
    return AllocationTable(rate_ok.reshape(shape), rate_all.reshape(shape), choice_ok.reshape(*shape, -1),
                           choice_all.reshape(*shape, -1), exact_search(cfg, reduce))


def best_choices(cfg: ScenarioConfig, gain: torch.Tensor, cycles: torch.Tensor, data: torch.Tensor,
                 chunk_rows: int = 1 << 17, reduce: bool = True
                 ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor, torch.Tensor]:
    """Best A among C10-compliant choices and among all [P], with the choices [P, 2K], at positions' gains [P, K].

    Exact over the reduced choices where ``reducible`` (and ``reduce``), searched along the order where
    ``frontier_applies`` (both objectives in one pass), else enumerated; over all (1 + n_power)^K distinct choices,
    in chunks of positions, where ``exact_search``; otherwise coordinate ascent. ``chunk_rows`` (positions x
    choices a chunk) keeps a chunk's tensors small enough that the allocator reuses them instead of mapping fresh
    pages for each (docs/benchmarks.md).
    """
    _check(cfg)
    reduced = reduce and reducible(cfg)
    if reduced and frontier_applies(cfg):
        return _frontier_table(cfg, gain, cycles, data, *total_power_options(cfg))
    exact = exact_search(cfg, reduce)
    if reduced:
        choices, offload, power_w = reduced_choices(cfg)
    else:
        choices = all_choices(cfg) if exact else None

    def score(part: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        if reduced:
            return reduced_choice_rates(cfg, part, offload, power_w, cycles, data)
        return choice_rates(cfg, part, choices, cycles, data)

    parts = []
    if exact:
        step = max(1, chunk_rows // len(choices))
        for start in range(0, gain.shape[0], step):
            parts.append(_best(*score(gain[start:start + step]), choices))
    else:
        for start in range(0, gain.shape[0], 4096):
            parts.append(_coordinate_ascent(cfg, gain[start:start + 4096], cycles, data))
    rate_ok, rate_all, choice_ok, choice_all = (torch.cat(part) for part in zip(*parts))
    return rate_ok, rate_all, choice_ok, choice_all
