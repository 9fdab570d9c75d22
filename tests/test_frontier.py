"""The frontier search (``solvers/frontier.py``): today's enumeration's answers at K <= 6, both objectives, every
borderline C10 case judged by the env's rates, and a refusal by name where one position's front would not fit."""

import pytest
import torch

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.envs.physics.channel import channel_gain
from rsma_torchrl.solvers import allocation, frontier
from rsma_torchrl.solvers.allocation import allocation_table, position_grid
from rsma_torchrl.solvers.scoring import choice_throughputs

SCENARIOS = [dict(num_gts=4, r_min=1.0), dict(num_gts=5), dict(num_gts=6, r_min=0.5),
             dict(num_gts=5, access="noma", r_min=1.0), dict(num_gts=5, access="fdma", r_min=0.5),
             dict(num_gts=5, decoding="gain", r_min=1.0), dict(num_gts=4, r_min=0.0, power_levels=(0.0, 0.5, 1.0))]


def tables(cfg, seed, monkeypatch):
    """The table searched along the order, and the one enumerated over every reduced choice."""
    gts = RsmaMecEnv(cfg, batch_size=1, seed=seed).terminals
    args = gts.gt_position[0], gts.task_cycles[0], gts.task_data[0]
    searched = allocation_table(cfg, *args)
    with monkeypatch.context() as patch:
        patch.setattr(allocation, "frontier_applies", lambda cfg: False)
        enumerated = allocation_table(cfg, *args)
    return searched, enumerated, args


def assert_same(searched, enumerated):
    """Same best A (both scored by the env's reduced rates; 1e-5 for a tie broken the other way) and the same
    positions without a compliant choice."""
    feasible = torch.isfinite(enumerated.throughput_ok)
    assert torch.equal(feasible, torch.isfinite(searched.throughput_ok))
    torch.testing.assert_close(searched.throughput_ok[feasible], enumerated.throughput_ok[feasible], rtol=1e-5, atol=0)
    torch.testing.assert_close(searched.throughput_all, enumerated.throughput_all, rtol=1e-5, atol=0)


@pytest.mark.parametrize("changes", SCENARIOS, ids=lambda c: ",".join(f"{k}={v}" for k, v in c.items()))
def test_the_frontier_search_finds_the_enumerations_best_at_every_position(changes, monkeypatch):
    cfg = ScenarioConfig(area_x=80.0, area_y=80.0, **changes)
    for seed in range(2):
        searched, enumerated, args = tables(cfg, seed, monkeypatch)
        assert_same(searched, enumerated)
        gain = channel_gain(position_grid(cfg).reshape(-1, 3), args[0], cfg)
        _, c10 = choice_throughputs(cfg, gain, searched.choice_ok.reshape(-1, 1, 2 * cfg.num_gts), *args[1:])
        assert not bool(c10[torch.isfinite(searched.throughput_ok.flatten())].any())  # compliant in the env's own rates


def test_borderline_choices_are_judged_by_the_env_and_the_best_compliant_one_is_kept(monkeypatch):
    """With a band so wide that most offloading choices are borderline, the env judges them (``violates`` runs,
    and fails some), and the compliant best is still the enumeration's: a pick the env refuses is replaced by the
    next best, never kept, never lost."""
    cfg = ScenarioConfig(num_gts=4, area_x=60.0, area_y=60.0, r_min=1.0)
    calls = []
    search = frontier.frontier_search

    def counted(cfg, gain, cycles, data, totals, violates):
        def judged(rows, picks):
            failing = violates(rows, picks)
            calls.append((len(rows), int(failing.sum())))
            return failing
        return search(cfg, gain, cycles, data, totals, judged)

    monkeypatch.setattr(frontier, "C10_BAND", 0.9)
    monkeypatch.setattr(allocation, "frontier_search", counted)
    searched, enumerated, _ = tables(cfg, 3, monkeypatch)
    assert sum(failed for _, failed in calls) > 0 and sum(n for n, _ in calls) > sum(f for _, f in calls)
    assert_same(searched, enumerated)


def test_no_bound_and_no_split_change_nothing(monkeypatch):
    """The pruning by bounds and the splitting of wide groups only save work: without them, the same table."""
    cfg = ScenarioConfig(num_gts=6, area_x=80.0, area_y=80.0, r_min=0.5)
    gts = RsmaMecEnv(cfg, batch_size=1, seed=1).terminals
    args = gts.gt_position[0], gts.task_cycles[0], gts.task_data[0]
    pruned = allocation_table(cfg, *args)
    monkeypatch.setattr(frontier._Search, "bound", lambda self, rows, position, x: (torch.full_like(x, 1e30),) * 2)
    monkeypatch.setattr(frontier, "CANDIDATE_BUDGET", 1 << 40)
    plain = allocation_table(cfg, *args)
    for name in ("throughput_ok", "throughput_all", "choice_ok", "choice_all"):
        assert torch.equal(getattr(pruned, name), getattr(plain, name)), name


def test_a_front_that_would_not_fit_is_refused_naming_num_gts(monkeypatch):
    cfg = ScenarioConfig(num_gts=8)
    monkeypatch.setattr(frontier, "MAX_FRONT_BYTES", 10_000)
    gts = RsmaMecEnv(cfg, batch_size=1, seed=0).terminals
    with pytest.raises(ValueError, match=r"num_gts=8 is invalid for the exact allocation: .* GB"):
        allocation_table(cfg, gts.gt_position[0], gts.task_cycles[0], gts.task_data[0])


def test_the_candidates_order_is_torchs_stable_argsort():
    """frontier's numpy-keyed sort orders as ``torch.argsort(stable=True)``: ties (repeated values, zeros, the
    padding's +inf) by index."""
    generator = torch.Generator().manual_seed(0)
    x = torch.randint(0, 50, (64, 300), generator=generator).float() * torch.rand(1, generator=generator)
    x[:, -40:] = float("inf")
    x[:, :5] = 0.0
    assert torch.equal(frontier._stable_order(x), torch.argsort(x, dim=-1, stable=True))


def test_the_frontier_search_finds_the_enumerations_best_at_eight_terminals(monkeypatch):
    """K = 8, the largest K the enumeration of 5^K choices reaches in a test's time (99 positions, ~5 s)."""
    cfg = ScenarioConfig(num_gts=8, area_x=20.0, area_y=20.0, r_min=0.5)
    searched, enumerated, _ = tables(cfg, 0, monkeypatch)
    assert_same(searched, enumerated)
