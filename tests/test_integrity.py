"""Nothing written is silently corrupted and no input silently ignored: checkpoints and the DP cache carry a
digest, checkpoints a checked structure, one run directory has one writer, and unknown keys and path names are
refused."""

import io
import os
import re
import subprocess
import sys

import numpy as np
import pytest
import torch
from conftest import ROOT, TINY
from hydra import compose, initialize_config_dir
from hydra.core.hydra_config import HydraConfig
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from omegaconf import OmegaConf
from omegaconf.errors import InterpolationResolutionError
from tensordict import TensorDict

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.envs.gym_env import RsmaMecGymEnv
from rsma_torchrl.envs.gym_vector_env import RsmaMecVectorEnv
from rsma_torchrl.envs.physics.slot import GroundTerminals
from rsma_torchrl.experiments import resolvers  # noqa: F401  (the path_name resolver of experiments.yaml)
from rsma_torchrl.sealed_file import read_sealed, write_sealed
from rsma_torchrl.solvers.optimum import CACHE_KIND, dp_optimum
from rsma_torchrl.trainers.checkpoint import ALLOW_UNVERIFIED_ENV, CheckpointError, read_checkpoint, save_checkpoint
from rsma_torchrl.trainers.checkpoint import KIND as CHECKPOINT_KIND
from rsma_torchrl.trainers.hydra_config import refuse_moved_keys, refuse_unknown_keys
from rsma_torchrl.trainers.loops import train
from rsma_torchrl.trainers.run_lock import LOCK_FILE, RunDirectoryBusyError, RunDirectoryLock


@pytest.fixture(scope="module")
def saved(tmp_path_factory, request):
    """A small GDRS run's checkpoint (bytes) and its state."""

    run_dir = tmp_path_factory.mktemp("run")
    with initialize_config_dir(config_dir=str(ROOT / "recipes" / "conf"), version_base=None):
        cfg = compose(config_name="gdrs", overrides=[*TINY, "episodes=2"])
    train(cfg, run_dir)
    path = run_dir / "checkpoint.pt"
    return path.read_bytes(), read_checkpoint(path)


