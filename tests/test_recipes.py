"""The recipes end to end, run as a user runs them (subprocess), on tiny budgets."""

import importlib.util
import json
import subprocess
from pathlib import Path

import pytest
import torch
import yaml
from conftest import ROOT, run_recipe
from torchrl.collectors import RandomPolicy

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.envs.metrics import episode_metrics
from rsma_torchrl.modules.diffusion import NoiseMarginalLogits
from rsma_torchrl.trainers.checkpoint import read_checkpoint
from rsma_torchrl.trainers.curves import curve
from rsma_torchrl.trainers.loops import train

TINY = ["env.num_slots=5", "episodes=2", "eval.every_episodes=1", "eval.episodes=2", "checkpoint.every_episodes=1",
        "replay.batch_size=8", "actor.denoising_steps=3", "logger.log_interval=2",
        "eval.optimality=false", "eval.noise_seeds=0"]
TINY_MLP = [o for o in TINY if not o.startswith("actor.")] + ["actor=mlp"]  # the MLP actor has no chain


def run(recipe: str, run_dir: Path, *overrides: str, check: bool = True) -> subprocess.CompletedProcess:
    proc = run_recipe(recipe, run_dir, *overrides)
    if check:
        assert proc.returncode == 0, proc.stderr[-3000:]
    return proc


def assert_run_artefacts(run_dir: Path, exp_name: str) -> dict:
    assert (run_dir / "checkpoint.pt").is_file()
    assert curve(run_dir, "train", "eta") and curve(run_dir, "eval", "return")
    recorded = yaml.safe_load((run_dir / "config.yaml").read_text())
    assert recorded["config"]["env"]["num_slots"] == 5  # TINY's: the resolved config of this run
    (process,) = recorded["processes"]
    assert process["start_episode"] == 0 and len(process["commit"]) == 40
    assert list((run_dir / "wandb").glob("offline-run-*")), "no offline wandb run"
    path = json.loads((run_dir / "trajectory.json").read_text())
    assert len(path["uav_position"]) == len(path["duration"]) + 1
    return json.loads((run_dir / "eval.json").read_text())


@pytest.mark.parametrize(
    "recipe, overrides, exp_name, agent",
    [
        ("gdrs.py", [], "gdrs-diffusion", "gdrs-diffusion"),
        ("gdrs.py", ["env.decoding=random"], "gdrs-mlp", "gdrs-mlp"),
        ("dqn.py", ["loss.double_dqn=true"], "dqnrs", "dqnrs"),
        ("ppo.py", ["loss.steps_per_batch=5", "loss.epochs=2", "loss.minibatch_size=5"], "ppors", "ppors"),
        ("gdrs.py", ["loss=ppo", "actor=mlp", "loss.steps_per_batch=5", "loss.epochs=1", "loss.minibatch_size=5",
                     "env.access=fdma"], "ppors", "ppors"),
    ],
)
def test_recipe_runs_end_to_end(tmp_path, recipe, overrides, exp_name, agent):
    mlp = agent == "gdrs-mlp" or recipe == "ppo.py" or "actor=mlp" in overrides
    run(recipe, tmp_path, *(TINY_MLP if mlp else TINY), *overrides)
    result = assert_run_artefacts(tmp_path, exp_name)
    assert result["agent"] == agent and result["episodes"] == 2 and result["frames"] == 10
    assert result["updates"] > 0 and "eta" in result


def test_update_scalars_are_logged(tmp_path):
    run("gdrs.py", tmp_path, *TINY, "loss.learn_alpha=true")
    for name in ("loss_actor", "loss_qvalue", "loss_alpha", "alpha", "entropy"):
        assert curve(tmp_path, "update", name), name
    assert curve(tmp_path, "speed", "updates_per_s")


@pytest.mark.long(45)
def test_resume_continues_counters_and_evaluate_writes_json_and_png(tmp_path):
    first, second, evaluation = tmp_path / "first", tmp_path / "second", tmp_path / "eval"
    one = run("gdrs.py", first, *TINY_MLP)
    assert one.returncode == 0
    saved = read_checkpoint(first / "checkpoint.pt")
    run("gdrs.py", second, *TINY_MLP, "episodes=4", f"resume={first / 'checkpoint.pt'}")
    resumed = json.loads((second / "eval.json").read_text())
    assert resumed["episodes"] == 4 and resumed["frames"] == 20
    assert resumed["updates"] > saved["counters"]["updates"]
    assert [step for step, _ in curve(second, "train", "return")] == [3, 4]
    processes = yaml.safe_load((second / "config.yaml").read_text())["processes"]
    assert [p["start_episode"] for p in processes] == [2]  # a new directory: this process only
    run("evaluate.py", evaluation, f"checkpoint={second / 'checkpoint.pt'}", "episodes=2", "optimality=false")
    report = json.loads((evaluation / "metrics.json").read_text())
    assert report["policy"] == "gdrs-mlp" and len(report["trajectory"]["uav_position"]) == 6
    assert (evaluation / "trajectory.png").stat().st_size > 5_000  # a drawn figure (palette PNG)


