"""Beyond the paper's K: every agent trains at K = 20, the spec sizes follow K, and K = 40 acts in a bounded
address space (or is refused naming num_gts), never killed."""

import subprocess
import sys
import textwrap

import pytest
import torch
from conftest import TINY

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.trainers.loops import train

AGENTS = {"gdrs": [], "sac-mlp": ["actor=mlp"], "dqnrs": ["loss=dqn"],
          "ppors": ["loss=ppo", "actor=mlp", "loss.steps_per_batch=5", "loss.minibatch_size=5"]}


@pytest.mark.parametrize("agent", AGENTS, ids=list(AGENTS))
def test_every_agent_trains_at_twenty_terminals(tmp_path, recipe_config, agent):
    result = train(recipe_config(*TINY, "episodes=2", "env.num_gts=20", "env.area_x=200", "env.area_y=200",
                                 *AGENTS[agent]), tmp_path)
    assert result.updates > 0 and result.episodes == 2 and torch.isfinite(torch.tensor(result["return"]))


@pytest.mark.parametrize("k", [3, 10, 20, 40])
def test_observation_and_action_sizes_follow_k(k):
    """docs/system_model.md: the observation is 3K + 5 floats; the action 3 + 2K branches (move 5, climb 3,
    duration n_duration, then K offload flags of 2 and K power tuples of n_power: 15 split-power pairs at the
    defaults), 13 + 17K one-hot entries at the defaults."""
    env = RsmaMecEnv(ScenarioConfig(num_gts=k), batch_size=2)
    assert env.observation_spec["observation"].shape == (2, 3 * k + 5)
    assert len(env.action_branches.nvec) == 3 + 2 * k
    assert env.action_spec.shape == (2, 5 + 3 + 5 + 2 * k + 15 * k)


K40 = textwrap.dedent("""
    import resource
    resource.setrlimit(resource.RLIMIT_AS, (8 << 30, 8 << 30))
    import torch
    from rsma_torchrl import RsmaMecEnv, ScenarioConfig
    from rsma_torchrl.envs.physics.slot import GroundTerminals
    from rsma_torchrl.solvers import CentroidPolicy, ExactAllocationPolicy
    from rsma_torchrl.solvers.optimum import dp_optimum
    torch.set_num_threads(1)
    cfg = ScenarioConfig(num_gts=40)
    env = RsmaMecEnv(cfg, batch_size=2, seed=0)
    rollout = env.rollout(2, ExactAllocationPolicy(cfg, CentroidPolicy(cfg)))
    assert bool(torch.isfinite(rollout["next", "reward"]).all())
    try:
        small = cfg.replace(area_x=40.0, area_y=40.0, num_slots=3)
        gts = GroundTerminals(*(v[0] for v in RsmaMecEnv(small, batch_size=1, seed=0).terminals))
        print("optimum", dp_optimum(small, gts)["return"])
    except ValueError as err:
        assert "num_gts=40" in str(err), err
        print("refused", err)
""")


def test_forty_terminals_act_or_are_refused_by_name_under_an_8_gb_address_space(tmp_path):
    proc = subprocess.run([sys.executable, "-c", K40], capture_output=True, text=True, timeout=300,
                          env={"RSMA_TORCHRL_CACHE": str(tmp_path), "PATH": "/usr/bin:/bin"})
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert proc.stdout.startswith(("optimum", "refused")), proc.stdout