@settings(max_examples=50, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(position=st.floats(0, 1, exclude_max=True), flip=st.integers(1, 255))
def test_every_flipped_byte_is_refused_naming_the_file(tmp_path, saved, position, flip):
    data = bytearray(saved[0])
    data[int(position * len(data))] ^= flip
    path = tmp_path / "flipped.pt"
    path.write_bytes(bytes(data))
    with pytest.raises(CheckpointError, match="flipped.pt") as err:
        read_checkpoint(path)
    # a flip inside the header's magic reads as a file without a digest: refused as unverifiable
    assert "corrupt" in str(err.value) or "has no digest header" in str(err.value)


@pytest.mark.parametrize("change, entry", [
    (lambda state: state.update(counters="4 episodes"), "'counters' must be a dict"),
    (lambda state: state["counters"].update(episodes=-1), "'counters.episodes' must be an integer >= 0"),
    (lambda state: state["agent_state"].pop("loss"), "'agent_state.loss'"),
    (lambda state: state.pop("tracker"), "'tracker' must be a dict, found no such entry"),
])
def test_a_well_formed_file_with_a_wrong_structure_is_refused_naming_the_entry(tmp_path, saved, change, entry):
    state = read_checkpoint_copy(tmp_path, saved)
    change(state)
    with pytest.raises(CheckpointError, match=entry):  # the writer checks the schema
        save_checkpoint(tmp_path / "wrong.pt", state)
    payload = io.BytesIO()
    torch.save(state, payload)
    write_sealed(tmp_path / "wrong.pt", payload.getvalue(), CHECKPOINT_KIND)  # as another writer could
    with pytest.raises(CheckpointError, match=entry):  # and so does the reader
        read_checkpoint(tmp_path / "wrong.pt")


def read_checkpoint_copy(tmp_path, saved):
    (tmp_path / "copy.pt").write_bytes(saved[0])
    return read_checkpoint(tmp_path / "copy.pt")


def test_a_checkpoint_without_a_digest_is_refused_unless_opted_in(tmp_path, saved, monkeypatch):
    """A file without the header cannot be verified: refused naming the opt-in, loaded (with a warning) only with
    it, by argument or by the environment variable; a header cut off a checkpoint with flipped bytes is refused."""
    torch.save(read_checkpoint_copy(tmp_path, saved), tmp_path / "older.pt")
    with pytest.raises(CheckpointError, match=f"older.pt.*has no digest header.*{ALLOW_UNVERIFIED_ENV}=1"):
        read_checkpoint(tmp_path / "older.pt")
    with pytest.warns(UserWarning, match="no digest"):
        assert read_checkpoint(tmp_path / "older.pt", allow_unverified=True)["counters"] == saved[1]["counters"]
    monkeypatch.setenv(ALLOW_UNVERIFIED_ENV, "1")
    with pytest.warns(UserWarning, match="no digest"):
        assert read_checkpoint(tmp_path / "older.pt")["counters"] == saved[1]["counters"]
    monkeypatch.setenv(ALLOW_UNVERIFIED_ENV, "yes")
    with pytest.raises(CheckpointError, match=f"{ALLOW_UNVERIFIED_ENV}='yes' is invalid"):
        read_checkpoint(tmp_path / "older.pt")
    monkeypatch.delenv(ALLOW_UNVERIFIED_ENV)
    payload = bytearray(saved[0][saved[0].index(b"\n") + 1:])
    payload[len(payload) // 2] ^= 0xFF
    (tmp_path / "stripped.pt").write_bytes(bytes(payload))
    with pytest.raises(CheckpointError, match="has no digest header"):
        read_checkpoint(tmp_path / "stripped.pt")


def holder(directory):
    """A process that takes ``directory``'s lock and waits for its stdin to close."""
    code = ("import sys; from rsma_torchrl.trainers.run_lock import RunDirectoryLock; "
            f"RunDirectoryLock({str(directory)!r}).acquire(); print('held', flush=True); sys.stdin.read()")
    proc = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "held"
    return proc


def test_a_second_writer_is_refused_naming_the_holder_and_a_dead_holders_lock_is_taken_over(tmp_path):
    proc = holder(tmp_path)
    try:
        with pytest.raises(RunDirectoryBusyError, match=f"in use by process {proc.pid}"):
            RunDirectoryLock(tmp_path).acquire()
    finally:
        proc.stdin.close()
        proc.wait()
    assert (tmp_path / LOCK_FILE).is_file()  # the holder died without releasing it
    lock = RunDirectoryLock(tmp_path)
    with pytest.warns(UserWarning, match=f"taking over the lock of process {proc.pid}"):
        lock.acquire()
    lock.release()
    assert not (tmp_path / LOCK_FILE).exists()


def test_a_training_run_refuses_a_directory_another_process_writes_and_releases_its_own(tmp_path, recipe_config):
    proc = holder(tmp_path / "busy")
    try:
        with pytest.raises(RunDirectoryBusyError):
            train(recipe_config(*TINY, "episodes=2"), tmp_path / "busy")
    finally:
        proc.stdin.close()
        proc.wait()
    assert not list((tmp_path / "busy").glob("*.csv")) and not (tmp_path / "busy" / "checkpoint.pt").exists()
    train(recipe_config(*TINY, "episodes=2"), tmp_path / "free")
    assert not (tmp_path / "free" / LOCK_FILE).exists() and not list((tmp_path / "free").glob("*.tmp"))
    assert os.listdir(tmp_path / "free")


@settings(max_examples=60, deadline=None)
@given(values=st.lists(st.one_of(st.booleans(), st.integers(-2, 3), st.floats(allow_nan=True), st.text(max_size=5)),
                       min_size=1, max_size=5))
def test_the_vector_envs_reset_mask_is_a_bool_or_0_1_array_of_its_size_or_refused(values):
    envs = RsmaMecVectorEnv(3, num_gts=2)
    envs.reset(seed=0)
    array = np.asarray(values)
    valid = array.shape == (3,) and (array.dtype.kind == "b" or (array.dtype.kind in "iu" and set(array) <= {0, 1}))
    if valid:
        envs.reset(options={"reset_mask": array})
    else:
        with pytest.raises(ValueError, match="reset_mask"):
            envs.reset(options={"reset_mask": array})


def test_the_gym_fronts_refuse_bool_actions_and_bad_seeds():
    env = RsmaMecGymEnv(num_gts=2)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="is boolean"):
        env.step(np.ones(env.action_space.shape, dtype=bool))
    for seed in ("a", 2**70, -1, 1.5, True):
        with pytest.raises(ValueError, match="seed=.* is invalid: must be an integer in"):
            env.reset(seed=seed)


def test_the_torchrl_env_refuses_a_step_before_reset_a_non_bool_reset_mask_and_bad_seeds():
    env = RsmaMecEnv(ScenarioConfig(num_gts=2), batch_size=2)
    action = env.action_spec.rand()
    with pytest.raises(ValueError, match="step before reset"):
        env.step(TensorDict({"action": action}, batch_size=[2]))
    state = env.reset()
    env.step(state.set("action", action))  # after a reset it steps
    with pytest.raises(ValueError, match="'_reset' has dtype torch.float32"):
        env.reset(TensorDict({"_reset": torch.ones(2, 1)}, batch_size=[2]))
    for seed in ("a", 2**70, -3, True):
        with pytest.raises(ValueError, match="seed=.* is invalid"):
            env.set_seed(seed)


def test_a_replay_buffer_larger_than_memory_is_refused_before_allocating(tmp_path, recipe_config):
    message = r"replay.size=1000000000000 is invalid here: .* GiB \(420 bytes per transition\)"
    with pytest.raises(ValueError, match=message):
        train(recipe_config(*TINY, "replay.size=1000000000000", "env.num_slots=100"), tmp_path)


def check_keys(*overrides, config="gdrs"):
    """``refuse_unknown_keys`` of ``python recipes/<config>.py <overrides>``, in-process."""
    with initialize_config_dir(config_dir=str(ROOT / "recipes" / "conf"), version_base=None):
        HydraConfig.instance().set_config(compose(config_name=config, overrides=list(overrides),
                                                  return_hydra_config=True))
        refuse_unknown_keys()


@pytest.mark.parametrize("overrides, message", [
    (["+optim.lr_actr=1e-3"], "'optim.lr_actr', which the config does not have: did you mean 'optim.lr_actor'"),
    (["+eval.evry_episodes=3"], "did you mean 'eval.every_episodes'"),
    (["+foo=1"], "'+foo=1' adds the key 'foo'"),
    (["actor=mlp", "++actor.denoising_steps=3"], "adds the key 'actor.denoising_steps'"),
    (["agent=gdrs_tuned", "++loss.critic_pair=sum"], "did you mean 'loss.critic_pairs'"),
])
def test_an_added_key_the_config_does_not_have_is_refused_naming_the_nearest(overrides, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        check_keys(*overrides)


def test_a_forced_key_the_config_has_and_a_group_choice_pass_and_every_recipe_checks():
    check_keys("++optim.lr_actor=1e-3", "actor=mlp")
    check_keys("figure=study", "profile=final", "row=gdrs-paper", "++method.name=x", config="experiments")
    with pytest.raises(ValueError, match="did you mean 'method.kind'"):
        check_keys("figure=study", "profile=final", "+method.knd=train", config="experiments")
    for recipe in sorted((ROOT / "recipes").glob("*.py")):
        if "@hydra.main" in recipe.read_text():
            assert "    refuse_unknown_keys()\n" in recipe.read_text(), recipe.name


def test_the_recipe_refuses_a_typo_before_writing(tmp_path):
    proc = subprocess.run([sys.executable, str(ROOT / "recipes" / "gdrs.py"), f"hydra.run.dir={tmp_path / 'run'}",
                           "+eval.evry_episodes=3"], capture_output=True, text=True, timeout=300)
    assert proc.returncode != 0 and "did you mean 'eval.every_episodes'" in proc.stderr
    assert not (tmp_path / "run" / "curves.csv").exists()


@pytest.mark.parametrize("name", ["../../escaped", "a/b", ".hidden", "", "x\\y"])
def test_names_that_become_paths_are_refused_naming_the_field(tmp_path, recipe_config, name):
    with pytest.raises(ValueError, match="exp_name=.* is invalid: it names a directory or a run"):
        train(recipe_config(*TINY, f"exp_name='{name}'"), tmp_path)
    with initialize_config_dir(config_dir=str(ROOT / "recipes" / "conf"), version_base=None):
        cfg = compose(config_name="experiments", overrides=["figure=study", "profile=final", "row=gdrs-paper",
                                                            f"method.name='{name}'"], return_hydra_config=True)
    with pytest.raises(InterpolationResolutionError, match="method.name=.* is invalid"):
        OmegaConf.select(cfg, "hydra.sweep.subdir")
    assert not list(tmp_path.iterdir())


def test_a_corrupt_dp_cache_file_is_reported_and_solved_again(tmp_path):
    cfg = ScenarioConfig(num_gts=2, num_slots=4, area_x=40, area_y=40)
    terminals = GroundTerminals(*(value[0] for value in RsmaMecEnv(cfg, batch_size=1, seed=0).terminals))
    solved = dp_optimum(cfg, terminals, directory=tmp_path)
    for cached in sorted(tmp_path.rglob("*.*")):
        data = bytearray(cached.read_bytes())
        data[len(data) // 2] ^= 0x10
        cached.write_bytes(bytes(data))
        with pytest.warns(UserWarning, match=f"{cached.name}' is corrupt.*solving again"):
            again = dp_optimum(cfg, terminals, directory=tmp_path)
        assert again["return"] == solved["return"]
        assert read_sealed(cached, CACHE_KIND)  # rewritten, sealed again


def test_a_fresh_run_refuses_a_used_directory_and_a_resume_there_removes_a_killed_writes_leftovers(tmp_path,
                                                                                                  recipe_config):
    train(recipe_config(*TINY, "episodes=2"), tmp_path)
    with pytest.raises(RunDirectoryBusyError, match="already holds a run .*checkpoint.pt.* resume="):
        train(recipe_config(*TINY, "episodes=2"), tmp_path)
    leftover = tmp_path / "checkpoint.pt.99999.tmp"
    leftover.write_bytes(b"half a checkpoint")
    with pytest.warns(UserWarning, match=r"removing \['checkpoint.pt.99999.tmp'\]"):
        train(recipe_config(*TINY, "episodes=4", f"resume={tmp_path / 'checkpoint.pt'}"), tmp_path)
    assert not leftover.exists() and read_checkpoint(tmp_path / "checkpoint.pt")["counters"]["episodes"] == 4


@pytest.mark.parametrize("argument", ["actor.ema_decay=0.9", "+actor.ema_decay=0.9", "++actor.ema_decay=0.9"])
def test_an_override_of_a_moved_key_names_its_new_key(argument, capsys):
    with pytest.raises(SystemExit) as stopped:
        refuse_moved_keys(["-m", "episodes=2", argument])
    assert stopped.value.code == 2
    line = capsys.readouterr().err.strip()
    assert line.startswith("error: ") and line.endswith("moved to 'eval.ema_decay'; write eval.ema_decay=0.9")
    refuse_moved_keys(["-m", "eval.ema_decay=0.9", "hydra.run.dir=x"])
    for name in ("gdrs", "dqn", "ppo", "experiments"):
        assert "    refuse_moved_keys(sys.argv[1:])\n    main()" in (ROOT / "recipes" / f"{name}.py").read_text(), name
