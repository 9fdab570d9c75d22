"""Reference solvers: the DP against brute force, its replay in the env, and the heuristics below it."""

import json
import math
import subprocess
import sys
from itertools import product
from pathlib import Path

import pytest
import torch
from tensordict.nn import TensorDictModuleBase
from torchrl.collectors import RandomPolicy

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.analysis.decoding_study import decoding_study
from rsma_torchrl.envs.physics.channel import channel_gain
from rsma_torchrl.envs.physics.computing import processed_data
from rsma_torchrl.envs.physics.multiple_access import all_orders, uplink_rates
from rsma_torchrl.objectives import make_gdrs
from rsma_torchrl.objectives.configs import DiffusionActorConfig
from rsma_torchrl.solvers import (
    REFERENCE_POLICIES,
    CentroidPolicy,
    ExactAllocationPolicy,
    HoverFullPowerPolicy,
    TablePolicy,
    allocation_table,
    follow,
    greedy_policy,
    reference_policy,
    solve,
    start_state,
)
from rsma_torchrl.solvers.allocation import position_grid
from rsma_torchrl.solvers.dynamic_programming import index_action
from rsma_torchrl.solvers.optimum import dp_optimum
from rsma_torchrl.solvers.policies import flat_state
from rsma_torchrl.solvers.scoring import choice_throughputs
from rsma_torchrl.solvers.solvability import orders_searched, reducible, solvable
from rsma_torchrl.trainers.evaluation import evaluate

TINY = ScenarioConfig(num_gts=1, num_slots=2, area_x=20.0, area_y=20.0, h_max=110.0, start_h=110.0, t_max=2.0,
                      n_duration=2, num_submessages=1, split_ratios=(1.0,), power_levels=(0.0, 1.0),
                      layout="explicit", gt_positions=((15.0, 5.0),), task_cycles=(2000.0,), task_data=(0.001,))
SMALL = ScenarioConfig(area_x=100.0, area_y=100.0, num_slots=15)


def solved(cfg, seed=0):
    env = RsmaMecEnv(cfg, batch_size=1, seed=seed)
    lay = env.terminals
    table = allocation_table(cfg, lay.gt_position[0], lay.task_cycles[0], lay.task_data[0])
    return env, table, solve(cfg, table)


def test_dp_equals_brute_force_over_every_action_sequence():
    env, table, solution = solved(TINY)
    nvec = env.action_branches.nvec
    singles = torch.tensor(list(product(*[range(n) for n in nvec])))
    n = len(singles)
    first, second = singles.repeat_interleave(n, 0), singles.repeat(n, 1)
    brute = RsmaMecEnv(TINY, batch_size=n * n)
    td = brute.reset()
    total = torch.zeros(n * n)
    for actions in (first, second):
        td["action"] = brute.action_branches.encode(actions)
        td = brute.step(td)["next"]
        total += td["reward"].squeeze(-1)
    optimum = float(solution.values[0, start_state(TINY)])
    assert float(total.max()) == pytest.approx(optimum, rel=1e-5)
    assert float(follow(TINY, table, solution)["rewards"].sum()) == pytest.approx(optimum, rel=1e-5)


def test_replaying_the_dp_policy_gives_the_dp_return():
    env, table, solution = solved(SMALL)
    metrics, _ = evaluate(TablePolicy(SMALL, table, solution.model, solution.policy), env)
    assert metrics["c2_satisfied"] == 1.0
    assert metrics["return"] == pytest.approx(float(solution.values[0, start_state(SMALL)]), rel=1e-5)


def test_heuristics_and_agents_are_at_most_the_dp_optimum():
    env, table, solution = solved(SMALL)
    optimum = float(solution.values[0, start_state(SMALL)])
    torch.manual_seed(0)
    others = {
        "greedy": TablePolicy(SMALL, table, solution.model, greedy_policy(solution.model)),
        "centroid": CentroidPolicy(SMALL),
        "hover": HoverFullPowerPolicy(env),
        "random": RandomPolicy(env.action_spec),
        "gdrs_untrained": make_gdrs(env, DiffusionActorConfig(denoising_steps=5)).eval_policy,
    }
    returns = {name: evaluate(policy, env)[0]["return"] for name, policy in others.items()}
    assert all(value <= optimum * (1 + 1e-6) for value in returns.values()), (optimum, returns)
    assert returns["greedy"] > returns["random"]


