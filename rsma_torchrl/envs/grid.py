"""The UAV's grid: cell indices and altitude levels <-> metres, the one place that converts them."""

from __future__ import annotations

import torch

from rsma_torchrl.envs.config import ScenarioConfig


def grid_spacing(cfg: ScenarioConfig, device: torch.device | str | None = None) -> torch.Tensor:
    """[grid_x, grid_y] in m, float32."""
    return torch.tensor([cfg.grid_x, cfg.grid_y], dtype=torch.float32, device=device)


def grid_position(cfg: ScenarioConfig, cell: torch.Tensor, level: torch.Tensor,
                  spacing: torch.Tensor | None = None) -> torch.Tensor:
    """UAV x, y, h in m [..., 3] (float32) of grid cells [..., 2] and altitude levels [...].

    ``spacing`` is ``grid_spacing(cfg)`` on the right device, passed in by callers that convert every step.
    """
    spacing = grid_spacing(cfg, cell.device) if spacing is None else spacing
    xy = cell.to(torch.float32) * spacing
    h = cfg.h_min + level.to(torch.float32) * cfg.h_step
    return torch.cat([xy, h[..., None]], dim=-1)


def nearest_cell(cfg: ScenarioConfig, xy: torch.Tensor) -> torch.Tensor:
    """The grid cell [..., 2] (int64) nearest to horizontal positions [..., 2] in m."""
    return torch.round(xy / grid_spacing(cfg, xy.device)).long()


def nearest_level(cfg: ScenarioConfig, height: torch.Tensor) -> torch.Tensor:
    """The altitude level [...] (int64) nearest to heights [...] in m."""
    return torch.round((height - cfg.h_min) / cfg.h_step).long()


def start_grid(cfg: ScenarioConfig) -> tuple[int, int, int]:
    """The start's (cell x, cell y, altitude level)."""
    return (round(cfg.start_x / cfg.grid_x), round(cfg.start_y / cfg.grid_y),
            round((cfg.start_h - cfg.h_min) / cfg.h_step))
