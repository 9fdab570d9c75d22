"""Air-to-ground channel: elevation, LoS probability, path loss and power gain (section II-B)."""

from __future__ import annotations

import math

import torch

from rsma_torchrl.envs.config import ScenarioConfig


def elevation_deg(height: torch.Tensor, horizontal: torch.Tensor) -> torch.Tensor:
    """theta_k = arctan(h / l_k) in degrees, for h > 0 (h >= h_min >= 1 m): at l_k = 0, h / 0 = inf gives exactly
    90 degrees; atan of the ratio is several times cheaper than atan2 on CPU (docs/benchmarks.md)."""
    return torch.rad2deg(torch.atan(height / horizontal))


def los_probability(theta_deg: torch.Tensor, alpha: float, beta: float) -> torch.Tensor:
    """P_LoS = 1 / (1 + alpha exp(-beta (theta_k - alpha))), theta in degrees (Al-Hourani)."""
    return torch.sigmoid(beta * (theta_deg - alpha) - math.log(alpha))


def path_loss_db(height: torch.Tensor, horizontal: torch.Tensor, cfg: ScenarioConfig) -> torch.Tensor:
    """PL_k = 20 log10(sqrt(h^2 + l_k^2)) + A1 P_LoS + A2 in dB (the paper's mean path loss).

    A1 = zeta_LoS - zeta_NLoS, A2 = 20 log10(4 pi f_c / c) + zeta_NLoS.
    """
    a1 = cfg.zeta_los_db - cfg.zeta_nlos_db
    a2 = 20 * math.log10(4 * math.pi * cfg.carrier_hz / cfg.light_speed) + cfg.zeta_nlos_db
    distance_sq = height.square() + horizontal.square()
    p_los = los_probability(elevation_deg(height, horizontal), cfg.los_alpha, cfg.los_beta)
    return 10 * torch.log10(distance_sq) + a1 * p_los + a2


def channel_gain(uav_xyz: torch.Tensor, gt_xy: torch.Tensor, cfg: ScenarioConfig) -> torch.Tensor:
    """Power gain g_k = 10^(-PL_k / 10) from UAV [..., 3] to every GT [..., K, 2]; returns [..., K]."""
    dx, dy = gt_xy[..., 0] - uav_xyz[..., 0:1], gt_xy[..., 1] - uav_xyz[..., 1:2]
    horizontal = torch.sqrt(dx.square() + dy.square())  # 3x vector_norm over a trailing dim of 2
    height = uav_xyz[..., 2:3].expand_as(horizontal)
    return torch.pow(10.0, -path_loss_db(height, horizontal, cfg) / 10)
