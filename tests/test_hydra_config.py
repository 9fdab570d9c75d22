"""One source of truth: the env group is ScenarioConfig itself, and every actor option reaches the actor."""

from dataclasses import dataclass, fields

import pytest
import torch
from conftest import ROOT
from hydra import compose, initialize_config_dir
from hydra.core.config_store import ConfigStore
from omegaconf import OmegaConf

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.modules.diffusion import vp_schedule
from rsma_torchrl.trainers.builders import make_agent
from rsma_torchrl.trainers.hydra_config import scenario, scenario_node


def test_the_env_group_is_scenario_config_with_its_defaults(recipe_config):
    cfg = recipe_config()
    assert list(cfg.env) == [f.name for f in fields(ScenarioConfig)]
    assert scenario(cfg) == ScenarioConfig()
    assert not (ROOT / "recipes" / "conf" / "env").exists()  # no YAML copy of the defaults to drift


def test_every_field_is_overridable_and_type_checked(recipe_config):
    cfg = recipe_config("env.num_gts=5", "env.access=noma", "env.split_ratios=[0.2,0.8]", "env.layout=explicit",
                        "env.num_slots=7", "env.gt_positions=[[0,0],[10,20],[30,40],[50,60],[70,80]]",
                        "env.task_cycles=[1,2,3,4,5]", "env.task_data=[5,4,3,2,1]")
    built = scenario(cfg)
    assert (built.num_gts, built.access, built.split_ratios, built.gt_positions[1]) == (5, "noma", (0.2, 0.8),
                                                                                       (10.0, 20.0))
    with pytest.raises(Exception, match="env.num_gts") as err:
        recipe_config("env.num_gts=abc")
    assert "could not be converted to Integer" in str(err.value.__cause__ or err.value)


def test_a_new_scenario_field_is_overridable_with_no_yaml_edit():
    @dataclass(frozen=True)
    class ExtendedScenario(ScenarioConfig):
        antenna_gain_db: float = 0.0

    ConfigStore.instance().store(group="env", name="extended", node=scenario_node(ExtendedScenario))
    with initialize_config_dir(config_dir=str(ROOT / "recipes" / "conf"), version_base=None):
        cfg = compose(config_name="gdrs", overrides=["env=extended", "env.antenna_gain_db=3.5"])
    values = OmegaConf.to_container(cfg.env)
    assert values["antenna_gain_db"] == 3.5
    assert ExtendedScenario(**values).antenna_gain_db == 3.5
    assert ScenarioConfig.from_dict({k: v for k, v in values.items() if k != "antenna_gain_db"}) == ScenarioConfig()


def test_beta_min_and_beta_max_reach_the_diffusion_schedule(recipe_config):
    cfg = recipe_config("actor.beta_min=0.5", "actor.beta_max=4.0", "actor.denoising_steps=7")
    env = RsmaMecEnv(scenario(cfg), batch_size=2)
    chain = make_agent(cfg, env).collect_policy.module[0].module
    expected = vp_schedule(7, 0.5, 4.0)
    assert chain.steps == 7
    assert torch.equal(chain.phi, expected["phi"]) and torch.equal(chain.nu_bar, expected["nu_bar"])
