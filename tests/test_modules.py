"""The factorised distribution, the VP schedule and the diffusion actor's reverse chain."""

import math

import pytest
import torch
from tensordict import TensorDict
from torch.distributions import Categorical
from torchrl.envs.utils import ExplorationType, set_exploration_type

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.modules.diffusion import (
    TANH_SATURATION,
    ChainNoise,
    DiffusionActor,
    NoiseMarginalLogits,
    ReverseDiffusion,
    vp_schedule,
)
from rsma_torchrl.modules.distribution import FactorizedCategorical
from rsma_torchrl.modules.networks import mlp_logits
from rsma_torchrl.objectives import make_dqn, make_gdrs, make_ppo
from rsma_torchrl.objectives.configs import DiffusionActorConfig

NVEC = (5, 3, 4, 2, 7)


def branches(logits):
    return [Categorical(logits=p) for p in logits.split(NVEC, dim=-1)]


def run(chain: ReverseDiffusion, obs: torch.Tensor, seed: int | None = None) -> torch.Tensor:
    """z_0 of one run of ``chain``: on the noise seeded ``seed`` (evaluation's), or None on torch's global RNG."""
    return chain(obs, ChainNoise(seed).generator(obs.device))[0]


def test_distribution_matches_product_of_categoricals():
    g = torch.Generator().manual_seed(0)
    logits = torch.randn(6, sum(NVEC), generator=g)
    dist = FactorizedCategorical(logits, NVEC)
    cats = branches(logits)
    index = torch.stack([torch.randint(n, (6,), generator=g) for n in NVEC], -1)
    onehot = torch.cat([torch.nn.functional.one_hot(index[:, b], n) for b, n in enumerate(NVEC)], -1)
    expected_lp = sum(c.log_prob(index[:, b]) for b, c in enumerate(cats))
    assert torch.allclose(dist.log_prob(onehot), expected_lp, atol=1e-6)
    assert torch.allclose(dist.entropy(), sum(c.entropy() for c in cats), atol=1e-6)
    assert torch.allclose(dist.probs, torch.cat([c.probs for c in cats], -1), atol=1e-6)
    assert torch.allclose(dist.logits, torch.cat([c.logits for c in cats], -1), atol=1e-6)
    mode = torch.cat([torch.nn.functional.one_hot(c.probs.argmax(-1), n) for c, n in zip(cats, NVEC)], -1)
    assert torch.equal(dist.mode, mode.bool()) and torch.equal(dist.deterministic_sample, mode.bool())


def test_sample_frequencies_match_branch_probabilities():
    torch.manual_seed(0)
    logits = torch.randn(sum(NVEC))
    samples = FactorizedCategorical(logits, NVEC).sample((20000,))
    assert samples.shape == (20000, sum(NVEC))
    assert (samples.split(NVEC, -1)[0].sum(-1) == 1).all()
    freq = samples.float().mean(0)
    probs = torch.cat([c.probs for c in branches(logits)])
    assert torch.allclose(freq, probs, atol=0.015)


def test_vp_schedule_is_the_paper_formula():
    T = 20
    s = vp_schedule(T, 0.1, 10.0)
    for t in (1, 7, 20):
        phi = 1 - math.exp(-0.1 / T - (2 * t - 1) / (2 * T**2) * (10.0 - 0.1))
        assert float(s["phi"][t - 1]) == pytest.approx(phi, rel=1e-6)
    nu_bar = torch.cumprod(1 - s["phi"].double(), 0)
    assert torch.allclose(s["nu_bar"].double(), nu_bar, rtol=1e-6)
    assert float(s["phi_tilde"][0]) == 0.0
    t = 5
    expected = (1 - float(nu_bar[t - 2])) / (1 - float(nu_bar[t - 1])) * float(s["phi"][t - 1])
    assert float(s["phi_tilde"][t - 1]) == pytest.approx(expected, rel=1e-5)
    with pytest.raises(ValueError, match="T=0"):
        vp_schedule(0)


@pytest.mark.parametrize("steps", [10, 20, 30])
def test_reverse_chain_shape_and_gradient_reaches_every_parameter(steps):
    torch.manual_seed(0)
    chain = ReverseDiffusion(obs_dim=14, z_dim=sum(NVEC), steps=steps)
    obs = torch.rand(8, 14)
    z0 = run(chain, obs)
    assert z0.shape == (8, sum(NVEC)) and torch.isfinite(z0).all()
    FactorizedCategorical(z0, NVEC).entropy().sum().backward()
    for name, p in chain.named_parameters():
        assert p.grad is not None and p.grad.abs().sum() > 0, name


