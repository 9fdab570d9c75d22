"""The GDRS diffusion actor (paper section III-C): a denoiser, the VP schedule and the reverse chain.

torchrl's own DiffusionActor is a continuous-action DDPM trained on demonstrations; GDRS instead
runs the reverse chain from noise to per-branch logits and trains it through the SAC actor
loss, with gradients flowing through every denoising step, so this project writes its own.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torch import nn

from rsma_torchrl.modules.activations import mish_class
from rsma_torchrl.modules.fused_chain import CHAIN_IMPLEMENTATIONS, FusedChain, run_chain
from rsma_torchrl.modules.population import linear, linear_layer, member_blocks

# The paper's chain: T = 20 denoising steps over the VP schedule beta in [0.1, 10]; the one home of these defaults.
DENOISING_STEPS = 20
BETA_MIN = 0.1
BETA_MAX = 10.0
# |x| beyond which tanh'(x) = 1 - tanh(x)^2 < 0.02: where diagnosis (e) counts the chain's tanh as saturated,
# and where the saturation penalty starts
TANH_SATURATION = 2.65


def vp_schedule(steps: int, beta_min: float = BETA_MIN, beta_max: float = BETA_MAX,
                dtype: torch.dtype = torch.float32) -> dict[str, torch.Tensor]:
    """The VP schedule for t = 1..T as tensors of length T (computed in float64, returned in ``dtype``).

    phi_t = 1 - exp(-b_min/T - (2t-1)/(2T^2) (b_max - b_min)); nu_t = 1 - phi_t;
    nu_bar_t = prod_{k<=t} nu_k; phi_tilde_t = (1 - nu_bar_{t-1}) / (1 - nu_bar_t) phi_t
    (variance_of_reverse_process), with nu_bar_0 = 1.
    """
    if steps < 1:
        raise ValueError(f"denoising steps T={steps} is invalid: must be an integer >= 1")
    t = torch.arange(1, steps + 1, dtype=torch.float64)
    phi = 1 - torch.exp(-beta_min / steps - (2 * t - 1) / (2 * steps**2) * (beta_max - beta_min))
    nu = 1 - phi
    nu_bar = torch.cumprod(nu, 0)
    nu_bar_prev = torch.cat([torch.ones(1, dtype=torch.float64), nu_bar[:-1]])
    phi_tilde = (1 - nu_bar_prev) / (1 - nu_bar) * phi
    return {k: v.to(dtype) for k, v in dict(phi=phi, nu=nu, nu_bar=nu_bar, phi_tilde=phi_tilde).items()}


def posterior_coefficients(schedule: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    """The DDPM posterior mean's weights of x0 and z_t for t = 1..T: sqrt(nu_bar_{t-1}) phi_t / (1 - nu_bar_t)
    and sqrt(nu_t) (1 - nu_bar_{t-1}) / (1 - nu_bar_t), with nu_bar_0 = 1 (so t = 1 returns x0), in the
    schedule's dtype."""
    phi, nu, nu_bar = (schedule[k] for k in ("phi", "nu", "nu_bar"))
    nu_bar_prev = torch.cat([torch.ones(1, dtype=nu_bar.dtype), nu_bar[:-1]])
    return {"x0_coef": nu_bar_prev.sqrt() * phi / (1 - nu_bar), "z_coef": nu.sqrt() * (1 - nu_bar_prev) / (1 - nu_bar)}


