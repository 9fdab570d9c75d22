"""The exact best reduced choice of a slot at many UAV positions, for both objectives in one pass, searched along
the SIC order: its cost grows with K and the front's width, never with 5^K.

GTs join from the last decoded to the first, so each one's rate is fixed on joining by the received power of those
already in (its SIC interference). A partial choice is dropped when another has no more of that interference and
more A (every GT's processed data rises with its rate, and C10 only fails as it falls), or when its upper bound
(``_Search.bound``) is below the A of a complete choice already found (a first pass keeps only the ``BEAM`` best
partial choices by their bound and finds one). One front serves both objectives: an entry is kept while it is on
the front of all choices or on that of the C10-compliant ones.

The search's rates round differently from the env's (``sic_rates`` sums the interference in another order), so a
rate within ``C10_BAND`` of r_min may fall on either side of C10 in the env. Such a choice is borderline: kept on
the compliant front, never the reason another is dropped, and picked only once the env's own rates pass it
(``violates``). The compliant best is then exact whichever side each borderline rate falls on.

Positions whose fronts grow wider than the rest are split off and searched on their own, so no position pays for
another's width; a single position whose front would need more than ``MAX_FRONT_BYTES`` is refused naming num_gts.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import torch

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.physics.computing import processed_data
from rsma_torchrl.envs.physics.multiple_access import fdma_rates, gain_order, priority_order, priority_weights

C10_BAND = 1e-3  # relative: a rate this close to r_min may round to either side of C10 in the env
BEAM = 4  # partial choices the first pass keeps: its complete choices are the exact pass's lower bounds
BEAM_POSITIONS = 64  # the first pass runs for this many positions or more
BOUND_STRIDE = 16  # the bound of the GTs still to join is evaluated at every 16th candidate by interference
CANDIDATE_BUDGET = 1 << 19  # positions x candidates a group holds at once (~50 MB of working tensors)
CANDIDATE_BYTES = 128  # working bytes a candidate costs at one step, an upper estimate (the refusal's)
MAX_FRONT_BYTES = 1 << 30  # one position's front above this is refused (K = 20 needs at most ~0.05 GB)
SAFE, BORDERLINE, VIOLATING = 0, 1, 2
CHECK_ROUND = 8  # compliant candidates a row checks at once against the env's rates (borderline ones fail there)


@dataclass(frozen=True)
class FrontierPicks:
    """The best reduced choice at each position [P, K] (``total_power_options`` indices) among C10-compliant
    choices (``ok``; meaningful where ``has_ok``) and among all (``best``), and the widest front each position
    held [P] (partial choices kept after a GT joined)."""

    ok: torch.Tensor
    has_ok: torch.Tensor
    best: torch.Tensor
    width: torch.Tensor


def gt_order(cfg: ScenarioConfig, gain: torch.Tensor) -> torch.Tensor:
    """The order in which the GTs' (back-to-back) messages are decoded, [P, K]: that of each GT's first message
    (FDMA: GT order; it has no SIC)."""
    if cfg.access == "fdma":
        return torch.arange(cfg.num_gts).expand_as(gain)
    if cfg.decoding == "gain":
        return gain_order(gain)
    return priority_order(gain, priority_weights(cfg, gain.device)[:1])


def _tier(cfg: ScenarioConfig, offload: torch.Tensor, spectral: torch.Tensor) -> torch.Tensor:
    """SAFE, BORDERLINE or VIOLATING (int8) of a GT's option at a rate of ``spectral`` bit/s/Hz."""
    low, high = cfg.r_min * (1 - C10_BAND), cfg.r_min * (1 + C10_BAND)
    tier = torch.where(spectral >= high, SAFE, torch.where(spectral >= low, BORDERLINE, VIOLATING)).to(torch.int8)
    return tier.masked_fill(~offload, SAFE)


def _stable_order(x: torch.Tensor) -> torch.Tensor:
    """``torch.argsort(x, dim=-1, stable=True)`` of non-negative float32 rows [n, m], computed as numpy's sort of
    int64 keys (the float's bits, which order as integers for x >= 0, above the column index): the same order,
    ties by index, about 2.6x faster than torch's argsort on this project's CPUs (numpy's sort is vectorised)."""
    bits = x.contiguous().numpy().view(np.int32).astype(np.int64)
    keys = (bits << 32) | np.arange(x.shape[-1], dtype=np.int64)
    keys.sort(axis=-1)
    return torch.from_numpy(keys & 0xFFFFFFFF)


