"""The gymnasium front: registration, the env checker, and agreement with RsmaMecEnv."""

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.envs import GYM_ID


def test_registered_and_passes_env_checker():
    env = gym.make(GYM_ID, num_slots=5)
    assert isinstance(env.action_space, gym.spaces.MultiDiscrete)
    assert list(env.action_space.nvec) == [5, 3, 5, 2, 2, 2, 15, 15, 15]
    check_env(env.unwrapped)


def test_same_numbers_as_the_torchrl_env():
    cfg = ScenarioConfig(num_slots=8)
    genv = gym.make(GYM_ID, config=cfg, seed=4).unwrapped
    tenv = RsmaMecEnv(cfg, batch_size=1, seed=4)
    obs, _ = genv.reset()
    td = tenv.reset()
    np.testing.assert_allclose(obs, td["observation"][0].numpy())
    rng = np.random.default_rng(0)
    for _ in range(8):
        action = rng.integers(0, genv.action_space.nvec)
        obs, reward, terminated, truncated, info = genv.step(action)
        td["action"] = tenv.action_branches.encode(torch.as_tensor(action)[None])
        td = tenv.step(td)["next"]
        np.testing.assert_allclose(obs, td["observation"][0].numpy(), rtol=1e-5, atol=1e-6)
        assert reward == pytest.approx(float(td["reward"]), rel=1e-5, abs=1e-6)
        assert info["energy"] == pytest.approx(float(td["energy"]), rel=1e-5)
    assert terminated and not truncated


def test_bad_gym_action_is_rejected():
    env = gym.make(GYM_ID).unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match="out of range"):
        env.step(np.array([5, 0, 0, 0, 0, 0, 0, 0, 0]))
    with pytest.raises(ValueError, match=r"shape \(3,\), expected \(9,\)"):
        env.step(np.array([0, 0, 0]))
    with pytest.raises(ValueError, match=r"shape \(\), expected \(9,\)"):
        env.step(3)
    with pytest.raises(ValueError, match="not integer-valued"):
        env.step(np.array([0.7, 0, 0, 0, 0, 0, 0, 0, 0]))
    with pytest.raises(ValueError, match="not integer-valued"):
        env.step(np.array([np.nan, 0, 0, 0, 0, 0, 0, 0, 0]))
    obs, *_ = env.step(np.array([1.0, 0, 0, 0, 0, 0, 0, 0, 0]))  # integral floats are integers
    assert obs.shape == (14,)


def test_gym_step_needs_a_reset_and_stops_at_the_episode_end():
    env = gym.make(GYM_ID, num_slots=2).unwrapped
    with pytest.raises(ValueError, match="before reset"):
        env.step(np.zeros(9, dtype=np.int64))
    env.reset(seed=0)
    for _ in range(2):
        obs, _, terminated, _, _ = env.step(np.zeros(9, dtype=np.int64))
    assert terminated and obs.max() <= 1.0
    with pytest.raises(ValueError, match="episode ended after num_slots=2.*reset"):
        env.step(np.zeros(9, dtype=np.int64))
    env.reset()
    env.step(np.zeros(9, dtype=np.int64))
