"""scripts/actor_logit_step.py: the diffusion actor's logits move about ten times as far per Adam step as the
MLP actor's at the same learning rate, and a tenth of the rate or a logit gain brings them level."""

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
    step = {}
    for name, kwargs in script.CONFIGURATIONS.items():
        seed_everything(1)
        start, moves = script.logit_moves(make_gdrs(env, **kwargs), states, 6)
        step[name] = sum(moves[1:]) / len(moves[1:])  # after Adam's first step, as the script's last column
        if name.startswith("diffusion, lr"):  # the paper's chain starts near-deterministic
            assert script.branch_entropy(start, tuple(env.action_branches.nvec)).mean() < 3
    mlp = step.pop("MLP actor, lr 5e-4")
    assert step.pop("diffusion, lr 5e-4") > 4 * mlp
    assert step and all(mlp / 2.5 < value < 2.5 * mlp for value in step.values()), (mlp, step)
