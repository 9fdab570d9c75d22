"""One policy for every layout: the task sizes in the observation, held-out layouts whose seeds the training never
uses, their per-layout results, and the generalisation pipeline end to end."""

import json
import math
import os
import subprocess
import sys

import pytest
import torch
from conftest import ROOT

from rsma_torchrl.envs import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.envs.observation import observation_size
from rsma_torchrl.envs.terminals import fixed_layouts
from rsma_torchrl.experiments.aggregate import read_csv
from rsma_torchrl.experiments.generalisation import comparisons, summary
from rsma_torchrl.solvers.optimum import optimum_key
from rsma_torchrl.trainers.builders import make_env, make_eval_env, validate_training_config
from rsma_torchrl.trainers.training_config import TrainingConfig

CROSS = ["env.layout=random", "env_seed=1000", "eval.layouts=fixed", "eval.layout_seed=0", "eval.episodes=6"]


def test_observe_tasks_appends_each_gt_task_scaled_by_its_range():
    cfg = ScenarioConfig(layout="explicit", gt_positions=((0, 0), (500, 1000), (1000, 250)),
                         task_cycles=(500.0, 1500.0, 2500.0), task_data=(1000.0, 1250.0, 1500.0), observe_tasks=True)
    env = RsmaMecEnv(cfg)
    obs = env.reset()["observation"][0]
    assert obs.shape == (5 * 3 + 5,) == (observation_size(cfg),)
    # C_k in (500, 2500): 0, 0.5, 1; D_k in (1000, 1500): 0, 0.5, 1
    assert obs[-6:].tolist() == [0.0, 0.5, 1.0, 0.0, 0.5, 1.0]
    plain = RsmaMecEnv(cfg.replace(observe_tasks=False)).reset()["observation"][0]
    assert plain.shape == (3 * 3 + 5,) and torch.equal(plain, obs[:-6])


def test_observe_tasks_with_a_range_of_one_value_observes_zero():
    cfg = ScenarioConfig(task_cycles_range=(800.0, 800.0), observe_tasks=True)
    obs = RsmaMecEnv(cfg, batch_size=2).reset()["observation"]
    assert torch.isfinite(obs).all() and obs[:, -6:-3].eq(0).all()


@pytest.mark.parametrize("field", ["observe_tasks", "observe_scenario"])
def test_an_observation_field_is_validated_and_leaves_the_dp_optimum_key_alone(field):
    with pytest.raises(ValueError, match=f"{field}=1 is invalid: must be true or false"):
        ScenarioConfig(**{field: 1})
    cfg = ScenarioConfig()
    terminals = fixed_layouts(cfg, [0], "cpu")
    one = type(terminals)(*(x[0] for x in terminals))
    assert optimum_key(cfg, one) == optimum_key(cfg.replace(**{field: True}), one)


def test_observe_scenario_adds_each_family_parameter_over_itself_plus_the_papers_value():
    """B, f_u, f_gt, P_max, r_min as x / (x + x_paper), after the UAV's and the slot's features: 0.5 each at the
    paper's values; B = 0.1 MHz -> 1/11, f_u = 100 -> 1/4, r_min = 1 -> 5/6 (by hand). The flat layout is otherwise
    the plain one's, observation_parts reads the 10 context features, and the gym front observes the same vector."""
    from rsma_torchrl.envs.gym_env import RsmaMecGymEnv
    from rsma_torchrl.envs.observation import observation_parts

    k = 3
    for changes, expected in (({}, [0.5] * 5), ({"bandwidth_hz": 1e5, "f_uav": 100.0, "r_min": 1.0},
                                                [1 / 11, 0.25, 0.5, 0.5, 5 / 6])):
        cfg = ScenarioConfig(observe_scenario=True, observe_tasks=True, **changes)
        obs = RsmaMecEnv(cfg, seed=4).reset()["observation"][0]
        assert obs.shape == (5 * k + 10,) == (observation_size(cfg),)
        torch.testing.assert_close(obs[2 * k + 5:2 * k + 10], torch.tensor(expected), rtol=0, atol=1e-7)
        plain = RsmaMecEnv(cfg.replace(observe_scenario=False), seed=4).reset()["observation"][0]
        assert torch.equal(torch.cat([obs[:2 * k + 5], obs[2 * k + 10:]]), plain)
        gts, context = observation_parts(obs, k, True, True)
        assert gts.shape == (k, 5) and torch.equal(context[5:], obs[2 * k + 5:2 * k + 10])
        gym_obs, _ = RsmaMecGymEnv(cfg, seed=4).reset()
        assert gym_obs.shape == (5 * k + 10,) and torch.equal(torch.as_tensor(gym_obs), obs)