def chain_weights(schedule: dict[str, torch.Tensor], x0_bound: float | None = None
                  ) -> list[tuple[float, float, float, float, float]]:
    """The reverse chain's update weights (a, b, scale, x0_weight, noise_weight) for t = T..1, as Python
    floats from a float64 schedule, so that a step is a few fused tensor ops.

    Unbounded (mean_of_reverse_process): z <- a z - b eps with a = 1 / sqrt(nu_t) and b = phi_t /
    sqrt((1 - nu_bar_t) nu_t). Bounded by c: x0 = c tanh((z - b eps) * scale) with b = sqrt(1 - nu_bar_t)
    and scale = 1 / (c sqrt(nu_bar_t)), then z <- a z + x0_weight tanh(...) with a = z_coef and x0_weight
    = x0_coef c (``posterior_coefficients``). Then (update_rule) z <- z + noise_weight noise, noise_weight
    = sqrt(phi_tilde_t), 0 at t = 1.
    """
    phi, nu, nu_bar, phi_tilde = (schedule[k] for k in ("phi", "nu", "nu_bar", "phi_tilde"))
    post = posterior_coefficients(schedule)
    weights = []
    for i in reversed(range(len(phi))):
        if x0_bound is None:
            update = (1 / nu[i].sqrt(), phi[i] / ((1 - nu_bar[i]) * nu[i]).sqrt(), 0.0, 0.0)
        else:
            update = (post["z_coef"][i], (1 - nu_bar[i]).sqrt(), 1 / (x0_bound * nu_bar[i].sqrt()),
                      post["x0_coef"][i] * x0_bound)
        weights.append(tuple(float(w) for w in (*update, phi_tilde[i].sqrt() if i > 0 else 0.0)))
    return weights


class SinusoidalEmbedding(nn.Module):
    """Transformer-style sin/cos embedding of the denoising step t."""

    def __init__(self, dim: int = 16) -> None:
        super().__init__()
        half = dim // 2
        self.register_buffer("freqs", torch.exp(-math.log(10000.0) * torch.arange(half) / max(half - 1, 1)))

    def forward(self, t: torch.Tensor) -> torch.Tensor:
        angles = t[..., None] * self.freqs
        return torch.cat([angles.sin(), angles.cos()], dim=-1)


class Denoiser(nn.Module):
    """epsilon_theta(z_t, t, s): embed(t) (16) -> 32 -> Mish -> 16; [z_t, t, s] -> 256 -> Mish -> 256 -> Mish -> dim(z).

    ``forward`` is the plain definition. The reverse chain evaluates the same first Linear in
    parts (``condition`` once per chain for the observation and every t, ``step`` per step for
    z_t), which gives the same numbers without recomputing the parts that do not change.
    With ``population`` = P > 1 every layer holds P members (``modules.population``) and the inputs
    of ``condition`` / ``step`` are [P, m, ...].
    """

    def __init__(self, obs_dim: int, z_dim: int, hidden: int = 256, time_dim: int = 16, mish: str = "torch",
                 population: int = 1) -> None:
        super().__init__()
        self.z_dim, self.time_dim, self.population = z_dim, time_dim, population
        activation = mish_class(mish)
        self.time_mlp = nn.Sequential(
            SinusoidalEmbedding(time_dim), linear_layer(time_dim, 2 * time_dim, population), activation(),
            linear_layer(2 * time_dim, time_dim, population),
        )
        self.inp = linear_layer(z_dim + time_dim + obs_dim, hidden, population)
        self.out = nn.Sequential(activation(), linear_layer(hidden, hidden, population), activation(),
                                 linear_layer(hidden, z_dim, population))

    def forward(self, z: torch.Tensor, t: torch.Tensor, obs: torch.Tensor) -> torch.Tensor:
        return self.out(self.inp(torch.cat([z, self.time_mlp(t).expand(*z.shape[:-1], -1), obs], dim=-1)))

    def condition(self, obs: torch.Tensor, steps: int) -> torch.Tensor:
        """First-layer contributions of the observation [m, obs_dim] (with the bias) and of t = 1..T, added:
        [T, m, H], or [T, P, m, H] for a population's [P, m, obs_dim]; row t - 1 is the part of step t."""
        w = self.inp.weight
        t = torch.arange(1, steps + 1, device=obs.device, dtype=obs.dtype)
        if self.population > 1:
            t = t.expand(self.population, steps)
        time_part = linear(self.time_mlp(t), w[..., self.z_dim:self.z_dim + self.time_dim])
        obs_part = linear(obs, w[..., self.z_dim + self.time_dim:], self.inp.bias)
        if self.population > 1:
            return obs_part + time_part.transpose(0, 1).unsqueeze(-2)
        return obs_part + time_part.unsqueeze(-2)

    def step(self, z: torch.Tensor, condition: torch.Tensor) -> torch.Tensor:
        """forward(z, t, obs) for z [m, z_dim] (or [P, m, z_dim]) given ``condition``'s row of that obs and t:
        one fused multiply-add (addmm / baddbmm) for the whole first layer."""
        w = self.inp.weight[..., :self.z_dim]
        if self.population > 1:
            return self.out(torch.baddbmm(condition, z, w.transpose(1, 2)))
        return self.out(torch.addmm(condition, z, w.t()))


