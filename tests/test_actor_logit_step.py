"""scripts/actor_logit_step.py: the diffusion actor's logits move about ten times as far per Adam step as the
MLP actor's at the same learning rate, and a tenth of the rate or the learned logit gain brings them level."""

import importlib.util

from conftest import ROOT

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.objectives import make_gdrs
from rsma_torchrl.trainers.builders import seed_everything


def test_the_diffusion_actors_logit_step_is_the_mlp_actors_times_the_chains_gain():
    spec = importlib.util.spec_from_file_location("actor_logit_step", ROOT / "scripts" / "actor_logit_step.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    seed_everything(0)
    env = RsmaMecEnv(ScenarioConfig(), batch_size=16, seed=0)
    states = env.rollout(3, break_when_any_done=False)[:, -1]
    first_step = {}
    for name, kwargs in script.CONFIGURATIONS.items():
        seed_everything(1)
        start, moves = script.logit_moves(make_gdrs(env, **kwargs), states, 2)
        first_step[name] = moves[0]
        if name.startswith("diffusion, lr"):  # the paper's chain starts near-deterministic
            assert script.branch_entropy(start, tuple(env.action_branches.nvec)).mean() < 3
    mlp = first_step["MLP actor, lr 5e-4"]
    assert first_step["diffusion, lr 5e-4"] > 5 * mlp
    assert mlp / 3 < first_step["diffusion, lr 5e-5"] < 3 * mlp
    assert mlp / 3 < first_step["diffusion, logit_scale 0.04, lr 5e-4"] < 3 * mlp
