"""The benchmark as outsiders use it: a gymnasium id per family that never shows a held-out layout, and
score_gym, which judges any stack's agent on the family's held-out layouts as score judges a torchrl module."""

import os
import re
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest
import torch
from conftest import ROOT
from tensordict.nn import TensorDictModuleBase

from rsma_torchrl.benchmark import FAMILIES, family, gym_id, score, score_gym, scored_policy, training_scenario
from rsma_torchrl.envs.action_space import ActionBranches
from rsma_torchrl.envs.observation import observation_size

SOLVED = [name for name in FAMILIES if (ROOT / "rsma_torchrl" / "benchmark_keys" / f"{name}.json").is_file()]


@pytest.mark.parametrize("name", sorted(FAMILIES))
def test_every_family_has_a_gym_id_whose_env_is_its_scenario_with_new_layouts(name):
    scenario = training_scenario(name)
    assert scenario.random_layouts and scenario.observe_tasks
    assert scenario.replace(layout="fixed", observe_tasks=False) == family(name).scenario
    env = gym.make(gym_id(name))
    obs, _ = env.reset(seed=1)
    assert obs.shape == (observation_size(scenario),) and env.observation_space.contains(obs)
    assert list(env.action_space.nvec) == list(ActionBranches.from_config(scenario).nvec)
    vector = gym.make_vec(gym_id(name), num_envs=3, vectorization_mode="vector_entry_point")
    assert vector.reset(seed=1)[0].shape == (3, observation_size(scenario))


def test_a_family_env_refuses_its_held_out_seeds_and_scenario_overrides():
    held_out = family("scarce").layout_seeds
    env = gym.make(gym_id("scarce"))
    with pytest.raises(ValueError, match=f"seed={held_out[3]} is invalid: its layout is one of this family's held-out"):
        env.reset(seed=held_out[3])
    with pytest.raises(ValueError, match="held-out layouts"):
        gym.make(gym_id("scarce"), seed=held_out[0])
    with pytest.raises(ValueError, match="held-out layouts"):
        gym.make_vec(gym_id("scarce"), num_envs=2, vectorization_mode="vector_entry_point").reset(seed=held_out[0])
    with pytest.raises(ValueError, match=r"\['num_slots'\] are invalid for RsmaMec-scarce-v0"):
        gym.make(gym_id("scarce"), num_slots=5)


def test_training_on_a_family_id_never_meets_a_held_out_layout():
    """Fifty episodes of new layouts from the first non-held-out seed: none is a held-out layout of the family."""
    name = "default"
    held_out = [family(name).env(seed).terminals.gt_position[0] for seed in family(name).layout_seeds]
    env = gym.make(gym_id(name)).unwrapped
    env.reset(seed=0)
    for _ in range(50):
        env.reset()
        assert not any(torch.allclose(env.terminals.gt_position, layout) for layout in held_out)


class ConstantAction(TensorDictModuleBase):
    """The same MultiDiscrete action in every slot, as a module of RsmaMecEnv's one-hot actions."""

    in_keys, out_keys = ["observation"], ["action"]

    def __init__(self, action: np.ndarray, branches: ActionBranches) -> None:
        super().__init__()
        self.onehot = branches.encode(torch.as_tensor(action))

    def forward(self, tensordict):
        return tensordict.set("action", self.onehot.expand(*tensordict.batch_size, -1).clone())


@pytest.mark.parametrize("name", ["default", "strict_rate"])
def test_score_gym_gives_score_s_rows_for_the_same_actions(name):
    assert name in SOLVED
    branches = ActionBranches.from_config(family(name).scenario)
    action = np.array([min(2, n - 1) for n in branches.nvec])
    through_gym = score_gym(lambda obs: action, name)
    through_torchrl = score(ConstantAction(action, branches), name)
    assert [r["layout"] for r in through_gym] == list(family(name).layout_seeds)
    for mine, theirs in zip(through_gym, through_torchrl):
        assert mine.keys() == theirs.keys() and mine["optimum"] == theirs["optimum"]
        for key in ("return", "eta", "optimality"):
            assert mine[key] == pytest.approx(theirs[key], rel=1e-5, abs=1e-6), key


@pytest.mark.long(60)
def test_an_sb3_agent_trains_on_a_family_id_and_is_scored_through_score_gym():
    """Stable-Baselines3's PPO, 8k steps on RsmaMec-default-v0 (about 15 s): one row per held-out layout, and
    well above its untrained policy."""
    from stable_baselines3 import PPO
    from stable_baselines3.common.logger import Logger

    torch.set_num_threads(1)
    model = PPO("MlpPolicy", gym.make(gym_id("default")), n_steps=400, batch_size=100, n_epochs=4, seed=0,
                device="cpu")
    model.set_logger(Logger(None, []))  # SB3's own leaves an empty SB3-<date> folder in the temp dir
    def predict(obs):
        return model.predict(obs, deterministic=True)[0]

    before = np.mean([row["optimality"] for row in score_gym(predict, "default")])
    model.learn(total_timesteps=8_000)
    rows = score_gym(predict, "default")
    assert [row["layout"] for row in rows] == list(family("default").layout_seeds)
    assert all(0 < row["optimality"] <= 1 + 1e-6 for row in rows)
    assert np.mean([row["optimality"] for row in rows]) > before + 0.2