def test_chain_step_equals_plain_denoiser():
    chain = ReverseDiffusion(obs_dim=14, z_dim=21, steps=10)
    obs, z = torch.rand(4, 14), torch.randn(4, 21)
    condition = chain.denoiser.condition(obs, 10)
    plain = chain.denoiser(z, torch.tensor([4.0]), obs)
    assert torch.allclose(chain.denoiser.step(z, condition[3]), plain, atol=1e-5)


def test_reverse_chain_is_the_papers_update_rule_with_the_plain_denoiser():
    """The fused chain against the equations written out step by step (mean_of_reverse_process and
    update_rule, float64 schedule), with the same draws: z_T, then the noise of t = T..2."""
    torch.manual_seed(0)
    steps, obs = 8, torch.rand(5, 14)
    chain = ReverseDiffusion(obs_dim=14, z_dim=sum(NVEC), steps=steps)
    s = vp_schedule(steps, dtype=torch.float64)
    draws = torch.randn((steps, 5, sum(NVEC)), generator=torch.Generator().manual_seed(7))
    z = draws[0]
    for k, t in enumerate(range(steps, 0, -1)):
        eps = torch.tanh(chain.denoiser(z, torch.tensor([float(t)]), obs))
        phi, nu, nu_bar = (float(s[key][t - 1]) for key in ("phi", "nu", "nu_bar"))
        z = (z - phi * eps / (1 - nu_bar) ** 0.5) / nu ** 0.5
        if t > 1:
            z = z + float(s["phi_tilde"][t - 1]) ** 0.5 * draws[k + 1]
    fused = run(chain, obs, seed=7)
    assert torch.allclose(fused, z, rtol=1e-4, atol=1e-4)


def test_seeded_chain_noise_is_reproducible_and_fresh_noise_is_not_whatever_the_exploration_mode():
    """The actor's noise is its owner's choice (collection and the loss: fresh; evaluation: seeded), not the
    global exploration mode's."""
    chain, obs = ReverseDiffusion(14, sum(NVEC), steps=10), torch.rand(5, 14)
    seeded, fresh = DiffusionActor(chain, ChainNoise(3)), DiffusionActor(chain, ChainNoise())
    for mode in (ExplorationType.DETERMINISTIC, ExplorationType.RANDOM):
        with set_exploration_type(mode):
            a, b = (seeded(TensorDict({"observation": obs}, [5]))["logits"] for _ in range(2))
            c, d = (fresh(TensorDict({"observation": obs}, [5]))["logits"] for _ in range(2))
        assert torch.equal(a, b) and not torch.equal(c, d)
        torch.testing.assert_close(a, run(chain, obs, seed=3), rtol=0, atol=0)
    with pytest.raises(ValueError, match="chain noise seed=-1 is invalid"):
        ChainNoise(-1)


def test_the_noise_marginal_logits_are_the_branch_softmaxes_averaged_over_the_chain_runs():
    chain, obs, draws = ReverseDiffusion(14, sum(NVEC), steps=4), torch.rand(3, 14), 6
    with torch.no_grad():
        marginal = NoiseMarginalLogits(chain, NVEC, draws, ChainNoise(2))(obs)
        runs = run(chain, obs.repeat_interleave(draws, 0), seed=2).reshape(3, draws, -1)  # draw n of row b: b * N + n
        one = NoiseMarginalLogits(chain, NVEC, 1, ChainNoise(2))(obs)
        single = run(chain, obs, seed=2)
    assert not torch.allclose(runs[:, 0], runs[:, 1]), "the draws should differ"
    for got, z in zip(marginal.split(NVEC, -1), runs.split(NVEC, -1)):
        torch.testing.assert_close(got.exp(), z.softmax(-1).mean(1))
    torch.testing.assert_close(one, FactorizedCategorical(single, NVEC).logits)
    with pytest.raises(ValueError, match="draws=0 is invalid: must be an integer >= 1"):
        NoiseMarginalLogits(chain, NVEC, 0, ChainNoise(2))


