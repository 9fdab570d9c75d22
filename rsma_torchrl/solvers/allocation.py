"""The best offloading / power choice of a slot at every UAV position (the inner problem of the DP).

A slot's reward is lambda1 * sum_k processed_k / E - lambda2 * PV. Processed data and energy
are both proportional to t_n, so for a UAV at a given position the choice only enters through
the throughput A = lambda1 * sum_k processed_k / t_n (processed data per second, kbit/s; "rate" is a GT's uplink
rate, bit/s) and the C10 flag. For each position this module keeps the best A over C10-compliant choices and over
all choices. The choice sets are in ``solvers.choices``, their scoring in ``solvers.scoring``, which search is exact in
``solvers.solvability``; this module holds the searches, the frontier search aside (``solvers.frontier``).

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

from dataclasses import dataclass

import torch

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.grid import grid_position
from rsma_torchrl.envs.physics.channel import channel_gain
from rsma_torchrl.solvers.choices import all_choices, gt_options, reduced_choices, total_power_options
from rsma_torchrl.solvers.frontier import frontier_search
from rsma_torchrl.solvers.scoring import choice_throughputs, reduced_choice_throughputs
from rsma_torchrl.solvers.solvability import check_deterministic, exact_search, frontier_applies, reducible


@dataclass
class AllocationTable:
    """Per position [n_alt, n_x, n_y]: best throughput A (kbit/s) among C10-compliant choices (-inf if none) and among
    all choices, with the choices as index vectors [..., 2K] (offload_k, power_k). ``exact`` is False
    when the choices came from coordinate ascent (too many joint choices to enumerate)."""

    throughput_ok: torch.Tensor
    throughput_all: torch.Tensor
    choice_ok: torch.Tensor
    choice_all: torch.Tensor
    exact: bool


def _best(throughput: torch.Tensor, c10: torch.Tensor, choices: torch.Tensor):
    ok = torch.where(c10, torch.full_like(throughput, -float("inf")), throughput)
    best_ok, best_all = ok.max(-1), throughput.max(-1)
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
                throughput, c10 = choice_throughputs(cfg, gain, cand, cycles, data)
                score = torch.where(c10, torch.full_like(throughput, -float("inf")), throughput) if compliant \
                    else throughput
                pick = score.argmax(-1)
                current = cand[torch.arange(gain.shape[0]), pick]
        throughput, c10 = choice_throughputs(cfg, gain, current[:, None], cycles, data)
        value = torch.where(c10, torch.full_like(throughput, -float("inf")), throughput) if compliant else throughput
        results.append((value[:, 0], current))
    (throughput_ok, choice_ok), (throughput_all, choice_all) = results
    return throughput_ok, throughput_all, choice_ok, choice_all


def _frontier_table(cfg, gain, cycles, data, options, totals):
    """``_best`` of positions by ``frontier_search``, its choices scored by the env's own rates
    (``reduced_choice_throughputs``), which also judge each borderline C10 case; a compliant pick that fails C10 there
    is an error, never a silent entry."""

    def scored(picks: torch.Tensor, rows: torch.Tensor | slice = slice(None)):
        power_w = totals[picks].to(gain.dtype)[:, None, :] * cfg.p_max_w
        throughput, c10 = reduced_choice_throughputs(cfg, gain[rows], picks[:, None, :] > 0, power_w, cycles, data)
        return throughput[:, 0], c10[:, 0]

    found = frontier_search(cfg, gain, cycles, data, totals, lambda rows, picks: scored(picks, rows)[1])
    throughput_ok, c10_ok = scored(found.ok)
    throughput_all, _ = scored(found.best)
    if bool((c10_ok & found.has_ok).any()):
        raise RuntimeError(f"the frontier search's compliant choice fails C10 in the env's rates at "
                           f"{int((c10_ok & found.has_ok).sum())} positions: widen frontier.C10_BAND")
    choice = [torch.cat([options[picks, 0], options[picks, 1]], -1) for picks in (found.ok, found.best)]
    return throughput_ok.masked_fill(~found.has_ok, -float("inf")), throughput_all, choice[0], choice[1]


def position_grid(cfg: ScenarioConfig) -> torch.Tensor:
    """UAV x, y, h of every (altitude level, cell x, cell y): [n_alt, n_x, n_y, 3] in m."""
    n_x, n_y = cfg.n_cells
    a, x, y = torch.meshgrid(torch.arange(cfg.n_altitudes), torch.arange(n_x), torch.arange(n_y), indexing="ij")
    return grid_position(cfg, torch.stack([x, y], dim=-1), a)


def allocation_table(cfg: ScenarioConfig, gt_position: torch.Tensor, cycles: torch.Tensor, data: torch.Tensor,
                     chunk_rows: int = 1 << 17, reduce: bool = True) -> AllocationTable:
    """The best choices at every grid position for one layout (gt_position [K, 2], cycles and data [K]):
    ``best_choices`` over the grid's gains."""
    check_deterministic(cfg)
    grid = position_grid(cfg)
    gain = channel_gain(grid.reshape(-1, 3), gt_position.float(), cfg)
    throughput_ok, throughput_all, choice_ok, choice_all = best_choices(cfg, gain, cycles, data, chunk_rows, reduce)
    shape = grid.shape[:-1]
    return AllocationTable(throughput_ok.reshape(shape), throughput_all.reshape(shape), choice_ok.reshape(*shape, -1),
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
    check_deterministic(cfg)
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
            return reduced_choice_throughputs(cfg, part, offload, power_w, cycles, data)
        return choice_throughputs(cfg, part, choices, cycles, data)

    parts = []
    if exact:
        step = max(1, chunk_rows // len(choices))
        for start in range(0, gain.shape[0], step):
            parts.append(_best(*score(gain[start:start + step]), choices))
    else:
        for start in range(0, gain.shape[0], 4096):
            parts.append(_coordinate_ascent(cfg, gain[start:start + 4096], cycles, data))
    throughput_ok, throughput_all, choice_ok, choice_all = (torch.cat(part) for part in zip(*parts))
    return throughput_ok, throughput_all, choice_ok, choice_all