def test_fixed_held_out_layouts_are_the_per_layout_runs_layouts(recipe_config):
    cfg = recipe_config(*CROSS, "population=2")
    env = make_eval_env(cfg, population=2)
    assert env.terminals_pinned and env.batch_size == (12,)
    for copy, seed in enumerate(TrainingConfig.of(cfg).held_out_seeds * 2):
        own = RsmaMecEnv(ScenarioConfig(), seed=seed).terminals  # what a run with env_seed=seed trains on
        assert torch.equal(env.terminals.gt_position[copy], own.gt_position[0])
        assert torch.equal(env.terminals.task_data[copy], own.task_data[0])
    env.reset()
    assert torch.equal(env.reset()["gt_position"], env.terminals.gt_position)  # pinned: every episode


def test_held_out_seeds_that_the_training_uses_are_refused(recipe_config):
    cfg = recipe_config(*CROSS, "population=3")
    assert set(TrainingConfig.of(cfg).held_out_seeds).isdisjoint(TrainingConfig.of(cfg).training_seeds)
    validate_training_config(cfg)
    for overrides in (["env_seed=4"], ["env_seed=null", "seed=5"], ["eval.layout_seed=999"]):
        with pytest.raises(ValueError, match="env_seed=.*held-out layouts"):
            validate_training_config(recipe_config(*CROSS, "population=3", *overrides))
    drawn = recipe_config("env.layout=random", "env_seed=100000")  # eval.layouts=drawn: the seed layout_seed
    with pytest.raises(ValueError, match="env_seed=100000"):
        validate_training_config(drawn)
    with pytest.raises(ValueError, match="eval.layouts='fixed' is invalid: must be 'drawn' unless env.layout=random"):
        validate_training_config(recipe_config("eval.layouts=fixed"))
    with pytest.raises(ValueError, match="eval.layouts='some' is invalid"):
        validate_training_config(recipe_config(*CROSS[:-2], "eval.layouts=some"))


def test_training_layouts_never_include_a_held_out_layout(recipe_config):
    """Every layout the training envs draw in 50 episodes of 4 copies differs from every held-out layout."""
    cfg = recipe_config(*CROSS, "num_envs=4", "env.num_slots=1")
    held = make_eval_env(cfg).terminals.gt_position.flatten(1)
    env = make_env(cfg, cfg.num_envs, cfg.env_seed)
    seen = []
    for _ in range(50):
        seen.append(env.reset()["gt_position"].flatten(1))
    seen = torch.cat(seen)
    assert len(torch.unique(seen, dim=0)) == len(seen)  # a new layout every episode and copy
    assert torch.cdist(seen, held).min() > 1.0  # metres: no training layout is a held-out one


