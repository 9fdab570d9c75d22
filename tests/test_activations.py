"""The closed-form Mish is torch's Mish to float rounding: values and gradients, every code path."""

import pytest
import torch
import torch.nn.functional as F
from conftest import TINY
from torch import nn

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.modules.activations import CLOSED_FORM_MIN_NUMEL, FastMish, fast_mish, mish_class
from rsma_torchrl.objectives import make_gdrs
from rsma_torchrl.objectives.configs import DiffusionActorConfig
from rsma_torchrl.trainers.loops import train

EDGES = [-1e4, -200.0, -103.0, -88.0, -20.0, -1e-30, 0.0, 1e-30, 19.99, 20.0, 20.01, 88.0, 200.0, 1e4, 3e38]


def wide_range(dtype, size=CLOSED_FORM_MIN_NUMEL * 4):
    """A dense sweep of [-150, 150] plus the edges: exp underflow, the clamp at 20, huge |x|."""
    sweep = torch.linspace(-150, 150, size - len(EDGES), dtype=torch.float64)
    return torch.cat([sweep, torch.tensor(EDGES, dtype=torch.float64)]).to(dtype)


def mish_and_grad(fn, x):
    x = x.clone().requires_grad_()
    y = fn(x)
    (grad,) = torch.autograd.grad(y.sum(), x)
    return y.detach(), grad


@pytest.mark.parametrize("dtype, rtol, atol", [(torch.float64, 1e-12, 1e-14), (torch.float32, 2e-6, 2e-6)])
def test_values_and_gradients_match_torch_mish(dtype, rtol, atol):
    x = wide_range(dtype)
    y, grad = mish_and_grad(fast_mish, x)
    y_ref, grad_ref = mish_and_grad(F.mish, x)
    torch.testing.assert_close(y, y_ref, rtol=rtol, atol=atol)
    torch.testing.assert_close(grad, grad_ref, rtol=rtol, atol=atol)
    assert torch.isfinite(y).all() and torch.isfinite(grad).all()


def test_float32_gradient_is_as_close_to_the_float64_truth_as_torchs():
    """No cancellation in the derivative: its float32 error stays at torch's own level (about 1e-6)."""
    x = wide_range(torch.float32)
    _, truth = mish_and_grad(F.mish, x.double())
    _, ours = mish_and_grad(fast_mish, x)
    _, torchs = mish_and_grad(F.mish, x)
    assert float((ours.double() - truth).abs().max()) <= 2 * float((torchs.double() - truth).abs().max())


def test_float64_gradcheck():
    x = torch.linspace(-30, 30, CLOSED_FORM_MIN_NUMEL, dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(fast_mish, (x,), fast_mode=True)


def test_every_path_agrees(recwarn):
    """Small tensors (torch's kernel), no-grad closed form, autograd closed form, and inside vmap."""
    big, small = wide_range(torch.float32), wide_range(torch.float32, size=256)
    torch.testing.assert_close(fast_mish(small), F.mish(small), rtol=0, atol=0)
    with torch.no_grad():
        torch.testing.assert_close(fast_mish(big), F.mish(big), rtol=2e-6, atol=2e-6)
    stacked = big.reshape(2, -1)
    batched = torch.vmap(fast_mish)(stacked)
    torch.testing.assert_close(batched, F.mish(stacked), rtol=2e-6, atol=2e-6)
    with torch.no_grad():  # the closed form as plain ops inside vmap (target critics)
        torch.testing.assert_close(torch.vmap(fast_mish)(stacked), F.mish(stacked), rtol=2e-6, atol=2e-6)
    x = stacked.clone().requires_grad_()
    (grad,) = torch.autograd.grad(torch.vmap(fast_mish)(x).sum(), x)
    _, grad_ref = mish_and_grad(F.mish, stacked)
    torch.testing.assert_close(grad, grad_ref, rtol=2e-6, atol=2e-6)


def test_special_values_follow_torch():
    special = torch.tensor([float("inf"), float("-inf"), float("nan")]).repeat(CLOSED_FORM_MIN_NUMEL)
    torch.testing.assert_close(fast_mish(special), F.mish(special), equal_nan=True)


def test_implementation_choice_and_its_validation():
    assert mish_class("fast") is FastMish and mish_class("torch") is nn.Mish
    with pytest.raises(ValueError, match="mish='relu' is invalid"):
        mish_class("relu")


def test_gdrs_losses_agree_between_implementations():
    """Same initial weights, same batch: the SAC losses and their gradients agree to float tolerance."""
    env = RsmaMecEnv(ScenarioConfig(num_slots=8), batch_size=8, seed=0)
    agents = {}
    for mish in ("torch", "fast"):
        torch.manual_seed(0)
        agents[mish] = make_gdrs(env, DiffusionActorConfig(denoising_steps=5), mish=mish)
    for mish, agent in agents.items():
        for network in (agent.collect_policy, agent.loss.qvalue_network):
            assert any(isinstance(m, FastMish) for m in network.modules()) == (mish == "fast")
    torch.manual_seed(1)
    with torch.no_grad():
        batch = env.rollout(8, agents["torch"].collect_policy, break_when_any_done=False).reshape(-1)
    results = {}
    for mish, agent in agents.items():
        torch.manual_seed(2)
        losses = agent.loss(batch.clone())
        total = (losses["loss_actor"] + losses["loss_qvalue"]).mean()
        params = [p for p in agent.loss.actor_network_params.values(True, True) if p.requires_grad]
        grads = torch.autograd.grad(total, params)
        results[mish] = (total.detach(), grads)
    torch.testing.assert_close(results["fast"][0], results["torch"][0], rtol=1e-4, atol=1e-5)
    for fast, ref in zip(results["fast"][1], results["torch"][1]):
        torch.testing.assert_close(fast, ref, rtol=1e-3, atol=1e-5)


@pytest.mark.parametrize("agent", [[], ["loss=ppo", "actor=mlp", "loss.steps_per_batch=5", "loss.minibatch_size=5"]])
def test_training_runs_with_the_fast_mish(tmp_path, recipe_config, agent):
    result = train(recipe_config(*TINY, "episodes=2", "mish=fast", *agent), tmp_path)
    assert result.updates > 0 and result.episodes == 2
