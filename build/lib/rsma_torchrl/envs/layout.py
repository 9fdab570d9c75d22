"""GT layouts: drawn uniformly from the env's generator, or given explicitly (docs/system_model.md section 2)."""

from __future__ import annotations

import torch

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.physics.slot import Layout


def _uniform(shape, low: float, high: float, generator, device) -> torch.Tensor:
    return low + (high - low) * torch.rand(shape, generator=generator, device=device)


def sample_layout(
    cfg: ScenarioConfig, batch_shape: torch.Size, generator: torch.Generator | None, device
) -> Layout:
    """GT positions uniform in the area, C_k uniform in task_cycles_range, D_k in task_data_range."""
    k = cfg.num_gts
    x = _uniform((*batch_shape, k), 0.0, cfg.area_x, generator, device)
    y = _uniform((*batch_shape, k), 0.0, cfg.area_y, generator, device)
    cycles = _uniform((*batch_shape, k), *cfg.task_cycles_range, generator, device)
    data = _uniform((*batch_shape, k), *cfg.task_data_range, generator, device)
    return Layout(torch.stack([x, y], dim=-1), cycles, data)


def explicit_layout(cfg: ScenarioConfig, batch_shape: torch.Size, device) -> Layout:
    """The layout written in the config (layout='explicit'), repeated over the batch."""
    position = torch.tensor(cfg.gt_positions, dtype=torch.float32, device=device)
    cycles = torch.tensor(cfg.task_cycles, dtype=torch.float32, device=device)
    data = torch.tensor(cfg.task_data, dtype=torch.float32, device=device)
    return Layout(
        position.expand(*batch_shape, -1, -1).clone(),
        cycles.expand(*batch_shape, -1).clone(),
        data.expand(*batch_shape, -1).clone(),
    )


def draw_layout(cfg: ScenarioConfig, batch_shape: torch.Size, generator, device) -> Layout:
    """The layout a reset starts from: explicit, or one draw shared by the batch ('fixed'), or
    one draw per env ('random')."""
    if cfg.layout == "explicit":
        return explicit_layout(cfg, batch_shape, device)
    if cfg.layout == "fixed":
        one = sample_layout(cfg, torch.Size([]), generator, device)
        return Layout(*(x.expand(*batch_shape, *x.shape).clone() for x in one))
    return sample_layout(cfg, batch_shape, generator, device)