def _exclusive_cummax(x: torch.Tensor) -> torch.Tensor:
    """The running maximum of the entries before each one along the last dim (-inf before the first)."""
    return torch.cat([torch.full_like(x[:, :1], -float("inf")), x.cummax(-1).values[:, :-1]], -1)


def _top(score: torch.Tensor, count: int) -> torch.Tensor:
    """Whether each entry is among the ``count`` highest finite ones of its row."""
    if score.shape[1] <= count:
        return score > -float("inf")
    return (score >= score.topk(count, dim=-1).values[:, -1:]) & (score > -float("inf"))


@dataclass
class _Group:
    """Positions (``rows`` of the search) at the same step, with their fronts [n, W] and the fronts they kept after
    each earlier join (``history``: front entries as flat candidate indices into the previous front)."""

    rows: torch.Tensor
    position: int
    interference: torch.Tensor
    value: torch.Tensor
    tier: torch.Tensor
    alive_all: torch.Tensor
    alive_ok: torch.Tensor
    width: torch.Tensor
    history: list[torch.Tensor] = field(default_factory=list)

    def subset(self, index: torch.Tensor) -> _Group:
        return _Group(self.rows[index], self.position, self.interference[index], self.value[index],
                      self.tier[index], self.alive_all[index], self.alive_ok[index], self.width[index],
                      [front[index] for front in self.history])

    def trimmed(self) -> _Group:
        """The group with its front cut to the widest of its own positions' (entries are kept first)."""
        w = max(int((self.alive_all | self.alive_ok).sum(-1).max()), 1)
        return _Group(self.rows, self.position, self.interference[:, :w], self.value[:, :w], self.tier[:, :w],
                      self.alive_all[:, :w], self.alive_ok[:, :w], self.width, self.history)


