"""The GDRS diffusion actor (paper section III-C): a denoiser, the VP schedule and the reverse chain.

torchrl's own DiffusionActor is a continuous-action DDPM trained on demonstrations; GDRS instead
runs the reverse chain from noise to per-branch logits and trains it through the SAC actor
loss, with gradients flowing through every denoising step, so this project writes its own.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import torch
from tensordict.nn import TensorDictModule
from torch import nn
from torchrl.envs.utils import ExplorationType, exploration_type

from rsma_torchrl.modules.activations import mish_class
from rsma_torchrl.modules.population import linear, linear_layer, member_blocks

# The paper's chain: T = 20 denoising steps over the VP schedule beta in [0.1, 10]; the one home of these defaults.
DENOISING_STEPS = 20
BETA_MIN = 0.1
BETA_MAX = 10.0


def vp_schedule(steps: int, beta_min: float = BETA_MIN, beta_max: float = BETA_MAX) -> dict[str, torch.Tensor]:
    """The VP schedule for t = 1..T as tensors of length T.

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
    return {k: v.float() for k, v in dict(phi=phi, nu=nu, nu_bar=nu_bar, phi_tilde=phi_tilde).items()}


def posterior_coefficients(schedule: dict[str, torch.Tensor]) -> dict[str, torch.Tensor]:
    """The DDPM posterior mean's weights of x0 and z_t for t = 1..T: sqrt(nu_bar_{t-1}) phi_t / (1 - nu_bar_t)
    and sqrt(nu_t) (1 - nu_bar_{t-1}) / (1 - nu_bar_t), with nu_bar_0 = 1 (so t = 1 returns x0)."""
    phi, nu, nu_bar = (schedule[k].double() for k in ("phi", "nu", "nu_bar"))
    nu_bar_prev = torch.cat([torch.ones(1, dtype=torch.float64), nu_bar[:-1]])
    return {"x0_coef": (nu_bar_prev.sqrt() * phi / (1 - nu_bar)).float(),
            "z_coef": (nu.sqrt() * (1 - nu_bar_prev) / (1 - nu_bar)).float()}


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

    def condition(self, obs: torch.Tensor, steps: int) -> tuple[torch.Tensor, torch.Tensor]:
        """First-layer contributions of the observation [..., H] (with the bias) and of t = 1..T: [T, H],
        or [P, T, H] for a population."""
        w = self.inp.weight
        t = torch.arange(1, steps + 1, device=obs.device, dtype=obs.dtype)
        if self.population > 1:
            t = t.expand(self.population, steps)
        time_part = linear(self.time_mlp(t), w[..., self.z_dim:self.z_dim + self.time_dim])
        obs_part = linear(obs, w[..., self.z_dim + self.time_dim:], self.inp.bias)
        return obs_part, time_part

    def step(self, z: torch.Tensor, obs_part: torch.Tensor, time_part: torch.Tensor) -> torch.Tensor:
        """forward(z, t, obs) given ``condition``'s parts for that obs and t ([H], or [P, 1, H])."""
        return self.out(linear(z, self.inp.weight[..., :self.z_dim]) + obs_part + time_part)


