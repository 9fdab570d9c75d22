"""Air-to-ground channel: elevation, LoS probability, path loss and power gain (section II-B)."""

from __future__ import annotations

import math

import torch

from rsma_torchrl.envs.config import ScenarioConfig


def elevation_deg(height: torch.Tensor, horizontal: torch.Tensor) -> torch.Tensor:
    """theta_k = arctan(h / l_k) in degrees; atan2 gives 90 degrees at l_k = 0 without a division."""
    return torch.rad2deg(torch.atan2(height, horizontal))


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
    horizontal = torch.linalg.vector_norm(gt_xy - uav_xyz[..., None, :2], dim=-1)
    height = uav_xyz[..., 2:3].expand_as(horizontal)
    return torch.pow(10.0, -path_loss_db(height, horizontal, cfg) / 10)
