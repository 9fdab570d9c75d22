"""Every bad training option is refused by name before anything runs; a diverging run stops with a reason."""

import pytest
import torch
from conftest import TINY

from rsma_torchrl.objectives.agent import TrainingDivergedError
from rsma_torchrl.trainers import loops
from rsma_torchrl.trainers.builders import validate_training_config
from rsma_torchrl.trainers.loops import train


@pytest.mark.parametrize(
    "overrides, message",
    [
        (["replay.size=32", "replay.batch_size=64"], "replay.size=32 is invalid: must be >= replay.batch_size=64"),
        (["eval.every_episodes=0"], "eval.every_episodes=0"),
        (["checkpoint.every_episodes=0"], "checkpoint.every_episodes=0"),
        (["logger.log_interval=0"], "logger.log_interval=0"),
        (["loss.tau=-1"], "loss.tau=-1"),
        (["loss.tau=2"], "loss.tau=2"),
        (["loss.alpha=-1"], "loss.alpha=-1"),
        (["loss.alpha=nan"], "loss.alpha=nan"),
        (["loss.learn_alpha=3"], "loss.learn_alpha=3"),
        (["loss.lr_alpha=0"], "loss.lr_alpha=0"),
        (["loss.target_entropy_fraction=2"], "loss.target_entropy_fraction=2"),
        (["seed=-1"], "seed=-1"),
        (["seed=abc"], "seed='abc'"),
        (["optim.lr_actor=abc"], "optim.lr_actor='abc'"),
        (["optim.lr_critic=inf"], "optim.lr_critic=inf"),
        (["optim.lr_actor=0"], "optim.lr_actor=0"),
        (["optim.gamma=1.5"], "optim.gamma=1.5"),
        (["optim.updates_per_transition=-1"], "optim.updates_per_transition=-1"),
        (["episodes=2.5"], "episodes=2.5"),
        (["num_envs=0"], "num_envs=0"),
        (["collector.init_random_steps=-1"], "collector.init_random_steps=-1"),
        (["eval.layout_seed=-3"], "eval.layout_seed=-3"),
        (["actor.denoising_steps=0"], "actor.denoising_steps=0"),
        (["actor.denoising_steps=5000"], "actor.denoising_steps=5000"),
        (["actor.eval_seed=x"], "actor.eval_seed='x'"),
        (["actor.beta_min=0"], "actor.beta_min=0"),
        (["actor.beta_max=0.05"], "actor.beta_max=0.05"),
        (["device=tpu"], "device='tpu'"),
        (["mish=relu"], "mish='relu'"),
        (["flush_denormals=maybe"], "flush_denormals='maybe'"),
        (["exp_name=3"], "exp_name=3"),
        (["loss=dqn", "loss.eps_init=2"], "loss.eps_init=2"),
        (["loss=dqn", "loss.eps_steps=0"], "loss.eps_steps=0"),
        (["loss=dqn", "loss.double_dqn=maybe"], "loss.double_dqn='maybe'"),
        (["loss=ppo", "loss.epochs=0"], "loss.epochs=0"),
        (["loss=ppo", "loss.clip_epsilon=0"], "loss.clip_epsilon=0"),
        (["loss=ppo", "loss.gae_lambda=-0.1"], "loss.gae_lambda=-0.1"),
        (["loss=ppo", "loss.max_grad_norm=0"], "loss.max_grad_norm=0"),
        (["loss=ppo", "loss.minibatch_size=abc"], "loss.minibatch_size='abc'"),
    ],
)
def test_bad_training_options_name_the_option_and_the_range(recipe_config, overrides, message):
    with pytest.raises(ValueError, match="is invalid: must") as err:
        validate_training_config(recipe_config(*overrides))
    assert message in str(err.value)


def test_the_recipe_defaults_are_valid(recipe_config):
    for name in ("gdrs", "dqn", "ppo"):
        validate_training_config(recipe_config(name=name))


@pytest.mark.parametrize(
    "overrides, what",
    [
        (["optim.lr_actor=1e9"], "the policy's logits are not finite"),
        (["optim.lr_critic=1e9"], "non-finite loss term(s) {'loss_qvalue'"),
        (["loss=dqn", "optim.lr_critic=1e12"], "non-finite loss term(s) {'loss'"),
    ],
)
def test_a_diverging_run_stops_naming_the_term_and_the_update(tmp_path, recipe_config, overrides, what):
    with pytest.raises(TrainingDivergedError, match=r"training diverged (at|after) update \d+") as err:
        train(recipe_config(*TINY, "episodes=20", *overrides), tmp_path)
    assert what in str(err.value)


def test_training_flushes_denormals_only_while_it_runs(tmp_path, recipe_config, monkeypatch):
    seen, real = [], loops.train_off_policy

    def spy(cfg, run_dir):
        seen.append(float(torch.tensor([1e-39]) * 0.5))
        return real(cfg, run_dir)

    monkeypatch.setattr(loops, "train_off_policy", spy)
    train(recipe_config(*TINY, "episodes=1"), tmp_path)
    assert seen == [0.0]                                   # flushed inside the run (the default)
    assert float(torch.tensor([1e-39]) * 0.5) != 0.0       # the IEEE default again afterwards
