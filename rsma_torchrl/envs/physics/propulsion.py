"""Rotary-wing UAV propulsion power and energy (the paper's energy model)."""

from __future__ import annotations

import torch

from rsma_torchrl.envs.config import ScenarioConfig


def propulsion_power(v_h: torch.Tensor, v_v: torch.Tensor, cfg: ScenarioConfig) -> torch.Tensor:
    """Propulsion power in W at horizontal speed v_h and vertical speed v_v (m/s).

    P = W0 (1 + 3 v_h^2/U_t^2) + 0.5 F0 rho s M v_h^3
        + W1 (sqrt(1 + v_h^4/(4 v_bar^4)) - v_h^2/(2 v_bar^2))^(1/2) + W2 v_v.
    The induced term uses sqrt(1+x^2) - x = 1/(hypot(1, x) + x), which neither cancels to a
    negative number nor overflows in x^2, so high speeds give no NaN or inf.
    """
    blade = cfg.blade_power * (1 + 3 * v_h.square() / cfg.tip_speed**2)
    parasite = 0.5 * cfg.fuselage_drag * cfg.air_density * cfg.rotor_solidity * cfg.rotor_area * v_h.pow(3)
    x = v_h.square() / (2 * cfg.induced_velocity**2)
    induced = cfg.induced_power * torch.rsqrt(torch.hypot(x.new_ones(()), x) + x)
    return blade + parasite + induced + cfg.climb_power * v_v


def propulsion_energy(
    v_h: torch.Tensor, v_v: torch.Tensor, duration: torch.Tensor, cfg: ScenarioConfig
) -> torch.Tensor:
    """Slot propulsion energy E = t_n * P(v_h, v_v) in J (the paper's E_n)."""
    return duration * propulsion_power(v_h, v_v, cfg)
