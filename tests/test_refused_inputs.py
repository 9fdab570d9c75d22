"""Inputs that once ended in a bare traceback or passed silently: each refused (or handled) with a message that
names the field, file or variable."""

import glob
import os
import warnings
from pathlib import Path

import numpy as np
import pytest
import torch
from conftest import TINY_CHAIN, run_recipe

from rsma_torchrl.envs import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.envs.gym_env import RsmaMecGymEnv
from rsma_torchrl.envs.gym_vector_env import RsmaMecVectorEnv
from rsma_torchrl.envs.physics.slot import GroundTerminals
from rsma_torchrl.solvers.optimum import CACHE_ENV, cache_dir, dp_optimum
from rsma_torchrl.trainers.builders import validate_training_config
from rsma_torchrl.trainers.loops import train

SMALL = ScenarioConfig(num_slots=10, num_gts=2, area_x=200, area_y=200)
FRONTS = {"gym": lambda seed: RsmaMecGymEnv(seed=seed), "vector": lambda seed: RsmaMecVectorEnv(2, seed=seed)}


@pytest.mark.parametrize("front", FRONTS)
@pytest.mark.parametrize("seed", [-1, 2**70, "a", 1.5, True])
def test_a_gym_front_refuses_a_bad_constructor_seed_naming_it(front, seed):
    with pytest.raises(ValueError, match=r"seed=.* is invalid: must be an integer in \[0, 2\*\*63 - 1\]"):
        FRONTS[front](seed)


@pytest.mark.parametrize("front", FRONTS)
def test_a_gym_front_takes_a_numpy_integer_seed_as_the_same_python_int(front):
    env = FRONTS[front](0)
    numpy_seeded, _ = env.reset(seed=np.int64(3))
    int_seeded, _ = FRONTS[front](0).reset(seed=3)
    np.testing.assert_array_equal(numpy_seeded, int_seeded)


def test_an_unknown_reset_option_is_refused_naming_the_key():
    vector = RsmaMecVectorEnv(2)
    vector.reset()
    with pytest.raises(ValueError, match=r"unknown key\(s\) \['rest_mask'\].*\['reset_mask'\]"):
        vector.reset(options={"rest_mask": np.array([True, False])})
    with pytest.raises(ValueError, match=r"unknown key\(s\) \['reset_mask'\].*no options"):
        RsmaMecGymEnv().reset(options={"reset_mask": [True]})
    with pytest.raises(ValueError, match="options=.* is invalid: must be None or a dict"):
        vector.reset(options=[True, False])


def test_an_env_refuses_a_config_that_is_not_a_scenario_config_naming_it():
    for make in (RsmaMecEnv, RsmaMecGymEnv, lambda config: RsmaMecVectorEnv(1, config)):
        with pytest.raises(TypeError, match=r"config=dict is invalid: must be a ScenarioConfig.*ScenarioConfig\(\*\*"):
            make({"num_slots": 5})


@pytest.mark.skipif(torch.cuda.is_available(), reason="checks a machine without CUDA")
@pytest.mark.parametrize("device", ["cuda:7", "cuda", 3])
def test_an_env_refuses_a_device_this_machine_lacks_naming_it(device):
    with pytest.raises(ValueError, match=f"device={device!r} is invalid"):
        RsmaMecEnv(device=device)


def test_an_env_refuses_a_device_torch_cannot_parse_naming_it():
    with pytest.raises(ValueError, match="device='tpu' is invalid"):
        RsmaMecEnv(device="tpu")


def unwritable_directory(tmp_path: Path) -> Path:
    """A directory this process cannot create a file in (root writes everywhere but into /proc)."""
    if os.geteuid() == 0:
        return Path("/proc/self/rsma-torchrl-test")
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    return locked / "run"


def test_a_run_directory_that_is_a_file_or_unwritable_is_refused_naming_hydra_run_dir(tmp_path):
    (tmp_path / "afile").write_text("not a directory")
    for run_dir, reason in ((tmp_path / "afile", "is a file, not a directory"),
                            (tmp_path / "afile" / "sub", "is a file, not a directory"),
                            (unwritable_directory(tmp_path), "the directory cannot be written")):
        proc = run_recipe("gdrs.py", run_dir, "episodes=1", "env.num_slots=5", "logger.mode=disabled")
        assert proc.returncode != 0
        assert f"error: hydra.run.dir={str(run_dir)!r} is invalid" in proc.stderr and reason in proc.stderr
        assert "Traceback" not in proc.stderr, proc.stderr[-2000:]


def swap_cache_files(directory: Path) -> None:
    """Put the sealed allocation table where the optimum's JSON was, and the JSON where the table was."""
    optimum, = glob.glob(str(directory / "dp" / "*.json"))
    table, = glob.glob(str(directory / "table" / "*.pt"))
    optimum_bytes = Path(optimum).read_bytes()
    Path(optimum).write_bytes(Path(table).read_bytes())
    Path(table).write_bytes(optimum_bytes)


def test_a_sealed_cache_file_of_the_other_kind_is_reported_and_solved_again(tmp_path, monkeypatch):
    monkeypatch.setenv(CACHE_ENV, str(tmp_path / "cache"))
    env = RsmaMecEnv(SMALL)
    terminals = GroundTerminals(*(value[0] for value in env.terminals))
    solved = dp_optimum(SMALL, terminals)
    swap_cache_files(tmp_path / "cache")
    with pytest.warns(UserWarning, match=r"dp-cache '.*' is unreadable as this cache's file.*solving again"):
        again = dp_optimum(SMALL, terminals)
    assert again["return"] == solved["return"]


def test_a_cache_variable_pointing_at_a_file_is_refused_naming_the_variable(tmp_path, monkeypatch):
    (tmp_path / "afile").write_text("")
    for value in (tmp_path / "afile", tmp_path / "afile" / "cache"):
        monkeypatch.setenv(CACHE_ENV, str(value))
        with pytest.raises(NotADirectoryError, match=f"from \\${CACHE_ENV}.*is a file; point {CACHE_ENV} at a"):
            cache_dir()


@pytest.mark.parametrize(("overrides", "trained"), [
    (["episodes=10", "num_envs=3"], 9),
    (["episodes=7", "loss=ppo", "actor=mlp", "loss.steps_per_batch=20", "env.num_slots=10"], 8),
])
def test_a_budget_of_other_whole_episodes_is_said_naming_episodes(recipe_config, tmp_path, overrides, trained):
    """A budget the copies cannot end on trains another number of episodes: said in a warning naming episodes with
    the number (a warning: the committed 8-env cross-layout runs were made so), and the count is what a run does."""
    with pytest.warns(UserWarning, match=f"episodes={overrides[0][9:]} with num_envs=.*this run trains {trained} "
                                         "whole episodes"):
        validate_training_config(recipe_config(*overrides))
    tiny = ["env.num_slots=10", "eval.episodes=1", "eval.optimality=false", "logger.mode=disabled", TINY_CHAIN]
    with pytest.warns(UserWarning, match=f"trains {trained} whole episodes"):
        result = train(recipe_config(*tiny, *overrides), tmp_path)
    assert result.episodes == trained
    whole = [o for o in overrides if not o.startswith("episodes=")]
    with warnings.catch_warnings():
        warnings.simplefilter("error", UserWarning)
        validate_training_config(recipe_config(f"episodes={trained}", *whole))