def test_actor_loss_gradient_flows_through_the_whole_chain():
    torch.manual_seed(0)
    env = RsmaMecEnv(ScenarioConfig(num_slots=4), batch_size=16)
    agent = make_gdrs(env, DiffusionActorConfig(denoising_steps=10))
    batch = env.rollout(4, agent.collect_policy).reshape(-1)
    loss = agent.loss(batch)
    loss["loss_actor"].mean().backward()
    params = {k: p for k, p in agent.loss.actor_network_params.flatten_keys().items() if p.requires_grad}
    assert len(params) == 10 and all(".denoiser." in k for k in params)
    for name, p in params.items():
        assert p.grad is not None and p.grad.abs().sum() > 0, name


@pytest.mark.parametrize("builder", [make_gdrs, make_dqn, make_ppo])
def test_every_agent_acts_in_the_env_and_its_loss_is_finite(builder):
    torch.manual_seed(0)
    env = RsmaMecEnv(ScenarioConfig(num_slots=3), batch_size=8)
    agent = builder(env)
    with torch.no_grad():
        rollout = env.rollout(3, agent.collect_policy)
    assert rollout["action"].shape == (8, 3, 64)
    if "advantage" in agent.extras:
        agent.extras["advantage"](rollout)
    out = agent.loss(rollout.reshape(-1))
    assert all(torch.isfinite(v).all() for k, v in out.items() if k.startswith("loss_"))
    before = [p.detach().clone() for p in agent.loss.parameters() if p.requires_grad]
    agent.step_optimizers(out)
    after = [p.detach() for p in agent.loss.parameters() if p.requires_grad]
    assert any(not torch.equal(a, b) for a, b in zip(before, after))


def test_hover_policy_action():
    from rsma_torchrl.solvers import HoverFullPowerPolicy

    env = RsmaMecEnv(ScenarioConfig(), batch_size=2)
    td = env.rollout(100, HoverFullPowerPolicy(env))
    assert (td["next", "uav_position"] == torch.tensor([0.0, 0.0, 200.0])).all()
    assert (td["next", "boundary"] == 0).all()
    assert (td["next", "rate"] > 0).all() and not td["next", "violation"].any()


def test_a_loose_x0_bound_is_the_paper_chain_and_a_tight_one_bounds_the_logits():
    obs = torch.rand(6, 14)
    paper = ReverseDiffusion(obs_dim=14, z_dim=sum(NVEC), steps=20)
    loose = ReverseDiffusion(obs_dim=14, z_dim=sum(NVEC), steps=20, x0_bound=1e6)
    tight = ReverseDiffusion(obs_dim=14, z_dim=sum(NVEC), steps=20, x0_bound=2.0)
    loose.load_state_dict(paper.state_dict())
    tight.load_state_dict(paper.state_dict())
    z_paper, z_loose, z_tight = run(paper, obs, 1), run(loose, obs, 1), run(tight, obs, 1)
    # the posterior-mean form equals the eps form to float rounding (|z_0| reaches about 12.5 here)
    assert torch.allclose(z_loose, z_paper, atol=1e-3, rtol=1e-4)
    assert z_paper.abs().max() > 2.0 and z_tight.abs().max() < 2.0
    FactorizedCategorical(run(tight, obs, 1), NVEC).entropy().sum().backward()
    assert all(p.grad is not None and p.grad.abs().sum() > 0 for p in tight.parameters())
    with pytest.raises(ValueError, match="x0_bound=0 is invalid"):
        ReverseDiffusion(obs_dim=14, z_dim=4, x0_bound=0)


def test_a_logit_scale_is_a_learned_gain_on_the_paper_chain_that_starts_the_policy_near_uniform():
    obs = torch.rand(6, 14)
    torch.manual_seed(0)
    paper = ReverseDiffusion(obs_dim=14, z_dim=sum(NVEC), steps=20)
    torch.manual_seed(0)
    scaled = ReverseDiffusion(obs_dim=14, z_dim=sum(NVEC), steps=20, logit_scale=0.04)
    z_paper, z_scaled = run(paper, obs, 1), run(scaled, obs, 1)
    assert torch.allclose(z_scaled, 0.04 * z_paper, rtol=1e-5, atol=1e-6)
    max_entropy = sum(math.log(n) for n in NVEC)
    assert FactorizedCategorical(z_paper, NVEC).entropy().mean() < 0.5 * max_entropy
    assert FactorizedCategorical(z_scaled, NVEC).entropy().mean() > 0.85 * max_entropy
    FactorizedCategorical(z_scaled, NVEC).entropy().sum().backward()
    assert scaled.log_logit_scale.grad.abs().min() > 0           # one gain per logit, each learned
    with pytest.raises(ValueError, match="logit_scale=0 is invalid"):
        ReverseDiffusion(obs_dim=14, z_dim=4, logit_scale=0)