@pytest.mark.long(30)
def test_the_cleanrl_style_example_trains_on_a_family_id_and_is_scored():
    """examples/ppo_vector_env.py --family default, 40k steps: its greedy policy well above uniform random actions
    (0.20 of the optimum on these layouts)."""
    cmd = [sys.executable, str(ROOT / "examples" / "ppo_vector_env.py"), "--family", "default", "--total-timesteps",
           "40000", "--num-steps", "40"]
    proc = subprocess.run(cmd, cwd=ROOT, env={**os.environ, "OMP_NUM_THREADS": "1"}, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, proc.stderr[-2000:]
    found = re.search(r"default: mean optimality (\S+) on 10 held-out layouts", proc.stdout)
    assert found and float(found.group(1)) > 0.4, proc.stdout[-500:]


def test_saved_scores_carry_kind_cost_commit_and_the_paired_difference(tmp_path, monkeypatch):
    """save_scores: one row per held-out layout with the kind, cost, commit and minus centroid-exact (centroid-exact's
    own rows: 0); an unknown kind is refused by name, and a dirty checkout refused before anything is written."""
    from rsma_torchrl import benchmark
    from rsma_torchrl.experiments.aggregate import read_csv

    key = benchmark.answer_key("default")
    rows = [{"layout": layout["seed"], "optimum": layout["return"], "optimality": value / layout["return"]}
            for layout, value in zip(key["layouts"], key["heuristics"]["centroid-exact"])]
    monkeypatch.setattr(benchmark, "clean_commit", lambda action: "c0ffee")
    path = benchmark.save_scores(rows, "default", "mine", "one policy (RL)", 1.5, tmp_path)
    saved = read_csv(path)
    assert path == tmp_path / "default" / "mine.csv" and len(saved) == 10
    assert all(r["kind"] == "one policy (RL)" and r["training_min"] == 1.5 and r["commit"] == "c0ffee"
               and abs(r["minus_centroid_exact"]) < 1e-12 for r in saved)
    with pytest.raises(ValueError, match="kind='trained' is invalid"):
        benchmark.save_scores(rows, "default", "other", "trained", 1.5, tmp_path)

    def dirty(action):
        raise SystemExit(f"error: the checkout has uncommitted changes: commit before {action}")
    monkeypatch.setattr(benchmark, "clean_commit", dirty)
    with pytest.raises(SystemExit, match="uncommitted changes"):
        benchmark.save_scores(rows, "default", "other", "one policy (RL)", 1.5, tmp_path)
    assert not (tmp_path / "default" / "other.csv").exists()


def _score_cli(*args):
    cmd = [sys.executable, str(ROOT / "recipes" / "benchmark.py"), "--score", *args]
    return subprocess.run(cmd, cwd=ROOT, env={**os.environ, "OMP_NUM_THREADS": "1"}, capture_output=True, text=True,
                          timeout=600)


@pytest.mark.long(30)
def test_the_score_command_scores_a_named_policy_a_policy_file_and_a_checkpoint(tmp_path, recipe_config):
    """--score: centroid-exact matches its own key (minus itself: 0), the committed cloned policy is scored as a
    policy file; scored_policy takes a checkpoint trained on the family's scenario as an agent and refuses another
    scenario's policy."""
    from rsma_torchrl.experiments.aggregate import read_csv
    from rsma_torchrl.trainers.loops import train

    proc = _score_cli("default", "--policy", "centroid-exact", "--out", str(tmp_path / "centroid.csv"))
    assert proc.returncode == 0, proc.stderr[-2000:]
    rows = read_csv(tmp_path / "centroid.csv")
    assert len(rows) == 10 and all(abs(r["minus_centroid_exact"]) < 1e-6 for r in rows)
    assert "minus centroid-exact +0.0 [+0.0, +0.0] points" in proc.stdout
    policy = ROOT / "results" / "demonstrations" / "imitation-mlp-500" / "seed_0" / "policy.pt"
    proc = _score_cli("default", "--policy", str(policy))
    assert proc.returncode == 0, proc.stderr[-2000:]
    mean = float(re.search(r"default: (\S+) % \[.*\] on 10 layouts", proc.stdout).group(1))
    assert mean == pytest.approx(97.6, abs=0.15)  # the committed entry (scores/default/cloned-mlp-500.csv)
    with pytest.raises(ValueError, match="is invalid for family 'scarce': it was trained on another scenario"):
        scored_policy(str(policy), "scarce")
    train(recipe_config("actor=mlp", "episodes=2", "env.num_slots=100", "eval.episodes=1", "eval.optimality=false",
                        "logger.mode=disabled"), tmp_path / "run")
    policy, observe = scored_policy(str(tmp_path / "run" / "checkpoint.pt"), "default")
    rows = score(policy, "default", **observe)
    assert len(rows) == 10 and all(np.isfinite(row["optimality"]) for row in rows)
