"""The computing model: offloaded share kappa and processed data (section II-C)."""

from __future__ import annotations

import torch


def offload_kappa(
    rate_kbps: torch.Tensor, task_cycles: torch.Tensor, task_data: torch.Tensor, f_uav: float
) -> torch.Tensor:
    """kappa_k = f_u D_k / (r_k C_k + f_u D_k): the share of the offloaded stream the UAV can compute."""
    served = f_uav * task_data
    return served / (rate_kbps * task_cycles + served)


def processed_data(
    offload: torch.Tensor,
    rate_kbps: torch.Tensor,
    task_cycles: torch.Tensor,
    task_data: torch.Tensor,
    duration: torch.Tensor,
    f_uav: float,
    f_gt: float,
) -> torch.Tensor:
    """processed_k = a_k kappa_k t_n r_k + (1 - a_k) t_n f_g in kbit (task_data equation).

    ``duration`` broadcasts against the GT dimension (shape [..., 1]).
    """
    kappa = offload_kappa(rate_kbps, task_cycles, task_data, f_uav)
    return torch.where(offload, kappa * duration * rate_kbps, duration * f_gt)