def test_a_fixed_logit_scale_is_the_same_gain_and_stays_at_its_start():
    obs = torch.rand(6, 14)
    torch.manual_seed(0)
    learned = ReverseDiffusion(obs_dim=14, z_dim=sum(NVEC), steps=5, logit_scale=0.2)
    torch.manual_seed(0)
    fixed = ReverseDiffusion(obs_dim=14, z_dim=sum(NVEC), steps=5, logit_scale=0.2,
                             learn_logit_scale=False)
    assert torch.equal(run(learned, obs, 1), run(fixed, obs, 1))
    assert "log_logit_scale" in fixed.state_dict() and "log_logit_scale" not in dict(fixed.named_parameters())
    optimizers = [torch.optim.Adam(chain.parameters(), lr=0.1) for chain in (learned, fixed)]
    for chain, optimizer in zip((learned, fixed), optimizers):
        FactorizedCategorical(run(chain, obs, 1), NVEC).entropy().sum().backward()
        optimizer.step()
    assert not torch.allclose(learned.log_logit_scale, torch.full_like(learned.log_logit_scale, math.log(0.2)))
    assert torch.equal(fixed.log_logit_scale, torch.full_like(fixed.log_logit_scale, math.log(0.2)))


def test_without_eps_tanh_the_chain_takes_the_raw_noise_estimate():
    obs = torch.rand(6, 14)
    chain = ReverseDiffusion(obs_dim=14, z_dim=sum(NVEC), steps=1, eps_tanh=False)
    z_T = torch.randn((1, 6, sum(NVEC)), generator=torch.Generator().manual_seed(3))[0]
    a, b = chain.step_weights[0][:2]
    with torch.no_grad():
        expected = a * z_T - b * chain.denoiser(z_T, torch.ones(1), obs)
        assert torch.allclose(run(chain, obs, 3), expected, rtol=1e-5, atol=1e-6)


def saturated_chain(**options) -> ReverseDiffusion:
    """A 5-step chain whose last layer is scaled up to a trained chain's pre-activations (|x| of 15-100)."""
    torch.manual_seed(0)
    chain = ReverseDiffusion(obs_dim=14, z_dim=sum(NVEC), steps=5, **options)
    with torch.no_grad():
        chain.denoiser.out[-1].weight.mul_(300.0)
        chain.denoiser.out[-1].bias.mul_(300.0)
    return chain


def test_a_saturated_eps_tanh_stops_the_gradient_and_the_raw_estimate_keeps_it():
    obs, direction = torch.rand(6, 14), torch.randn(6, sum(NVEC))
    norms = {}
    for eps_tanh in (True, False):
        chain = saturated_chain(eps_tanh=eps_tanh)
        (run(chain, obs, 1) * direction).sum().backward()
        norms[eps_tanh] = chain.denoiser.inp.weight.grad.norm()
    assert norms[True] < 1e-4 * norms[False] and norms[False] > 1.0


def test_the_saturation_loss_is_the_mean_squared_excess_of_the_tanh_inputs_over_the_limit():
    obs, outputs = torch.rand(6, 14), []
    chain = saturated_chain(saturation_penalty=0.5)
    chain.denoiser.out.register_forward_hook(lambda module, args, out: outputs.append(out.detach()))
    _, saturation = chain(obs, ChainNoise(1).generator(obs.device))
    by_hand = sum(torch.relu(x.abs() - TANH_SATURATION).square().mean(-1) for x in outputs) * 0.5 / 5
    assert torch.allclose(saturation, by_hand, rtol=1e-5) and bool((by_hand > 0).all())
    with torch.no_grad():
        assert chain(obs)[1] is None
    assert saturated_chain()(obs)[1] is None


