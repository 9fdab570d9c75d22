"""A slot's allocation choices as index vectors (offload_1..K, power_1..K): each GT's options, every distinct joint
choice, and the reduced choices where a GT's rate depends only on its total power (``solvability.reducible``)."""

from __future__ import annotations

import functools
from itertools import product

import torch

from rsma_torchrl.envs.action_space import ActionBranches
from rsma_torchrl.envs.config import ScenarioConfig


def gt_options(cfg: ScenarioConfig) -> torch.Tensor:
    """One GT's distinct (offload, power) options: local (its power is never transmitted, so power 0
    stands for all n_power equivalent actions) or offload at each power tuple: [1 + n_power, 2]."""
    n_power = len(ActionBranches.from_config(cfg).power_fractions)
    return torch.tensor([(0, 0)] + [(1, j) for j in range(n_power)], dtype=torch.long)


def all_choices(cfg: ScenarioConfig) -> torch.Tensor:
    """Every distinct joint choice as (offload_1..K, power_1..K): [(1 + n_power)^K, 2K]. The other
    2^K n_power^K - (1 + n_power)^K joint actions differ only in the power of local GTs."""
    options = gt_options(cfg).tolist()
    k = cfg.num_gts
    rows = [[o for o, _ in combo] + [p for _, p in combo] for combo in product(options, repeat=k)]
    return torch.tensor(rows, dtype=torch.long)


def total_power_options(cfg: ScenarioConfig) -> tuple[torch.Tensor, torch.Tensor]:
    """One GT's options when its rate depends on its total power only: (offload, power index) [1 + T, 2], local
    first, then offloading at each distinct total > 0 with the first power tuple of that total; and the totals
    (fractions of P_max) [1 + T]."""
    totals: dict[float, int] = {}
    for index, fractions in enumerate(ActionBranches.from_config(cfg).power_fractions):
        totals.setdefault(round(sum(fractions), 9), index)
    offloading = sorted((total, index) for total, index in totals.items() if total > 0)
    options = torch.tensor([(0, 0)] + [(1, index) for _, index in offloading], dtype=torch.long)
    return options, torch.tensor([0.0] + [total for total, _ in offloading])


@functools.cache
def reduced_choices(cfg: ScenarioConfig) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Every reduced joint choice as (offload_1..K, power_1..K) [5^K, 2K] at the defaults, with its offload flags and
    total transmit powers (W) [5^K, K]: only where ``exact_search`` enumerates them (decoding='optimal', at most
    EXHAUSTIVE_LIMIT choices x orders), built once per scenario, never modified."""
    k = cfg.num_gts
    options, totals = total_power_options(cfg)
    picks = torch.cartesian_prod(*[torch.arange(len(options))] * k).reshape(-1, k)
    choices = torch.cat([options[picks, 0], options[picks, 1]], dim=-1)
    return choices, choices[:, :k] == 1, totals[picks].float() * cfg.p_max_w
