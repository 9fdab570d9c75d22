"""The fused reverse chain (modules/fused_chain.py) against torch's autograd through ReverseDiffusion's own loop."""

import pytest
import torch

from rsma_torchrl.modules.diffusion import ReverseDiffusion

OBS, LOGITS, ROWS = 9, 13, 48
GRADIENT_TOLERANCE = 1e-5  # relative to each gradient's largest entry: the two sum the T steps' products apart


def _pair(population: int, **options) -> tuple[ReverseDiffusion, ReverseDiffusion]:
    nets = []
    for chain in ("autograd", "fused"):
        torch.manual_seed(0)
        nets.append(ReverseDiffusion(OBS, LOGITS, steps=6, population=population, chain=chain, **options))
    return nets[0], nets[1]


@pytest.mark.parametrize("population", [1, 3])
@pytest.mark.parametrize("options", [dict(mish="torch"), dict(mish="fast", logit_scale=2.0),
                                     dict(mish="fast", eps_tanh=False)])
def test_the_fused_chain_gives_the_autograd_chains_logits_and_gradients(population, options):
    """The same logits to the bit (the forward runs the same ops) and every parameter's gradient within float
    rounding, for one network and a population, each Mish and chain form it fuses."""
    plain, fused = _pair(population, **options)
    obs = torch.randn(population * ROWS, OBS)
    upstream = torch.randn(population * ROWS, LOGITS)
    results = []
    for net in (plain, fused):
        torch.manual_seed(3)
        logits, saturation = net(obs)
        assert saturation is None
        results.append((logits, torch.autograd.grad((logits * upstream).sum(), list(net.parameters()))))
    (plain_logits, plain_grads), (fused_logits, fused_grads) = results
    assert torch.equal(plain_logits, fused_logits)
    for (name, _), a, b in zip(plain.named_parameters(), plain_grads, fused_grads):
        assert (a - b).abs().max() <= GRADIENT_TOLERANCE * a.abs().max(), name
        assert a.abs().max() > 0, name  # every weight of the chain gets a gradient


def test_the_fused_chain_without_gradients_is_its_forward_with_them():
    _, fused = _pair(1, mish="fast")
    obs = torch.randn(ROWS, OBS)
    torch.manual_seed(5)
    with_grad = fused(obs)[0]
    torch.manual_seed(5)
    with torch.no_grad():
        without = fused(obs)[0]
    assert torch.equal(with_grad.detach(), without)


@pytest.mark.parametrize("options", [dict(x0_bound=3.0), dict(saturation_penalty=0.1), dict(chain="jit")])
def test_a_chain_it_does_not_fuse_is_refused_by_name(options):
    with pytest.raises(ValueError, match="chain="):
        ReverseDiffusion(OBS, LOGITS, steps=4, **{"chain": "fused", **options})
