"""The DP optimum cache and optimality: equal to a fresh solve, never reused for another scenario or placement,
and exactly 1 for the DP policy itself."""

import json

import pytest
import torch
from conftest import TINY, run_recipe

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.envs.terminals import fixed_layouts
from rsma_torchrl.solvers import optimum as optimum_module
from rsma_torchrl.solvers import reference_policy
from rsma_torchrl.solvers.optimum import dp_optimum, optimum_key, solve_optimum
from rsma_torchrl.trainers.curves import curve
from rsma_torchrl.trainers.evaluation import eval_optima, evaluate
from rsma_torchrl.trainers.loops import train

SMALL = ScenarioConfig(area_x=60.0, area_y=60.0, num_slots=6)  # a few grid cells: the DP takes about a second


def terminals_of(cfg: ScenarioConfig, seed: int):
    env = RsmaMecEnv(cfg, batch_size=1, seed=seed)
    return type(env.terminals)(*(value[0] for value in env.terminals))


def test_cache_equals_a_fresh_solve_and_is_read_back(tmp_path, monkeypatch):
    terminals = terminals_of(SMALL, 0)
    first = dp_optimum(SMALL, terminals, directory=tmp_path)
    fresh = solve_optimum(SMALL, terminals)
    assert first["return"] == pytest.approx(fresh["return"], rel=1e-6)
    monkeypatch.setattr(optimum_module, "solve_optimum", lambda *a, **k: pytest.fail("cache not used"))
    assert dp_optimum(SMALL, terminals, directory=tmp_path) == first


@pytest.mark.parametrize("change", ["scenario", "terminals", "discount"])
def test_a_changed_scenario_placement_or_discount_is_solved_anew(tmp_path, change):
    terminals = terminals_of(SMALL, 0)
    dp_optimum(SMALL, terminals, directory=tmp_path)
    cfg, other, discount = SMALL, terminals, 1.0
    if change == "scenario":
        cfg = SMALL.replace(p_max_mw=1.0)
    elif change == "terminals":
        other = terminals_of(SMALL, 1)
    else:
        discount = 0.9
    assert optimum_key(cfg, other, discount) != optimum_key(SMALL, terminals, 1.0)
    solved = dp_optimum(cfg, other, discount, directory=tmp_path)
    assert solved["return"] == pytest.approx(solve_optimum(cfg, other, discount)["return"], rel=1e-6)
    assert len(list((tmp_path / "dp").glob("*.json"))) == 2


def test_a_file_whose_inputs_differ_is_never_used(tmp_path):
    terminals = terminals_of(SMALL, 0)
    path = tmp_path / "dp" / f"{optimum_key(SMALL, terminals)}.json"
    path.parent.mkdir(parents=True)
    path.write_text(json.dumps({"inputs": {"scenario": "another one"}, "optimum": {"return": 1e9}}))
    assert dp_optimum(SMALL, terminals, directory=tmp_path)["return"] < 1e9


def test_the_dp_policy_has_optimality_one_and_random_decoding_has_none():
    env = RsmaMecEnv(SMALL, batch_size=2, seed=3)
    optima = eval_optima(env)
    metrics, _ = evaluate(reference_policy("dp", env), env, optima=optima)
    assert metrics["optimality"] == pytest.approx(1.0, abs=1e-6)
    hover, _ = evaluate(reference_policy("hover", env), env, optima=optima)
    assert hover["optimality"] < 1.0
    assert eval_optima(RsmaMecEnv(SMALL.replace(decoding="random"), batch_size=2)) is None


def test_training_reports_optimality_in_eval_json_and_csv(tmp_path, recipe_config):
    train(recipe_config(*TINY, "episodes=2", "eval.optimality=true", "env.area_x=60", "env.area_y=60", "actor=mlp",
                        "logger.mode=disabled"), tmp_path)
    result = json.loads((tmp_path / "eval.json").read_text())
    assert 0 < result["optimum"] and result["optimality"] == pytest.approx(result["return"] / result["optimum"])
    assert curve(tmp_path, "eval", "optimality")
    assert torch.isfinite(torch.tensor(result["optimality"]))


@pytest.mark.long(14)
def test_noise_seed_evaluation_reports_the_mean_and_restores_the_chain(tmp_path, recipe_config):
    """eval.noise_seeds=3: eval.json has the mean and spread over 4 noise seeds; the chain's own eval_seed is
    restored, so evaluating the checkpoint gives the fixed-seed figure again. An MLP actor has no noise."""
    train(recipe_config(*TINY, "episodes=2", "eval.every_episodes=100", "eval.noise_seeds=3"), tmp_path / "diffusion")
    result = json.loads((tmp_path / "diffusion" / "eval.json").read_text())
    assert result["return_noise_std"] >= 0 and "return_noise_mean" in result
    assert run_recipe("evaluate.py", tmp_path / "eval", f"checkpoint={tmp_path / 'diffusion' / 'checkpoint.pt'}",
                      "episodes=2", "optimality=false").returncode == 0
    report = json.loads((tmp_path / "eval" / "metrics.json").read_text())["metrics"]
    assert report["return"] == pytest.approx(result["return"], rel=1e-5)
    train(recipe_config(*TINY, "episodes=2", "eval.every_episodes=100", "eval.noise_seeds=3", "actor=mlp"),
          tmp_path / "mlp")
    assert "return_noise_mean" not in json.loads((tmp_path / "mlp" / "eval.json").read_text())


def test_solving_several_layouts_shows_a_progress_bar_and_cached_ones_do_not(tmp_path, monkeypatch, capsys):
    """episode_optima prints a bar of layouts solved (tqdm, on stderr) where two or more are unsolved; solved
    again from the cache, it prints nothing."""
    monkeypatch.setenv("RSMA_TORCHRL_CACHE", str(tmp_path))
    cfg = SMALL.replace(num_slots=3)
    terminals = fixed_layouts(cfg, [0, 1, 2], "cpu")
    first = optimum_module.episode_optima(cfg, terminals)
    err = capsys.readouterr().err
    assert "DP optima" in err and "3/3" in err
    again = optimum_module.episode_optima(cfg, terminals)
    assert capsys.readouterr().err == "" and torch.equal(first, again)