def test_discount_and_decoding_are_checked():
    env, table, _ = solved(SMALL)
    with pytest.raises(ValueError, match="discount"):
        solve(SMALL, table, discount=1.5)
    with pytest.raises(ValueError, match="decoding"):
        allocation_table(SMALL.replace(decoding="random"), env.terminals.gt_position[0], env.terminals.task_cycles[0],
                         env.terminals.task_data[0])


def test_k5_is_exact_where_reducible_and_coordinate_ascent_labels_the_rest():
    cfg = ScenarioConfig(num_gts=5, area_x=20.0, area_y=20.0, num_slots=3)
    gts = RsmaMecEnv(cfg, batch_size=1).terminals
    assert allocation_table(cfg, gts.gt_position[0], gts.task_cycles[0], gts.task_data[0]).exact
    unequal = cfg.replace(split_ratios=(0.3, 0.7))  # priority order: sub-messages interleave, 16^5 choices
    assert not reducible(unequal)
    table = allocation_table(unequal, gts.gt_position[0], gts.task_cycles[0], gts.task_data[0])
    assert not table.exact and torch.isfinite(table.throughput_all).all()


SCENARIOS = [dict(), dict(access="noma"), dict(access="fdma"), dict(decoding="gain", split_ratios=(0.3, 0.7)),
             dict(r_min=0.0), dict(power_levels=(0.0, 0.5, 1.0), num_gts=2),
             dict(num_submessages=3, split_ratios=(1 / 3, 1 / 3, 1 / 3), power_levels=(0.0, 0.5, 1.0)),
             dict(p_max_mw=10.0, num_gts=4, power_levels=(0.0, 0.5, 1.0))]


@pytest.mark.parametrize("changes", SCENARIOS, ids=lambda c: ",".join(f"{k}={v}" for k, v in c.items()) or "default")
def test_the_reduced_enumeration_finds_the_full_ones_best_values(changes):
    """Wherever it applies, the total-power enumeration gives the full enumeration's best A at every position
    (to the float32 rounding of the split sum the env computes: 1e-4 relative, at most 5e-5 seen on the default
    area) and the same positions without a C10-compliant choice; its choices reach that A in the env's own rate
    function."""
    cfg = ScenarioConfig(area_x=40.0, area_y=40.0, **changes)
    assert reducible(cfg)
    for seed in range(2):
        gts = RsmaMecEnv(cfg, batch_size=1, seed=seed).terminals
        args = gts.gt_position[0], gts.task_cycles[0], gts.task_data[0]
        full, reduced = allocation_table(cfg, *args, reduce=False), allocation_table(cfg, *args)
        assert full.exact and reduced.exact
        feasible = torch.isfinite(full.throughput_ok)
        assert torch.equal(feasible, torch.isfinite(reduced.throughput_ok))
        torch.testing.assert_close(reduced.throughput_ok[feasible], full.throughput_ok[feasible], rtol=1e-4, atol=0)
        torch.testing.assert_close(reduced.throughput_all, full.throughput_all, rtol=1e-4, atol=0)
        gain = channel_gain(position_grid(cfg).reshape(-1, 3), gts.gt_position[0], cfg)
        rate, _ = choice_throughputs(cfg, gain, reduced.choice_all.reshape(-1, 1, 2 * cfg.num_gts), *args[1:])
        torch.testing.assert_close(rate[:, 0], full.throughput_all.flatten(), rtol=1e-4, atol=0)



class Replay(TensorDictModuleBase):
    """Plays a fixed sequence of one-hot actions [N, ...], one a slot."""

    in_keys, out_keys = ["slot"], ["action"]

    def __init__(self, actions: torch.Tensor) -> None:
        super().__init__()
        self.actions = actions

    def forward(self, tensordict):
        return tensordict.set("action", self.actions[tensordict["slot"][..., 0].clamp(max=len(self.actions) - 1)])