def test_adam_on_the_saturation_loss_pulls_a_saturated_chains_tanh_inputs_back_toward_the_limit():
    obs, outputs = torch.rand(32, 14), []
    chain = saturated_chain(saturation_penalty=1.0)
    chain.denoiser.out.register_forward_hook(lambda module, args, out: outputs.append(out.detach()))
    optimizer = torch.optim.Adam(chain.parameters(), lr=5e-4)
    medians = []
    for _ in range(300):
        outputs.clear()
        optimizer.zero_grad()
        chain(obs, ChainNoise(1).generator(obs.device))[1].mean().backward()
        optimizer.step()
        medians.append(float(torch.cat(outputs).abs().median()))
    assert medians[0] > 50 and medians[-1] < medians[0] / 5, (medians[0], medians[-1])


def test_the_saturation_penalty_needs_the_tanh_and_a_number_at_least_zero():
    for options in ({"saturation_penalty": -1.0}, {"saturation_penalty": 1.0, "eps_tanh": False}):
        with pytest.raises(ValueError, match="saturation_penalty=.* is invalid: must be a number >= 0"):
            ReverseDiffusion(obs_dim=14, z_dim=sum(NVEC), steps=2, **options)


def test_a_population_logit_scale_is_one_gain_per_member():
    population, obs = 3, torch.rand(3 * 4, 14)
    chain = ReverseDiffusion(obs_dim=14, z_dim=sum(NVEC), steps=5, population=population,
                             logit_scale=0.04)
    with torch.no_grad():
        chain.log_logit_scale[1] += math.log(2.0)
    doubled = run(chain, obs, 1)
    with torch.no_grad():
        chain.log_logit_scale[1] -= math.log(2.0)
    plain = run(chain, obs, 1)
    assert torch.allclose(doubled[4:8], 2 * plain[4:8], rtol=1e-5)
    assert torch.equal(doubled[:4], plain[:4]) and torch.equal(doubled[8:], plain[8:])


def test_the_mlp_logit_bound_keeps_the_logits_inside_it():
    torch.manual_seed(0)
    free, bounded = mlp_logits(14, NVEC), mlp_logits(14, NVEC, logit_bound=0.5)
    obs = 100 * torch.rand(5, 14)
    assert free.module(obs).abs().max() > 0.5 and bounded.module(obs).abs().max() <= 0.5
    with pytest.raises(ValueError, match="logit_bound=-1 is invalid"):
        mlp_logits(14, NVEC, logit_bound=-1)


def test_a_bounded_actor_starts_near_the_uniform_policy():
    env = RsmaMecEnv(ScenarioConfig(num_slots=4), batch_size=32)
    max_entropy = sum(math.log(n) for n in env.action_branches.nvec)
    entropies = {}
    for bound in (None, 1.0):
        torch.manual_seed(0)
        policy = make_gdrs(env, DiffusionActorConfig(logit_bound=bound)).collect_policy
        with torch.no_grad():
            dist = policy.get_dist(env.reset())
        entropies[bound] = float(dist.entropy().mean())
    assert entropies[None] < 0.5 * max_entropy < 0.8 * max_entropy < entropies[1.0]


def test_tied_q_values_give_one_option_per_branch_and_the_env_accepts_the_action():
    """torchrl's QValueModule sets every tied option; the DQN actor's takes the first, and the chosen value
    (the DQN target) is the maximum once, not once per tie."""
    env = RsmaMecEnv(ScenarioConfig(), batch_size=2)
    agent = make_dqn(env)
    qmodule = agent.eval_policy[-1]
    nvec = env.action_branches.nvec
    values = torch.randn(2, sum(nvec))
    values[:, 0:2] = 7.0  # the first branch's first two options tie for its maximum
    values[1] = 3.0  # every option of every branch ties
    td = qmodule(TensorDict({"action_value": values}, batch_size=[2]))
    blocks = td["action"].split(list(nvec), dim=-1)
    assert all(torch.equal(block.sum(-1), torch.ones(2, dtype=block.dtype)) for block in blocks)
    assert blocks[0][0, 0] == 1 and all(block[1, 0] == 1 for block in blocks)
    maxima = torch.stack([v.max(-1).values for v in values.split(list(nvec), dim=-1)]).sum(0)
    torch.testing.assert_close(td["chosen_action_value"].squeeze(-1), maxima)
    env.step(env.reset().update({"action": td["action"]}))
