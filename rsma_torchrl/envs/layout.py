"""GT layouts: drawn uniformly from the env's generator, or given explicitly (docs/system_model.md section 2), and the
restart of episodes (all envs, or a mask of them) that both batched fronts share."""

from __future__ import annotations

import torch

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.physics.slot import Layout, UavState, initial_state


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


def seeded_layouts(cfg: ScenarioConfig, copies: int, seeds: list[int], device) -> Layout:
    """One block of ``copies`` layouts per seed, in order: block i is the layout an env of ``copies`` copies
    seeded ``seeds[i]`` starts from (the layouts of the members of a population)."""
    blocks = [draw_layout(cfg, torch.Size([copies]), torch.Generator(device=device).manual_seed(seed), device)
              for seed in seeds]
    return Layout(*(torch.cat(parts) for parts in zip(*blocks)))


def where_envs(mask: torch.Tensor, new: torch.Tensor, old: torch.Tensor) -> torch.Tensor:
    """torch.where with a [B] mask broadcast over the trailing dims of [B, ...] tensors."""
    return torch.where(mask.reshape(mask.shape + (1,) * (new.dim() - mask.dim())), new, old)


def restart_episodes(cfg: ScenarioConfig, state: UavState, layout: Layout, generator,
                     mask: torch.Tensor | None = None, keep_layout: bool = False) -> tuple[UavState, Layout]:
    """Fresh episodes for every env, or for the envs of a [B] ``mask``: the start state, and a new layout
    drawn from ``generator`` for layout='random' unless ``keep_layout`` (the other modes keep theirs)."""
    batch, device = state.slot.shape, state.slot.device
    fresh = initial_state(cfg, batch, device)
    drawn = draw_layout(cfg, batch, generator, device) if cfg.layout == "random" and not keep_layout else None
    if mask is None:
        return fresh, layout if drawn is None else drawn
    state = UavState(*(where_envs(mask, new, old) for new, old in zip(fresh, state)))
    if drawn is not None:
        layout = Layout(*(where_envs(mask, new, old) for new, old in zip(drawn, layout)))
    return state, layout
