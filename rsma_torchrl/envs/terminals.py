"""The ground terminals (``GroundTerminals``: positions and tasks) of each env copy, placed as the config's layout
mode says (drawn from the env's generator, or given explicitly; docs/system_model.md section 2), and the
restart of episodes (all envs, or a mask of them) that both batched fronts share.

Three names, three things: ``ScenarioConfig.layout`` is the layout mode ('fixed', 'random', 'explicit'),
``GroundTerminals`` the tensors of one placement, ``ActionBranches`` the branch structure of the action.
"""

from __future__ import annotations

import torch

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.physics.slot import GroundTerminals, UavState, initial_state


def _uniform(shape, low: float, high: float, generator, device) -> torch.Tensor:
    return low + (high - low) * torch.rand(shape, generator=generator, device=device)


def sample_terminals(
    cfg: ScenarioConfig, batch_shape: torch.Size, generator: torch.Generator | None, device
) -> GroundTerminals:
    """GT positions uniform in the area, C_k uniform in task_cycles_range, D_k in task_data_range."""
    k = cfg.num_gts
    x = _uniform((*batch_shape, k), 0.0, cfg.area_x, generator, device)
    y = _uniform((*batch_shape, k), 0.0, cfg.area_y, generator, device)
    cycles = _uniform((*batch_shape, k), *cfg.task_cycles_range, generator, device)
    data = _uniform((*batch_shape, k), *cfg.task_data_range, generator, device)
    return GroundTerminals(torch.stack([x, y], dim=-1), cycles, data)


def explicit_terminals(cfg: ScenarioConfig, batch_shape: torch.Size, device) -> GroundTerminals:
    """The layout written in the config (layout='explicit'), repeated over the batch."""
    position = torch.tensor(cfg.gt_positions, dtype=torch.float32, device=device)
    cycles = torch.tensor(cfg.task_cycles, dtype=torch.float32, device=device)
    data = torch.tensor(cfg.task_data, dtype=torch.float32, device=device)
    return GroundTerminals(
        position.expand(*batch_shape, -1, -1).clone(),
        cycles.expand(*batch_shape, -1).clone(),
        data.expand(*batch_shape, -1).clone(),
    )


def draw_terminals(cfg: ScenarioConfig, batch_shape: torch.Size, generator, device) -> GroundTerminals:
    """The layout a reset starts from: explicit, or one draw shared by the batch ('fixed'), or
    one draw per env ('random')."""
    if cfg.layout == "explicit":
        return explicit_terminals(cfg, batch_shape, device)
    if cfg.layout == "fixed":
        one = sample_terminals(cfg, torch.Size([]), generator, device)
        return GroundTerminals(*(x.expand(*batch_shape, *x.shape).clone() for x in one))
    return sample_terminals(cfg, batch_shape, generator, device)


def seeded_terminals(cfg: ScenarioConfig, copies: int, seeds: list[int], device) -> GroundTerminals:
    """One block of ``copies`` layouts per seed, in order: block i is the layout an env of ``copies`` copies
    seeded ``seeds[i]`` starts from (the layouts of the members of a population)."""
    blocks = [draw_terminals(cfg, torch.Size([copies]), torch.Generator(device=device).manual_seed(seed), device)
              for seed in seeds]
    return GroundTerminals(*(torch.cat(parts) for parts in zip(*blocks)))


def fixed_layouts(cfg: ScenarioConfig, seeds: list[int], device) -> GroundTerminals:
    """The layout='fixed' layout of each seed, one copy each [len(seeds), ...]: what a run on one layout with
    that env seed trains on, whatever ``cfg.layout`` says (held-out layouts for a policy trained on many)."""
    return seeded_terminals(cfg.replace(layout="fixed", gt_positions=None, task_cycles=None, task_data=None),
                            1, seeds, device)


def where_envs(mask: torch.Tensor, new: torch.Tensor, old: torch.Tensor) -> torch.Tensor:
    """torch.where with a [B] mask broadcast over the trailing dims of [B, ...] tensors."""
    return torch.where(mask.reshape(mask.shape + (1,) * (new.dim() - mask.dim())), new, old)


def restart_episodes(cfg: ScenarioConfig, state: UavState, terminals: GroundTerminals, generator,
                     mask: torch.Tensor | None = None, keep_terminals: bool = False
                     ) -> tuple[UavState, GroundTerminals]:
    """Fresh episodes for every env, or for the envs of a [B] ``mask``: the start state, and a new layout
    drawn from ``generator`` for layout='random' unless ``keep_terminals`` (the other modes keep theirs)."""
    batch, device = state.slot.shape, state.slot.device
    fresh = initial_state(cfg, batch, device)
    drawn = draw_terminals(cfg, batch, generator, device) if cfg.random_layouts and not keep_terminals else None
    if mask is None:
        return fresh, terminals if drawn is None else drawn
    state = UavState(*(where_envs(mask, new, old) for new, old in zip(fresh, state)))
    if drawn is not None:
        terminals = GroundTerminals(*(where_envs(mask, new, old) for new, old in zip(drawn, terminals)))
    return state, terminals