@dataclass(frozen=True)
class ChainNoise:
    """Where a chain run's N(0, I) draws come from, chosen by whoever runs the chain: ``seed`` None, torch's
    global RNG (collection and the loss: new noise at every call); an integer, a generator seeded with it at
    every call (evaluation: the logits a reproducible function of the observation)."""

    seed: int | None = None

    def __post_init__(self) -> None:
        if self.seed is not None and (isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0):
            raise ValueError(f"chain noise seed={self.seed!r} is invalid: must be null or an integer >= 0")

    def generator(self, device: torch.device) -> torch.Generator | None:
        return None if self.seed is None else torch.Generator(device=device).manual_seed(self.seed)


class ReverseDiffusion(nn.Module):
    """Runs the reverse chain z_T ~ N(0, I) -> z_0 conditioned on the observation, with the noise its caller
    passes (a generator, or None for torch's global RNG); returns z_0 and the saturation term.

    mean = (z_t - phi_t tanh(eps) / sqrt(1 - nu_bar_t)) / sqrt(nu_t) (mean_of_reverse_process),
    z_{t-1} = mean + sqrt(phi_tilde_t) * noise, no noise at the last step (update_rule, reading the paper's
    (phi_tilde/2)^2 as the DDPM std sqrt(phi_tilde)). The options that are not the paper's chain (``x0_bound``,
    ``logit_scale``, ``learn_logit_scale``, ``eps_tanh=False``, ``saturation_penalty``) and why they exist are in
    docs/options.md ("The diffusion actor's options"). With ``population`` = P > 1 member i's rows
    (member-major) go through member i's denoiser.
    """

    def __init__(self, obs_dim: int, z_dim: int, steps: int = DENOISING_STEPS, beta_min: float = BETA_MIN,
                 beta_max: float = BETA_MAX, mish: str = "torch", population: int = 1,
                 x0_bound: float | None = None, logit_scale: float | None = None,
                 learn_logit_scale: bool = True, eps_tanh: bool = True, saturation_penalty: float = 0.0,
                 hidden: int = 256, chain: str = "autograd") -> None:
        super().__init__()
        if chain not in CHAIN_IMPLEMENTATIONS:
            raise ValueError(f"chain={chain!r} is invalid: must be one of {CHAIN_IMPLEMENTATIONS}")
        if chain == "fused" and (x0_bound is not None or saturation_penalty > 0):
            raise ValueError("chain='fused' is invalid with actor.logit_bound or actor.saturation_penalty set: only "
                             "the paper's form of the chain is fused (modules/fused_chain.py); use chain=autograd")
        if x0_bound is not None and not x0_bound > 0:
            raise ValueError(f"x0_bound={x0_bound} is invalid: must be null or a number > 0")
        if logit_scale is not None and not logit_scale > 0:
            raise ValueError(f"logit_scale={logit_scale} is invalid: must be null or a number > 0")
        if not saturation_penalty >= 0 or (saturation_penalty > 0 and not eps_tanh):
            raise ValueError(f"saturation_penalty={saturation_penalty} is invalid: must be a number >= 0, and 0 "
                             "without eps_tanh (it penalises the saturation of the chain's tanh)")
        self.steps, self.z_dim, self.population = steps, z_dim, population
        self.mish, self.fused = mish, chain == "fused"
        self.x0_bound, self.eps_tanh, self.saturation_penalty = x0_bound, eps_tanh, saturation_penalty
        shape = (population, z_dim) if population > 1 else (z_dim,)
        initial = None if logit_scale is None else torch.full(shape, math.log(logit_scale))
        if initial is not None and learn_logit_scale:
            self.log_logit_scale = nn.Parameter(initial)
        else:
            self.register_buffer("log_logit_scale", initial)
        self.denoiser = Denoiser(obs_dim, z_dim, hidden, mish=mish, population=population)
        schedule = vp_schedule(steps, beta_min, beta_max, torch.float64)
        for name, value in schedule.items():
            self.register_buffer(name, value.float())
        self.step_weights = chain_weights(schedule, x0_bound)

    def _noise(self, shape: tuple[int, ...], generator: torch.Generator | None, obs: torch.Tensor) -> torch.Tensor:
        """All the chain's N(0, I) draws at once, [T, *shape]: z_T first, then the noise of steps T..2. The
        seeded noise of a population is one draw for [m, dim] shared by every member, the draw a single
        agent evaluating the same m observations gets."""
        if generator is not None and self.population > 1:
            one = torch.randn((self.steps, *shape[1:]), generator=generator, device=obs.device, dtype=obs.dtype)
            return one.unsqueeze(1).expand(self.steps, *shape)
        return torch.randn((self.steps, *shape), generator=generator, device=obs.device, dtype=obs.dtype)

    def forward(self, obs: torch.Tensor, generator: torch.Generator | None = None
                ) -> tuple[torch.Tensor, torch.Tensor | None]:
        """z_0 [..., z_dim], and with a saturation penalty and gradients on, the penalty term per row [...]
        (lambda / T sum_t mean relu(|eps_t| - 2.65)^2), else None."""
        batch_shape = obs.shape[:-1]
        obs = member_blocks(obs, self.population) if self.population > 1 else obs.reshape(-1, obs.shape[-1])
        shape = (*obs.shape[:-1], self.z_dim)
        noise = self._noise(shape, generator, obs)
        if self.fused:
            return self._scaled(self._fused(obs, noise)).reshape(*batch_shape, self.z_dim), None
        conditions = self.denoiser.condition(obs, self.steps).unbind(0)  # unbind: one gradient op for all rows
        z = noise[0]
        penalise = self.saturation_penalty > 0 and torch.is_grad_enabled()
        excess = torch.zeros(shape[:-1], device=obs.device, dtype=obs.dtype) if penalise else None
        for k, (a, b, scale, x0_weight, noise_weight) in enumerate(self.step_weights):
            eps = self.denoiser.step(z, conditions[self.steps - 1 - k])
            if penalise:
                excess = excess + torch.relu(eps.abs() - TANH_SATURATION).square().mean(-1)
            eps = torch.tanh(eps) if self.eps_tanh else eps
            if self.x0_bound is None:
                z = torch.add(z * a, eps, alpha=-b)
            else:
                x0 = torch.tanh(torch.add(z, eps, alpha=-b) * scale)
                z = torch.add(z * a, x0, alpha=x0_weight)
            if noise_weight:
                z = torch.add(z, noise[k + 1], alpha=noise_weight)
        saturation = None
        if penalise:
            saturation = (excess * (self.saturation_penalty / self.steps)).reshape(batch_shape)
        return self._scaled(z).reshape(*batch_shape, self.z_dim), saturation

    def _fused(self, obs: torch.Tensor, noise: torch.Tensor) -> torch.Tensor:
        """z_0 by ``modules.fused_chain``: one forward, and with gradients one hand-written backward."""
        denoiser = self.denoiser
        conditions = denoiser.condition(obs, self.steps)
        w_z = denoiser.inp.weight[..., :self.z_dim]
        hidden = (denoiser.out[1].weight, denoiser.out[1].bias, denoiser.out[3].weight, denoiser.out[3].bias)
        if torch.is_grad_enabled():
            return FusedChain.apply(conditions, noise, w_z, *hidden, self.step_weights, self.eps_tanh, self.mish)
        return run_chain(conditions, noise, w_z, hidden, self.step_weights, self.eps_tanh, self.mish)

    def _scaled(self, z: torch.Tensor) -> torch.Tensor:
        """z_0 times the learned (or fixed) per-logit gain, where there is one."""
        if self.log_logit_scale is None:
            return z
        gain = self.log_logit_scale.exp()
        return z * (gain.unsqueeze(1) if self.population > 1 else gain)


