"""The torchrl private members of rsma_torchrl._torchrl_compat, each still there and doing what it is used for.

A failure here names the member a torchrl release moved: update rsma_torchrl/_torchrl_compat.py, nothing else.
"""

import pytest
import torch
import torchrl
from torchrl.collectors import Collector

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl._torchrl_compat import (
    PRIVATE_MEMBERS,
    collector_carrier,
    collector_trajectory_pool,
    multistep_window,
    set_collector_carrier,
)
from rsma_torchrl.objectives import make_gdrs
from rsma_torchrl.objectives.configs import MlpActorConfig
from rsma_torchrl.trainers.n_step import EpisodeEndMultiStep

ENV = ScenarioConfig(num_gts=2, num_slots=4)


@pytest.fixture(scope="module")
def instances():
    env = RsmaMecEnv(ENV, batch_size=2, seed=0)
    agent = make_gdrs(env, MlpActorConfig())
    collector = Collector(env, agent.collect_policy, frames_per_batch=2, total_frames=4, track_traj_ids=True,
                          auto_register_policy_transforms=False)
    next(iter(collector))
    return {"Collector": collector, "MultiStepTransform": EpisodeEndMultiStep(2, 0.9),
            "DiscreteSACLoss": agent.loss}


@pytest.mark.parametrize("owner, member", PRIVATE_MEMBERS, ids=lambda x: getattr(x, "__name__", x))
def test_every_private_member_the_seam_uses_exists(instances, owner, member):
    instance = instances[owner.__name__]
    assert isinstance(instance, owner)
    assert member in vars(instance) or hasattr(type(instance), member), (
        f"torchrl {torchrl.__version__} has no {owner.__name__}.{member}: update rsma_torchrl/_torchrl_compat.py")


def test_the_collector_carrier_is_the_next_steps_start_and_can_be_replaced(instances):
    collector = instances["Collector"]
    carrier = collector_carrier(collector)
    assert carrier.batch_size == (2,) and "observation" in carrier.keys()
    changed = carrier.to_dict()
    changed["observation"] = torch.zeros_like(changed["observation"])
    set_collector_carrier(collector, changed)
    assert torch.equal(collector_carrier(collector)["observation"], changed["observation"])
    assert isinstance(collector_trajectory_pool(collector).state_dict(), dict)


def test_the_n_step_window_fills_with_the_held_back_steps():
    transform = EpisodeEndMultiStep(2, 0.9)
    assert multistep_window(transform) is None
    env = RsmaMecEnv(ENV, batch_size=1, seed=0)
    rollout = env.rollout(3, break_when_any_done=False)
    out = transform.inv(rollout)
    assert multistep_window(transform) is not None and out is not None


def test_the_loss_hooks_are_torchrls_own_by_default(instances):
    loss = instances["DiscreteSACLoss"]
    assert torch.equal(loss.temperature(), loss.log_alpha.exp().detach())
    assert loss._alpha is not None and torch.equal(loss._alpha, loss.temperature())