@pytest.mark.parametrize("num_gts", [3, 4])
def test_exact_allocation_after_the_dps_own_motions_is_the_dp_policy(num_gts):
    """ExactAllocationPolicy solves each slot's offloading and power at the position the wrapped policy's motion
    reaches, without the layout's table: after the DP policy's motions it earns the DP policy's return (1e-5: a
    near-tie may go either way between CPUs), and after another policy's motions the return of the table's
    allocation after the same motions."""
    # C10 binds (r_min = 2) at a penalty small enough that the compliant best and the penalised best each win somewhere
    cfg = SMALL.replace(num_gts=num_gts, num_slots=6, r_min=2.0, penalty=2.0)
    env, table, solution = solved(cfg, seed=1)
    dp = TablePolicy(cfg, table, solution.model, solution.policy)
    optimum, expected = evaluate(dp, env)
    metrics, rollout = evaluate(ExactAllocationPolicy(cfg, dp), env)
    motions = env.action_branches.decode(rollout["action"][0])[:, :3]
    assert torch.equal(motions, env.action_branches.decode(expected["action"][0])[:, :3])
    assert metrics["return"] == pytest.approx(optimum["return"], rel=1e-5)
    torch.manual_seed(0)  # random motions, the same for both: the hybrid's and the table's allocation after them
    random = Replay(torch.stack([env.action_spec.rand()[0] for _ in range(cfg.num_slots)]))
    hybrid, moved = evaluate(ExactAllocationPolicy(cfg, random), env)
    index = env.action_branches.decode(moved["action"][0])
    motion = (index[:, 0] * 3 + index[:, 1]) * cfg.n_duration + index[:, 2]
    tabled = index_action(cfg, table, solution.model, flat_state(cfg, moved["uav_position"][0]), motion)
    replayed, _ = evaluate(Replay(env.action_branches.encode(tabled)), env)
    assert hybrid["return"] == pytest.approx(replayed["return"], rel=1e-5)


def test_decoding_study_rows():
    rows = {r["policy"]: r for r in decoding_study(ScenarioConfig(), samples=300)}
    assert rows["optimal"]["optimal_share"] == 1.0 and rows["optimal"]["worst_loss_pct"] == 0.0
    assert rows["priority"]["mean_loss_pct"] == pytest.approx(rows["gain"]["mean_loss_pct"])  # equal mu
    assert all(0 <= r["mean_loss_pct"] <= r["worst_loss_pct"] for r in rows.values())
    assert rows["random"]["mean_loss_pct"] > rows["priority"]["mean_loss_pct"]
    assert decoding_study(ScenarioConfig(num_gts=5), samples=20)[0]["num_gts"] == 4  # 8 sub-messages at most


