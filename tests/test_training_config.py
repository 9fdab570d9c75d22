"""The typed run config: read once from a recipe's Hydra config, recorded back as the same plain data, and the
fields that constrain one another checked in it."""

import dataclasses

import pytest
from conftest import TINY
from omegaconf import OmegaConf

from rsma_torchrl.trainers.training_config import TrainingConfig


@pytest.mark.parametrize("name, overrides", [
    ("gdrs", ()), ("gdrs", ("agent=gdrs_tuned",)), ("gdrs", ("actor=mlp", "env.layout=random", "env_seed=1000")),
    ("ppo", ()), ("dqn", ()),
])
def test_a_recipe_config_reads_into_the_typed_config_and_records_back_as_it_was(recipe_config, name, overrides):
    cfg = recipe_config(*overrides, name=name)
    config = TrainingConfig.of(cfg)
    assert config.to_dict() == OmegaConf.to_container(cfg, resolve=True)
    assert TrainingConfig.of(config.to_dict()) == config and TrainingConfig.of(config) is config


def test_a_member_is_the_single_run_of_its_seeds(recipe_config):
    config = TrainingConfig.of(recipe_config(*TINY, "population=3", "seed=4", "env_seed=10", "resume=x.pt"))
    member = config.member(2)
    assert (member.seed, member.env_seed, member.population, member.resume) == (6, 12, 1, None)
    assert member.training_seeds == [12] and config.training_seeds == [10, 11, 12]
    assert dataclasses.replace(member, seed=4, env_seed=10, population=3, resume="x.pt") == config


def test_keys_training_does_not_read_are_kept_and_a_missing_section_is_refused_by_name(recipe_config):
    plain = OmegaConf.to_container(recipe_config(), resolve=True)
    config = TrainingConfig.of({**plain, "method": {"name": "centroid"}})
    assert config.extra == {"method": {"name": "centroid"}} and config.to_dict()["method"] == {"name": "centroid"}
    del plain["replay"]
    with pytest.raises(ValueError, match="replay is invalid: absent from the run's config"):
        TrainingConfig.of(plain)
    with pytest.raises(ValueError, match="eval.mode_draws=4 is invalid: must be 1 unless loss=sac and actor=diff"):
        TrainingConfig.of(recipe_config("loss=dqn", "eval.mode_draws=4"))