class ReverseDiffusion(nn.Module):
    """Runs the reverse chain z_T ~ N(0, I) -> z_0 conditioned on the observation; returns z_0.

    mean = (z_t - phi_t tanh(eps) / sqrt(1 - nu_bar_t)) / sqrt(nu_t) (mean_of_reverse_process),
    z_{t-1} = mean + sqrt(phi_tilde_t) * noise, no noise at the last step (update_rule, reading
    the paper's (phi_tilde/2)^2 as the DDPM std sqrt(phi_tilde)). With ``x0_bound`` = c (not the
    paper's chain, an option) every step forms DDPM's estimate x0 = (z_t - sqrt(1 - nu_bar_t) eps) /
    sqrt(nu_bar_t), bounds it smoothly, c tanh(x0 / c) (clip_denoised without its dead gradients), and
    takes the posterior mean sqrt(nu_bar_{t-1}) phi_t / (1 - nu_bar_t) x0 + sqrt(nu_t) (1 - nu_bar_{t-1})
    / (1 - nu_bar_t) z_t, which equals the mean above for the unbounded x0; z_0 is then the bounded
    x0 itself, so the logits lie in (-c, c). In deterministic exploration
    the noise comes from a generator re-seeded with ``eval_seed`` at every call, so the output is
    a reproducible function of the observation. With ``population`` = P > 1 the observations are
    member-major (``modules.population``) and member i's rows go through member i's denoiser.
    """

    def __init__(self, obs_dim: int, z_dim: int, steps: int = DENOISING_STEPS, beta_min: float = BETA_MIN,
                 beta_max: float = BETA_MAX, eval_seed: int = 0, mish: str = "torch", population: int = 1,
                 x0_bound: float | None = None) -> None:
        super().__init__()
        if x0_bound is not None and not x0_bound > 0:
            raise ValueError(f"x0_bound={x0_bound} is invalid: must be null or a number > 0")
        self.steps, self.z_dim, self.eval_seed, self.population = steps, z_dim, eval_seed, population
        self.x0_bound = x0_bound
        self.denoiser = Denoiser(obs_dim, z_dim, mish=mish, population=population)
        schedule = vp_schedule(steps, beta_min, beta_max)
        for name, value in schedule.items():
            self.register_buffer(name, value)
        for name, value in posterior_coefficients(schedule).items():
            self.register_buffer(name, value, persistent=False)

    def _noise_source(self, device: torch.device) -> torch.Generator | None:
        if exploration_type() not in (ExplorationType.DETERMINISTIC, ExplorationType.MODE):
            return None
        return torch.Generator(device=device).manual_seed(self.eval_seed)

    def _noise(self, shape: tuple[int, ...], generator: torch.Generator | None, obs: torch.Tensor) -> torch.Tensor:
        """N(0, I) of ``shape``; the evaluation noise of a population is one draw for [m, dim] shared by every
        member, the draw a single agent evaluating the same m observations gets."""
        if generator is not None and self.population > 1:
            one = torch.randn(shape[1:], generator=generator, device=obs.device, dtype=obs.dtype)
            return one.expand(shape)
        return torch.randn(shape, generator=generator, device=obs.device, dtype=obs.dtype)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        batch_shape = obs.shape[:-1]
        if self.population > 1:
            obs = member_blocks(obs, self.population)
        generator = self._noise_source(obs.device)
        shape = (*obs.shape[:-1], self.z_dim)
        z = self._noise(shape, generator, obs)
        obs_part, time_part = self.denoiser.condition(obs, self.steps)
        for i in reversed(range(self.steps)):
            eps = torch.tanh(self.denoiser.step(z, obs_part, time_part.select(-2, i).unsqueeze(-2)))
            if self.x0_bound is None:
                z = (z - self.phi[i] * eps / torch.sqrt(1 - self.nu_bar[i])) / torch.sqrt(self.nu[i])
            else:
                x0 = (z - torch.sqrt(1 - self.nu_bar[i]) * eps) / torch.sqrt(self.nu_bar[i])
                x0 = self.x0_bound * torch.tanh(x0 / self.x0_bound)
                z = self.x0_coef[i] * x0 + self.z_coef[i] * z
            if i > 0:
                noise = self._noise(shape, generator, obs)
                z = z + torch.sqrt(self.phi_tilde[i]) * noise
        return z.reshape(*batch_shape, self.z_dim)


class DiffusionActor(TensorDictModule):
    """TensorDictModule reading ``observation`` and writing ``logits`` [..., sum(nvec)] = z_0 of the chain.

    Wrap it in a ``ProbabilisticActor`` with ``FactorizedCategorical`` to get the branch-wise
    softmax policy (probability_distribution_softmax) that DiscreteSACLoss trains.
    """

    def __init__(self, obs_dim: int, nvec: Sequence[int], steps: int = DENOISING_STEPS, beta_min: float = BETA_MIN,
                 beta_max: float = BETA_MAX, eval_seed: int = 0, in_key: str = "observation",
                 out_key: str = "logits", mish: str = "torch", population: int = 1,
                 x0_bound: float | None = None) -> None:
        chain = ReverseDiffusion(obs_dim, sum(nvec), steps, beta_min, beta_max, eval_seed, mish, population, x0_bound)
        super().__init__(chain, in_keys=[in_key], out_keys=[out_key])