class NoiseMarginalLogits(nn.Module):
    """The per-branch log-probabilities of the diffusion policy averaged over ``draws`` runs of ``chain``:
    log (1/N sum_n softmax_b(z_0^(n))) for each branch b, as logits [..., sum(nvec)].

    The policy a GDRS actor samples is the softmax of z_0 mixed over the chain's noise, so its mode per branch
    is the argmax of this average, where one run of the chain (the paper's sampling made deterministic by a
    fixed noise draw) gives the mode of one draw only. With seeded ``noise`` the N draws are one seeded draw
    for N copies of every observation, so the result is a reproducible function of the observation, and a
    population member's equals the single agent's. torchrl has no module that marginalises an actor's latent
    noise, hence this one; it shares ``chain``'s parameters.
    """

    def __init__(self, chain: ReverseDiffusion, nvec: Sequence[int], draws: int, noise: ChainNoise) -> None:
        super().__init__()
        if isinstance(draws, bool) or not isinstance(draws, int) or draws < 1:
            raise ValueError(f"draws={draws!r} is invalid: must be an integer >= 1")
        self.chain, self.nvec, self.draws, self.noise = chain, tuple(int(n) for n in nvec), draws, noise

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        batch_shape = obs.shape[:-1]
        rows = obs.reshape(-1, obs.shape[-1])
        copies = rows.unsqueeze(1).expand(-1, self.draws, -1).reshape(-1, rows.shape[-1])  # member-major kept
        logits = self.chain(copies, self.noise.generator(obs.device))[0].reshape(rows.shape[0], self.draws, -1)
        marginal = [part.log_softmax(-1).logsumexp(1) - math.log(self.draws) for part in logits.split(self.nvec, -1)]
        return torch.cat(marginal, -1).reshape(*batch_shape, -1)


class DiffusionActor(TensorDictModuleBase):
    """Reads ``observation`` and writes ``logits`` [..., z_dim] = z_0 of one run of ``chain`` with ``noise``'s
    draws, and with ``saturation_key`` the chain's saturation term there (the loss's actor, which adds it).

    Collection, the loss and evaluation each hold one over the same chain, with their own noise. Wrap it in a
    ``ProbabilisticActor`` with ``FactorizedCategorical`` to get the branch-wise softmax policy
    (probability_distribution_softmax) that DiscreteSACLoss trains.
    """

    def __init__(self, chain: ReverseDiffusion, noise: ChainNoise, in_key: str = "observation",
                 out_key: str = "logits", saturation_key: str | None = None) -> None:
        super().__init__()
        self.module, self.noise, self.saturation_key = chain, noise, saturation_key
        self.in_keys = [in_key]
        self.out_keys = [out_key] + ([saturation_key] if saturation_key else [])

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        obs = tensordict.get(self.in_keys[0])
        logits, saturation = self.module(obs, self.noise.generator(obs.device))
        tensordict.set(self.out_keys[0], logits)
        if self.saturation_key and saturation is not None:
            tensordict.set(self.saturation_key, saturation)
        return tensordict
