"""The GDRS diffusion actor (paper section III-C): a denoiser, the VP schedule and the reverse chain.

torchrl's own DiffusionActor is a continuous-action DDPM trained on demonstrations; GDRS instead
runs the reverse chain from noise to per-branch logits and trains it through the SAC actor
loss, with gradients flowing through every denoising step, so this project writes its own.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import torch
import torch.nn.functional as F
from tensordict.nn import TensorDictModule
from torch import nn
from torchrl.envs.utils import ExplorationType, exploration_type

from rsma_torchrl.modules.activations import mish_class


def vp_schedule(steps: int, beta_min: float = 0.1, beta_max: float = 10.0) -> dict[str, torch.Tensor]:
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
    """

    def __init__(self, obs_dim: int, z_dim: int, hidden: int = 256, time_dim: int = 16, mish: str = "torch") -> None:
        super().__init__()
        self.z_dim, self.time_dim = z_dim, time_dim
        activation = mish_class(mish)
        self.time_mlp = nn.Sequential(
            SinusoidalEmbedding(time_dim), nn.Linear(time_dim, 2 * time_dim), activation(),
            nn.Linear(2 * time_dim, time_dim),
        )
        self.inp = nn.Linear(z_dim + time_dim + obs_dim, hidden)
        self.out = nn.Sequential(activation(), nn.Linear(hidden, hidden), activation(), nn.Linear(hidden, z_dim))

    def forward(self, z: torch.Tensor, t: torch.Tensor, obs: torch.Tensor) -> torch.Tensor:
        return self.out(self.inp(torch.cat([z, self.time_mlp(t).expand(*z.shape[:-1], -1), obs], dim=-1)))

    def condition(self, obs: torch.Tensor, steps: int) -> tuple[torch.Tensor, torch.Tensor]:
        """First-layer contributions of the observation [..., H] (with the bias) and of t = 1..T [T, H]."""
        w = self.inp.weight
        t = torch.arange(1, steps + 1, device=obs.device, dtype=obs.dtype)
        time_part = F.linear(self.time_mlp(t), w[:, self.z_dim:self.z_dim + self.time_dim])
        obs_part = F.linear(obs, w[:, self.z_dim + self.time_dim:], self.inp.bias)
        return obs_part, time_part

    def step(self, z: torch.Tensor, obs_part: torch.Tensor, time_part: torch.Tensor) -> torch.Tensor:
        """forward(z, t, obs) given ``condition``'s parts for that obs and t."""
        return self.out(F.linear(z, self.inp.weight[:, :self.z_dim]) + obs_part + time_part)


class ReverseDiffusion(nn.Module):
    """Runs the reverse chain z_T ~ N(0, I) -> z_0 conditioned on the observation; returns z_0.

    mean = (z_t - phi_t tanh(eps) / sqrt(1 - nu_bar_t)) / sqrt(nu_t) (mean_of_reverse_process),
    z_{t-1} = mean + sqrt(phi_tilde_t) * noise, no noise at the last step (update_rule, reading
    the paper's (phi_tilde/2)^2 as the DDPM std sqrt(phi_tilde)). In deterministic exploration
    the noise comes from a generator re-seeded with ``eval_seed`` at every call, so the output is
    a reproducible function of the observation.
    """

    def __init__(self, obs_dim: int, z_dim: int, steps: int = 20, beta_min: float = 0.1, beta_max: float = 10.0,
                 eval_seed: int = 0, mish: str = "torch") -> None:
        super().__init__()
        self.steps, self.z_dim, self.eval_seed = steps, z_dim, eval_seed
        self.denoiser = Denoiser(obs_dim, z_dim, mish=mish)
        for name, value in vp_schedule(steps, beta_min, beta_max).items():
            self.register_buffer(name, value)

    def _noise_source(self, device: torch.device) -> torch.Generator | None:
        if exploration_type() not in (ExplorationType.DETERMINISTIC, ExplorationType.MODE):
            return None
        return torch.Generator(device=device).manual_seed(self.eval_seed)

    def forward(self, obs: torch.Tensor) -> torch.Tensor:
        generator = self._noise_source(obs.device)
        shape = (*obs.shape[:-1], self.z_dim)
        z = torch.randn(shape, generator=generator, device=obs.device, dtype=obs.dtype)
        obs_part, time_part = self.denoiser.condition(obs, self.steps)
        for i in reversed(range(self.steps)):
            eps = torch.tanh(self.denoiser.step(z, obs_part, time_part[i]))
            z = (z - self.phi[i] * eps / torch.sqrt(1 - self.nu_bar[i])) / torch.sqrt(self.nu[i])
            if i > 0:
                noise = torch.randn(shape, generator=generator, device=obs.device, dtype=obs.dtype)
                z = z + torch.sqrt(self.phi_tilde[i]) * noise
        return z


class DiffusionActor(TensorDictModule):
    """TensorDictModule reading ``observation`` and writing ``logits`` [..., sum(nvec)] = z_0 of the chain.

    Wrap it in a ``ProbabilisticActor`` with ``FactorizedCategorical`` to get the branch-wise
    softmax policy (probability_distribution_softmax) that DiscreteSACLoss trains.
    """

    def __init__(self, obs_dim: int, nvec: Sequence[int], steps: int = 20, beta_min: float = 0.1,
                 beta_max: float = 10.0, eval_seed: int = 0, in_key: str = "observation",
                 out_key: str = "logits", mish: str = "torch") -> None:
        chain = ReverseDiffusion(obs_dim, sum(nvec), steps, beta_min, beta_max, eval_seed, mish)
        super().__init__(chain, in_keys=[in_key], out_keys=[out_key])
