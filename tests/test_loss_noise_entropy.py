"""scripts/loss_noise_entropy.py: the entropy with the loss's noise is that of the eval_seed draw under
actor.loss_noise=fixed, and a fresh draw under actor.loss_noise=fresh."""

import importlib.util

from conftest import ROOT, TINY

from rsma_torchrl.trainers.builders import make_agent, make_env


def test_the_loss_noise_entropy_is_reproducible_only_with_the_fixed_loss_noise(recipe_config):
    spec = importlib.util.spec_from_file_location("loss_noise_entropy", ROOT / "scripts" / "loss_noise_entropy.py")
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    for loss_noise, fresh in (("fixed", False), ("fresh", True)):
        cfg = recipe_config(*TINY, f"actor.loss_noise={loss_noise}")
        env = make_env(cfg, 16, 0)
        agent = make_agent(cfg, env)
        states = env.rollout(2, agent.collect_policy, break_when_any_done=False).reshape(-1)
        first, second = (script.batch_entropies(agent, states, 8) for _ in range(2))
        assert (first["loss noise"] == second["loss noise"]) != fresh
        assert first["fresh noise"] != second["fresh noise"] and 0 < first["fresh noise"] < 14.6