def test_reference_recipe_writes_its_outputs(tmp_path):
    root = Path(__file__).resolve().parents[1]
    cmd = [sys.executable, str(root / "recipes" / "reference.py"), "env.area_x=50", "env.area_y=50",
           "env.num_slots=5", "study.samples=100", f"out_dir={tmp_path}", f"hydra.run.dir={tmp_path / 'hydra'}"]
    proc = subprocess.run(cmd, cwd=root, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr[-2000:]
    report = json.loads((tmp_path / "reference.json").read_text())
    names = [p["policy"] for p in report["policies"]]
    assert names == ["dp_optimal", "greedy", "centroid"]
    assert report["policies"][0]["return"] >= max(p["return"] for p in report["policies"]) - 1e-4
    for name in ("reference.csv", "decoding_order.csv", "dp_trajectory.png", "decoding_order.png"):
        assert (tmp_path / name).stat().st_size > 0


@pytest.mark.parametrize("name", REFERENCE_POLICIES)
def test_every_reference_policy_comes_from_one_factory(name):
    env = RsmaMecEnv(TINY, batch_size=3, seed=0)
    metrics, rollout = evaluate(reference_policy(name, env), env)
    assert rollout["next", "reward"].shape == (3, TINY.num_slots, 1) and math.isfinite(metrics["return"])
    if name == "dp":
        gts = env.terminals
        table = allocation_table(TINY, gts.gt_position[0], gts.task_cycles[0], gts.task_data[0])
        optimum = float(solve(TINY, table, 1.0).values[0, start_state(TINY)])
        assert metrics["return"] == pytest.approx(optimum, rel=1e-5)


def test_reference_factory_refuses_unknown_names_and_solving_random_layouts():
    env = RsmaMecEnv(TINY, batch_size=1)
    with pytest.raises(ValueError, match="policy='oracle' is invalid"):
        reference_policy("oracle", env)
    with pytest.raises(ValueError, match="env.layout must be 'fixed' or 'explicit'"):
        reference_policy("dp", RsmaMecEnv(ScenarioConfig(num_slots=2, layout="random"), batch_size=1))


OPTIMAL_K2 = ScenarioConfig(area_x=60.0, area_y=60.0, num_slots=15, num_gts=2, decoding="optimal")


@pytest.mark.parametrize("access", ["rsma", "noma"])
def test_optimal_decoding_scores_each_choice_at_the_order_the_env_picks(access):
    """Under decoding='optimal' the table's A is at least the priority order's at every position, above it
    somewhere, and its best choices reach that A in the env's own slot rates (every order searched there)."""
    cfg = OPTIMAL_K2.replace(access=access)
    gts = RsmaMecEnv(cfg, batch_size=1).terminals
    args = gts.gt_position[0], gts.task_cycles[0], gts.task_data[0]
    best, priority = allocation_table(cfg, *args), allocation_table(cfg.replace(decoding="priority"), *args)
    assert best.exact and reducible(cfg) == (access == "noma")
    assert bool((best.throughput_all >= priority.throughput_all * (1 - 1e-6)).all())
    assert bool((best.throughput_all > priority.throughput_all * (1 + 1e-4)).any())
    k = cfg.num_gts
    choice = best.choice_all.reshape(-1, 2 * k)
    offload = choice[:, :k] == 1
    fractions = torch.tensor(RsmaMecEnv(cfg).action_branches.power_fractions)[choice[:, k:]]
    gain = channel_gain(position_grid(cfg).reshape(-1, 3), args[0], cfg)
    t = torch.ones(len(choice), 1)
    rate = uplink_rates(gain, offload, fractions, cfg, permutations=all_orders(cfg.num_messages),
                        optimal_inputs=(offload, args[1].expand_as(gain), args[2].expand_as(gain), t))
    processed = processed_data(offload, rate / cfg.rate_unit, args[1], args[2], t, cfg.f_uav, cfg.f_gt)
    torch.testing.assert_close(cfg.reward_scale * processed.sum(-1), best.throughput_all.flatten(), rtol=1e-5, atol=0)


def test_the_dp_under_the_optimal_order_is_what_its_replay_earns():
    env, table, solution = solved(OPTIMAL_K2)
    metrics, _ = evaluate(TablePolicy(OPTIMAL_K2, table, solution.model, solution.policy), env)
    assert table.exact
    assert metrics["return"] == pytest.approx(float(solution.values[0, start_state(OPTIMAL_K2)]), rel=1e-5)


def test_rsma_under_the_optimal_order_beyond_two_gts_is_labelled_approximate():
    cfg = ScenarioConfig(area_x=20.0, area_y=20.0, num_slots=3, decoding="optimal")  # 4,096 choices x 720 orders
    assert orders_searched(cfg) == 720 and orders_searched(cfg.replace(access="noma")) == 6
    gts = RsmaMecEnv(cfg, batch_size=1).terminals
    table = allocation_table(cfg, gts.gt_position[0], gts.task_cycles[0], gts.task_data[0])
    assert not table.exact and torch.isfinite(table.throughput_all).all()


def test_the_optimum_is_refused_where_the_optimal_order_search_is_not_exact():
    assert solvable(OPTIMAL_K2) and solvable(OPTIMAL_K2.replace(num_gts=4, access="noma"))
    assert not solvable(OPTIMAL_K2.replace(num_gts=3)) and not solvable(OPTIMAL_K2.replace(decoding="random"))
    assert solvable(OPTIMAL_K2.replace(num_gts=8, access="fdma"))  # FDMA has no order to search
    with pytest.raises(ValueError, match="num_gts <= 2 for rsma"):
        dp_optimum(OPTIMAL_K2.replace(num_gts=3), RsmaMecEnv(OPTIMAL_K2.replace(num_gts=3)).terminals)