@pytest.mark.long(20)
def test_generalisation_micro_pipeline_reports_every_held_out_layout(tmp_path):
    out = tmp_path / "results"
    cmd = [sys.executable, str(ROOT / "recipes" / "experiments.py"), "figure=generalisation", "profile=micro",
           f"results_dir={out}", "threads=1", "population=2", "eval.optimality=true", "eval.episodes=3",
           f"learning_dir={ROOT / 'results' / 'learning'}"]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600,
                          env={**os.environ, "PYTHONUNBUFFERED": "1", "OMP_NUM_THREADS": "1"})
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    result = json.loads((out / "sac_mlp" / "member_1" / "eval.json").read_text())
    held = result["held_out"]
    assert held["seeds"] == [0, 1, 2] and held["layouts"] == "fixed"
    assert all(math.isclose(r / o, q, rel_tol=1e-9) for r, o, q in zip(held["return"], held["optimum"],
                                                                        held["optimality"]))
    assert math.isclose(result["optimality"], sum(held["optimality"]) / 3, rel_tol=1e-9)
    assert math.isclose(result["optimality_worst"], min(held["optimality"]), rel_tol=1e-9)
    rows = read_csv(out / "layouts.csv")
    assert {(r["method"], r["seed"], r["layout_seed"]) for r in rows if r["method"] == "sac_mlp"} == {
        (m, s, k) for m in ["sac_mlp"] for s in (0, 1) for k in (0, 1, 2)}
    per_layout = [r for r in rows if r["method"] == "sac_mlp-per-layout"]
    assert [r["layout_seed"] for r in per_layout] == [0, 1, 2, 3, 4]  # the committed runs on layouts 0-4
    table = {r["method"]: r for r in read_csv(out / "summary.csv")}
    assert table["sac_mlp"]["layouts"] == 3 and table["sac_mlp"]["seeds"] == 2
    pairs = {(r["a"], r["b"]): r for r in read_csv(out / "comparisons.csv")}
    assert pairs[("sac_mlp", "sac_mlp-per-layout")]["layouts"] == 3  # the layouts both have
    assert (out / "held_out.png").stat().st_size > 5_000


def test_summary_and_comparisons_on_hand_made_rows():
    rows = [{"method": m, "seed": s, "layout_seed": k, "optimality": v, "episodes": 5}
            for m, s, k, v in [("a", 0, 0, 0.9), ("a", 1, 0, 0.7), ("a", 0, 1, 1.0), ("a", 1, 1, 1.0),
                               ("centroid", 0, 0, 0.9), ("centroid", 0, 1, 0.9)]]
    table = {r["method"]: r for r in summary(rows)}
    assert math.isclose(table["a"]["mean"], 0.9) and math.isclose(table["a"]["worst"], 0.8)
    assert table["a"]["worst_layout"] == 0 and math.isclose(table["a"]["worst_run"], 0.7)
    assert table["a"]["seed_means"] == "0.9500 0.8500"
    (pair,) = comparisons(rows)
    assert (pair["a"], pair["b"], pair["layouts"]) == ("a", "centroid", 2)
    assert math.isclose(pair["diff_mean"], 0.0, abs_tol=1e-12)  # (0.8 - 0.9 + 1.0 - 0.9) / 2


def test_the_generalisation_grid_composes_every_method_with_held_out_layouts_the_training_never_uses():
    from hydra import compose, initialize_config_dir

    conf = ROOT / "recipes" / "conf"
    with initialize_config_dir(config_dir=str(conf), version_base=None):
        grid = compose("experiments", overrides=["figure=generalisation", "profile=generalise"],
                       return_hydra_config=True)
        methods = str(grid.hydra.sweeper.params.method).split(",")
        assert "centroid" in methods and {"sac_mlp", "gdrs_tuned"} <= set(methods)
        for method in methods:
            cfg = compose("experiments", overrides=["figure=generalisation", "profile=generalise", f"method={method}"])
            assert cfg.env.layout == "random" and cfg.env.observe_tasks and cfg.eval.layouts == "fixed"
            assert TrainingConfig.of(cfg).held_out_seeds == list(range(20)) and cfg.episodes == 500
            if cfg.method.kind == "train":
                validate_training_config(cfg)  # the held-out seeds are disjoint from the training ones
                assert set(TrainingConfig.of(cfg).held_out_seeds).isdisjoint(TrainingConfig.of(cfg).training_seeds)
            assert set(cfg.figure.per_layout) <= set(methods)