class _Search:
    """Positions' per-GT option data, and the search over them (``run``)."""

    def __init__(self, cfg: ScenarioConfig, gain: torch.Tensor, cycles: torch.Tensor, data: torch.Tensor,
                 totals: torch.Tensor) -> None:
        self.cfg, self.gain = cfg, gain
        self.power = totals.to(gain.dtype) * cfg.p_max_w  # [O] W, ascending, local first
        self.offload = totals > 0
        self.order = gt_order(cfg, gain)
        # every per-GT input in decoding order: [P, K] (decoding position -> that GT's value)
        self.gain_by_position = gain.gather(-1, self.order)
        self.snr = (self.gain_by_position / cfg.noise_power_w)[..., None] * self.power  # [P, K, O]
        self.cycles, self.data = cycles[self.order], data[self.order]
        self.one = torch.ones(1, dtype=gain.dtype)
        self.local = cfg.reward_scale * float(processed_data(torch.tensor(False), torch.zeros(()), torch.ones(()),
                                                             torch.ones(()), self.one, cfg.f_uav, cfg.f_gt))
        zero = torch.zeros(gain.shape[0], 1, dtype=gain.dtype)
        self.snr_before = torch.cat([zero, self.snr[..., -1].cumsum(-1)], -1)  # full-power SNR of positions < j
        self.capacity_before = torch.cat([zero, (cfg.f_uav * self.data / self.cycles).cumsum(-1)], -1)

    def rate(self, rows: torch.Tensor, positions: slice | int, interference: torch.Tensor,
             options: slice | int = slice(None)) -> torch.Tensor:
        """Rate (bit/s) [n, M, (positions,) O] of the options of the GTs decoded at ``positions`` under SIC
        interference [n, M] (units of B N0): one position, or a slice of them with one option."""
        cfg = self.cfg
        if cfg.access == "fdma":
            gain = self.gain_by_position[rows, positions]
            rate = fdma_rates(gain[..., None] if isinstance(options, slice) else gain, self.power[options], cfg)
            return rate[:, None].expand(*interference.shape, *rate.shape[1:])
        snr = self.snr[rows, positions][..., options]
        return cfg.bandwidth_hz * torch.log2(1 + snr[:, None] / (1 + interference.view(*interference.shape, 1)))

    def value(self, rows: torch.Tensor, positions: slice | int, rate: torch.Tensor,
              offload: torch.Tensor) -> torch.Tensor:
        """Reward-scaled processed data per second of the GTs at ``positions`` at ``rate`` [n, M, ...]."""
        cycles, data = self.cycles[rows, positions], self.data[rows, positions]
        if isinstance(positions, int):
            cycles, data = cycles[:, None, None], data[:, None, None]
        else:
            cycles, data = cycles[:, None], data[:, None]
        processed = processed_data(offload, rate / self.cfg.rate_unit, cycles, data, self.one, self.cfg.f_uav,
                                   self.cfg.f_gt)
        return self.cfg.reward_scale * processed

    def bound(self, rows: torch.Tensor, position: int, interference: torch.Tensor
              ) -> tuple[torch.Tensor, torch.Tensor]:
        """Upper bounds on what the GTs decoded before ``position`` add at SIC interference at least
        ``interference`` [n, M], over all choices and over C10-compliant ones: the smaller of (1) each GT alone
        at full power (one whose full power fails C10 counts as local in the compliant bound) and (2) their
        local values plus the most their joint rate can process: the rates sum to at most
        S = B log2(1 + sum of their full-power SNRs / (1 + interference)) (the SIC chain rule), and
        sum_k r_k c_k / (r_k + c_k) (processed data, c_k = f_u D_k / C_k) under sum_k r_k <= S is at most
        C S / (C + S), C = sum_k c_k (the marginals equal at the maximum)."""
        cfg = self.cfg
        earlier = slice(0, position)
        rate = self.rate(rows, earlier, interference, options=-1)  # [n, M, position]
        best = self.value(rows, earlier, rate, torch.tensor(True)).clamp_min(self.local)
        compliant = _tier(cfg, torch.tensor(True), rate / cfg.bandwidth_hz) != VIOLATING
        alone_all = best.sum(-1)
        alone_ok = torch.where(compliant, best, torch.full_like(best, self.local)).sum(-1)
        if cfg.access == "fdma":
            return alone_all, alone_ok
        snr_sum, capacity = self.snr_before[rows, position, None], self.capacity_before[rows, position, None]
        joint = cfg.bandwidth_hz * torch.log2(1 + snr_sum / (1 + interference)) / cfg.rate_unit
        pooled = position * self.local + cfg.reward_scale * capacity * joint / (capacity + joint)
        return torch.minimum(alone_all, pooled), torch.minimum(alone_ok, pooled)

    def start(self, rows: torch.Tensor) -> _Group:
        """The positions ``rows`` before any GT has joined: one empty partial choice each."""
        n = len(rows)
        zeros = torch.zeros(n, 1, dtype=self.gain.dtype)
        ones = torch.ones(n, 1, dtype=torch.bool)
        return _Group(rows, self.cfg.num_gts - 1, zeros, zeros.clone(), torch.zeros(n, 1, dtype=torch.int8), ones,
                      ones.clone(), torch.ones(n, dtype=torch.long))

    def run(self, violates: Callable[[torch.Tensor, torch.Tensor], torch.Tensor], known: tuple | None = None,
            beam: int | None = None) -> tuple[FrontierPicks, torch.Tensor, torch.Tensor]:
        """The search over every position, each group stepped until the first decoded GT joins: the picks, and
        each position's best complete A over all choices and over the SAFE ones."""
        n_pos, k = self.gain.shape
        out = FrontierPicks(torch.zeros(n_pos, k, dtype=torch.long), torch.zeros(n_pos, dtype=torch.bool),
                            torch.zeros(n_pos, k, dtype=torch.long), torch.ones(n_pos, dtype=torch.long))
        reached_all, reached_safe = torch.zeros(n_pos), torch.zeros(n_pos)
        queue = [self.start(torch.arange(n_pos))]
        while queue:
            group = queue.pop()
            n_options = len(self.power)
            candidates = len(group.rows) * group.value.shape[1] * n_options
            if candidates > CANDIDATE_BUDGET and len(group.rows) > 1:
                half = len(group.rows) // 2
                queue += [group.subset(slice(0, half)), group.subset(slice(half, None))]
                continue
            if candidates * CANDIDATE_BYTES > MAX_FRONT_BYTES:
                need = candidates * CANDIDATE_BYTES / 2**30
                raise ValueError(f"ScenarioConfig.num_gts={k} is invalid for the exact allocation: a position's "
                                 f"front needs {need:.1f} GB (at most {MAX_FRONT_BYTES / 2**30:.0f} GB); use fewer GTs")
            if group.position == 0:
                self._finish(group, out, reached_all, reached_safe, violates)
                continue
            queue += self._step(group, known, beam)
        return out, reached_all, reached_safe

    def _candidates(self, group: _Group):
        """The partial choices with the GT at ``group.position`` joined: A, tier, and both fronts' flags [n, W*O],
        with the SIC interference they leave for the GTs decoded earlier."""
        rows, cfg = group.rows, self.cfg
        rate = self.rate(rows, group.position, group.interference)  # [n, W, O]
        value = (group.value[..., None] + self.value(rows, group.position, rate, self.offload)).flatten(1)
        tier = torch.maximum(group.tier[..., None], _tier(cfg, self.offload, rate / cfg.bandwidth_hz))
        alive_all = group.alive_all[..., None].expand_as(rate).flatten(1)
        alive_ok = (group.alive_ok[..., None] & (tier != VIOLATING)).flatten(1)
        own = 0.0 if cfg.access == "fdma" else self.snr[rows, group.position][:, None, :]
        later = (group.interference[..., None] + own).expand_as(rate).flatten(1)
        return value, tier.flatten(1), alive_all, alive_ok, later

    def _step(self, group: _Group, known: tuple | None, beam: int | None) -> list[_Group]:
        """One GT joins: the candidates' fronts, compacted; groups whose widths differ widely split apart."""
        value, tier, alive_all, alive_ok, later = self._candidates(group)
        by_interference = _stable_order(later)
        later, value, tier = (x.gather(-1, by_interference) for x in (later, value, tier))
        alive_all, alive_ok = alive_all.gather(-1, by_interference), alive_ok.gather(-1, by_interference)
        minus = torch.full_like(value, -float("inf"))
        scored_all = torch.where(alive_all, value, minus)
        scored_safe = torch.where(alive_ok & (tier == SAFE), value, minus)
        keep_all = alive_all & (value > _exclusive_cummax(scored_all))
        keep_ok = alive_ok & (value > _exclusive_cummax(scored_safe))
        position = group.position - 1  # the GTs still to join are decoded at 0..position
        bound_all, bound_ok = (b.repeat_interleave(BOUND_STRIDE, -1)[:, :value.shape[1]]
                               for b in self.bound(group.rows, group.position, later[:, ::BOUND_STRIDE]))
        floor = group.position * self.local  # what the GTs still to join add computing locally
        reach_all = scored_all.max(-1, keepdim=True).values + floor
        reach_ok = scored_safe.max(-1, keepdim=True).values + floor
        if known is not None:
            reach_all = torch.maximum(reach_all, known[0][group.rows, None])
            reach_ok = torch.maximum(reach_ok, known[1][group.rows, None])
        keep_all &= value + bound_all >= reach_all * (1 - 1e-5)
        keep_ok &= value + bound_ok >= reach_ok * (1 - 1e-5)
        if beam is not None:
            keep_all &= _top(torch.where(keep_all, value + bound_all, minus), beam)
            keep_ok &= _top(torch.where(keep_ok, value + bound_ok, minus), beam)
        keep = keep_all | keep_ok
        kept = keep.sum(-1)
        w = max(int(kept.max()), 1)
        slot = torch.where(keep, keep.cumsum(-1) - 1, w)  # compaction: the kept entries, in interference order
        n = len(group.rows)

        def compact(x: torch.Tensor, fill) -> torch.Tensor:
            out = torch.full((n, w + 1), fill, dtype=x.dtype)
            return out.scatter_(-1, slot, x)[:, :w]

        front = compact(by_interference.to(torch.int32), 0)
        stepped = _Group(group.rows, position, compact(later, 0.0), compact(value, -float("inf")),
                         compact(tier, SAFE), compact(keep_all, False), compact(keep_ok, False),
                         torch.maximum(group.width, kept), group.history + [front])
        if n < 64 or w <= 4 * max(float(kept.float().mean()), 1.0):
            return [stepped]
        narrow = kept <= 2 * kept.float().mean()
        return [stepped.subset(narrow.nonzero()[:, 0]).trimmed(), stepped.subset((~narrow).nonzero()[:, 0])]

    def backtrack(self, group: _Group, index: torch.Tensor, pick: torch.Tensor) -> torch.Tensor:
        """The option of every GT [n, K] of final candidates ``pick`` [n] of the group's entries ``index`` [n]."""
        n_options = len(self.power)
        rows = group.rows[index]
        picks = torch.zeros(len(rows), self.cfg.num_gts, dtype=torch.long)
        local = torch.arange(len(rows))
        picks[local, self.order[rows, 0]] = pick % n_options
        state = pick // n_options
        for position, front in enumerate(reversed(group.history), start=1):
            flat = front[index].gather(-1, state[:, None])[:, 0].long()
            picks[local, self.order[rows, position]], state = flat % n_options, flat // n_options
        return picks

    def _finish(self, group: _Group, out: FrontierPicks, reached_all, reached_safe, violates) -> None:
        """The best complete choices of a group at the last step; a borderline compliant one is taken only once
        the env's rates pass it, else the next best (checked ``CHECK_ROUND`` at a time: the same picks as one by
        one, in fewer rounds where many borderline choices fail)."""
        value, tier, alive_all, alive_ok, _ = self._candidates(group)
        minus = torch.full_like(value, -float("inf"))
        rows, every = group.rows, torch.arange(len(group.rows))
        scored_all = torch.where(alive_all, value, minus)
        out.best[rows] = self.backtrack(group, every, scored_all.argmax(-1))
        reached_all[rows] = scored_all.max(-1).values
        reached_safe[rows] = torch.where(alive_ok & (tier == SAFE), value, minus).max(-1).values
        out.width[rows] = group.width
        score = torch.where(alive_ok, value, minus)
        # the compliant candidates best first, ties by index (as max picks them), taken CHECK_ROUND at a time: each
        # row's first one that is SAFE or passes the env's rates; a row with none left picks index 0, as max would
        order = torch.sort(score, dim=-1, descending=True, stable=True).indices
        pending, start = every, 0
        while len(pending):
            columns = order[pending, start:start + CHECK_ROUND]  # [n, m]
            if columns.shape[1] == 0:  # every candidate failed: as max, index 0, which is not compliant now
                columns = torch.zeros(len(pending), 1, dtype=torch.long)
                out.ok[rows[pending]] = self.backtrack(group, pending, columns[:, 0])
                out.has_ok[rows[pending]] = False
                break
            n, m = columns.shape
            values = score[pending[:, None], columns]
            has_ok = values > -float("inf")
            columns = torch.where(has_ok, columns, 0)
            flat_rows = pending.repeat_interleave(m)
            ok = self.backtrack(group, flat_rows, columns.flatten()).view(n, m, -1)
            doubtful = has_ok & (tier[pending[:, None], columns] == BORDERLINE)
            failing = torch.zeros_like(doubtful)
            if bool(doubtful.any()):
                failing[doubtful] = violates(rows[flat_rows.view(n, m)[doubtful]], ok[doubtful])
            accepted = ~failing
            done = accepted.any(-1)
            first = accepted.int().argmax(-1)  # the first accepted column of each row
            chosen = torch.arange(n)[done]
            out.ok[rows[pending[done]]] = ok[chosen, first[done]]
            out.has_ok[rows[pending[done]]] = has_ok[chosen, first[done]]
            pending, start = pending[~done], start + m


def frontier_search(cfg: ScenarioConfig, gain: torch.Tensor, cycles: torch.Tensor, data: torch.Tensor,
                    totals: torch.Tensor, violates: Callable[[torch.Tensor, torch.Tensor], torch.Tensor]
                    ) -> FrontierPicks:
    """Both objectives' best reduced choices at positions' gains [P, K] (``totals``: each option's total power as
    a fraction of P_max, local first). ``violates(rows, picks)`` says whether picks [n, K] at positions ``rows``
    fail C10 in the env's own rates."""
    search = _Search(cfg, gain, cycles, data, totals)
    if gain.shape[0] < BEAM_POSITIONS:  # a few positions (a slot's exact allocation): the first pass costs more
        return search.run(violates)[0]
    _, known_all, known_safe = search.run(violates, beam=BEAM)
    return search.run(violates, known=(known_all, known_safe))[0]