def test_evaluate_takes_the_mode_over_chain_draws_of_a_diffusion_checkpoint(tmp_path, recipe_config):
    """recipes/evaluate.py mode_draws=N evaluates a GDRS checkpoint with its policy's mode over N chain runs
    (eval.mode_draws), null with the checkpoint's own; a bad N is refused by name."""
    train(recipe_config(*TINY, "logger.mode=disabled"), tmp_path)
    spec = importlib.util.spec_from_file_location("evaluate_recipe", ROOT / "recipes" / "evaluate.py")
    evaluate_recipe = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(evaluate_recipe)
    checkpoint = f"checkpoint={tmp_path / 'checkpoint.pt'}"
    for overrides, draws in (([], None), (["mode_draws=4"], 4)):
        _, policy, name = evaluate_recipe.build(recipe_config(checkpoint, *overrides, name="evaluate"))
        marginal = [m for m in policy.modules() if isinstance(m, NoiseMarginalLogits)]
        assert name == "gdrs-diffusion" and [m.draws for m in marginal] == ([draws] if draws else [])
    for bad in ("0", "true", "2.5"):
        with pytest.raises(ValueError, match=f"mode_draws={bad.title() if bad == 'true' else bad} is invalid"):
            evaluate_recipe.build(recipe_config(checkpoint, f"mode_draws={bad}", name="evaluate"))


@pytest.mark.long(28)
def test_evaluate_reference_policies(tmp_path):
    run("evaluate.py", tmp_path / "hover", "policy=hover", "env.num_slots=3", "optimality=false")
    report = json.loads((tmp_path / "hover" / "metrics.json").read_text())
    assert report["metrics"]["violations"] > 0  # 3 slots cannot finish the tasks (C2)
    assert all(p == [0.0, 0.0, 200.0] for p in report["trajectory"]["uav_position"])
    small = ["env.num_slots=6", "env.area_x=60", "env.area_y=60"]  # a DP of seconds
    run("evaluate.py", tmp_path / "dp", "policy=dp", *small)
    assert json.loads((tmp_path / "dp" / "metrics.json").read_text())["metrics"]["optimality"] == pytest.approx(1.0)


@pytest.mark.parametrize("overrides, message", [(["loss=foo"], "loss"), (["optim.lr_actor=-1"], "optim.lr_actor=-1")])
def test_bad_recipe_input_fails_at_start_naming_the_field(tmp_path, overrides, message):
    """From the command line: a config group that does not exist, and a value out of range."""
    proc = run("gdrs.py", tmp_path, *overrides, check=False)
    assert proc.returncode != 0
    assert message in proc.stderr, proc.stderr[-2000:]


@pytest.mark.parametrize(
    "overrides, message",
    [
        (["actor.denoising_steps=0"], "actor.denoising_steps=0"),
        (["env.num_gts=0"], "ScenarioConfig.num_gts=0"),
        (["logger.mode=cloud"], "logger.mode='cloud'"),
        (["episodes=0"], "episodes=0"),
    ],
)
def test_bad_training_values_fail_before_training_naming_the_field(tmp_path, recipe_config, overrides, message):
    with pytest.raises(ValueError) as err:
        train(recipe_config(*overrides), tmp_path)
    assert message in str(err.value)
    assert not list(tmp_path.rglob("*.csv"))


@pytest.mark.long(130)
def test_gdrs_learns_on_a_small_scenario(tmp_path):
    """K = 2, N = 20, 30 episodes (about 30 s on a fast 2-core CPU, 130 s on a slow one): GDRS's deterministic
    evaluation beats the random policy."""
    run("gdrs.py", tmp_path, "env.num_gts=2", "env.num_slots=20", "episodes=30", "eval.every_episodes=100",
        "eval.optimality=false", "logger.mode=disabled", "seed=0")
    gdrs = json.loads((tmp_path / "eval.json").read_text())["return"]
    env = RsmaMecEnv(ScenarioConfig(num_gts=2, num_slots=20), batch_size=64, seed=0)
    torch.manual_seed(0)
    random_returns = episode_metrics(env.rollout(20, RandomPolicy(env.action_spec)))["return"]
    assert gdrs > float(random_returns.mean()) + 3 * float(random_returns.std()), (gdrs, random_returns.mean())
