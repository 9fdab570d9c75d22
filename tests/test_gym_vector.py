"""gymnasium.make_vec("RsmaMec-v0"): the batched engine behind gymnasium's VectorEnv API."""

import os
import re
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
import torch

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.envs import GYM_ID
from rsma_torchrl.envs.gym_vector_env import RsmaMecVectorEnv


def make(num_envs=6, **kwargs):
    return gym.make_vec(GYM_ID, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)


def test_make_vec_returns_the_batched_vector_env_with_batched_spaces():
    envs = make(6, num_slots=4)
    assert isinstance(envs, gym.vector.VectorEnv) and isinstance(envs.unwrapped, RsmaMecVectorEnv)
    assert envs.num_envs == 6 and envs.metadata["autoreset_mode"] == gym.vector.AutoresetMode.NEXT_STEP
    assert isinstance(envs.action_space, gym.spaces.MultiDiscrete) and envs.action_space.shape == (6, 9)
    assert list(envs.single_action_space.nvec) == [5, 3, 5, 2, 2, 2, 15, 15, 15]
    assert envs.observation_space.shape == (6, 14) and envs.single_observation_space.shape == (14,)
    obs, info = envs.reset(seed=0)
    assert envs.observation_space.contains(obs) and info == {}
    for _ in range(9):
        obs, reward, terminated, truncated, info = envs.step(envs.action_space.sample())
        assert envs.observation_space.contains(obs)
        assert reward.shape == terminated.shape == truncated.shape == (6,) and reward.dtype == np.float64
        assert info["rate"].shape == (6, 3) and info["_rate"].shape == (6,)


def test_same_numbers_as_rsma_mec_env_over_an_episode():
    cfg = ScenarioConfig(num_slots=5, decoding="random", layout="random")
    envs = make(8, config=cfg, seed=3)
    tenv = RsmaMecEnv(cfg, batch_size=8, seed=3)
    obs, _ = envs.reset()
    td = tenv.reset()
    np.testing.assert_allclose(obs, td["observation"].numpy())
    rng = np.random.default_rng(0)
    for _ in range(5):
        actions = rng.integers(0, envs.single_action_space.nvec, size=(8, 9))
        obs, reward, terminated, _, info = envs.step(actions)
        td["action"] = tenv.action_branches.encode(torch.as_tensor(actions))
        td = tenv.step(td)["next"]
        np.testing.assert_allclose(obs, td["observation"].numpy(), rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(reward, td["reward"].squeeze(-1).numpy(), rtol=1e-5, atol=1e-6)
        np.testing.assert_allclose(info["energy"], td["energy"].squeeze(-1).numpy(), rtol=1e-5)
    assert terminated.all()


def test_next_step_autoreset():
    envs = make(3, num_slots=2)
    envs.reset(seed=1)
    actions = np.zeros((3, 9), dtype=np.int64)
    for _ in range(2):
        obs, reward, terminated, truncated, info = envs.step(actions)
    assert terminated.all() and not truncated.any()
    obs, reward, terminated, truncated, info = envs.step(actions)   # the reset step: action ignored
    assert (reward == 0).all() and not terminated.any() and not info["_energy"].any()
    assert (obs[:, -4] == 0).all()                                   # slot / N back at 0
    obs, reward, terminated, _, info = envs.step(actions)
    assert info["_energy"].all() and (obs[:, -4] == 0.5).all() and not terminated.any()


def test_partial_reset_and_seeding():
    envs = make(4, num_slots=5, layout="random")
    first, _ = envs.reset(seed=7)
    again, _ = make(4, num_slots=5, layout="random").reset(seed=7)
    other, _ = make(4, num_slots=5, layout="random").reset(seed=8)
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first[:, :6], other[:, :6])           # GT positions differ
    envs.step(np.zeros((4, 9), dtype=np.int64))
    obs, _ = envs.reset(options={"reset_mask": np.array([True, False, True, False])})
    np.testing.assert_allclose(obs[:, -4], [0.0, 0.2, 0.0, 0.2])
    assert np.array_equal(obs[1, :6], first[1, :6]) and not np.array_equal(obs[0, :6], first[0, :6])


def test_bad_actions_and_options_are_refused():
    envs = make(2)
    with pytest.raises(ValueError, match="before reset"):
        envs.step(np.zeros((2, 9), dtype=np.int64))
    envs.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(9,\)"):
        envs.step(np.zeros(9, dtype=np.int64))
    with pytest.raises(ValueError, match="not integer-valued"):
        envs.step(np.full((2, 9), 0.5))
    with pytest.raises(ValueError, match="out of range"):
        envs.step(np.full((2, 9), 5))
    with pytest.raises(ValueError, match="reset_mask"):
        envs.reset(options={"reset_mask": np.array([True])})
    with pytest.raises(ValueError, match="num_envs=0"):
        RsmaMecVectorEnv(num_envs=0)


@pytest.mark.long(25)
def test_cleanrl_style_ppo_example_learns():
    """examples/ppo_vector_env.py, 40k steps on 20-slot episodes (about 10 s): well above random actions."""
    root = Path(__file__).resolve().parents[1]
    cmd = [sys.executable, str(root / "examples" / "ppo_vector_env.py"), "--total-timesteps", "40000",
           "--num-slots", "20", "--num-steps", "40"]
    proc = subprocess.run(cmd, cwd=root, env={**os.environ, "OMP_NUM_THREADS": "1"}, capture_output=True,
                          text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    trained = float(re.search(r"final mean episode return (\S+)", proc.stdout).group(1))
    envs = make(256, num_slots=20)
    envs.reset(seed=0)
    envs.action_space.seed(0)
    random_return = np.zeros(256)
    for _ in range(20):
        random_return += envs.step(envs.action_space.sample())[1]
    assert trained > random_return.mean() + 3 * random_return.std(), (trained, random_return.mean())
