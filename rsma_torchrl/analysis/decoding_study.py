"""How good is Proposition 1? Processed data of each SIC decoding order over random geometries and powers."""

from __future__ import annotations

import torch

from rsma_torchrl.envs.action_space import ActionBranches
from rsma_torchrl.envs.config import MAX_OPTIMAL_MESSAGES, ScenarioConfig
from rsma_torchrl.envs.grid import grid_position
from rsma_torchrl.envs.physics.channel import channel_gain
from rsma_torchrl.envs.physics.computing import processed_data
from rsma_torchrl.envs.physics.multiple_access import all_orders, uplink_rates
from rsma_torchrl.envs.terminals import sample_terminals

POLICIES = ("priority", "gain", "random", "optimal")


def decoding_study(cfg: ScenarioConfig, samples: int = 2000, seed: int = 0) -> list[dict]:
    """One row per decoding policy: share of samples where it reaches the optimum (within 1e-6),
    mean and worst relative loss of processed data against the exhaustive optimum.

    Each sample draws a layout, a UAV position on the grid, and for every GT offloading with a
    random non-zero power tuple; t = 1 s (processed data is proportional to t). The exhaustive
    optimum allows at most MAX_OPTIMAL_MESSAGES sub-messages, so larger scenarios are studied with
    as many GTs as fit (the ``num_gts`` column says how many).
    """
    num_gts = min(cfg.num_gts, MAX_OPTIMAL_MESSAGES // cfg.num_submessages)
    cfg = cfg.replace(access="rsma", decoding="optimal", layout="random", num_gts=num_gts, gt_positions=None,
                      task_cycles=None, task_data=None)
    g = torch.Generator().manual_seed(seed)
    terminals = sample_terminals(cfg, torch.Size([samples]), g, "cpu")
    n_x, n_y = cfg.n_cells
    cell = torch.stack([torch.randint(n_x, (samples,), generator=g), torch.randint(n_y, (samples,), generator=g)], -1)
    uav = grid_position(cfg, cell, torch.randint(cfg.n_altitudes, (samples,), generator=g))
    gain = channel_gain(uav, terminals.gt_position, cfg)
    table = torch.tensor(ActionBranches.from_config(cfg).power_fractions)
    nonzero = torch.nonzero(table.sum(-1) > 0).squeeze(-1)
    fractions = table[nonzero[torch.randint(len(nonzero), (samples, cfg.num_gts), generator=g)]]
    offload = torch.ones(samples, cfg.num_gts, dtype=torch.bool)
    t = torch.ones(samples, 1)
    inputs = (offload, terminals.task_cycles, terminals.task_data, t)
    perms = all_orders(cfg.num_messages)

    def processed(policy: str) -> torch.Tensor:
        rate = uplink_rates(gain, offload, fractions, cfg.replace(decoding=policy), generator=g,
                            permutations=perms, optimal_inputs=inputs)
        return processed_data(offload, rate / cfg.rate_unit, terminals.task_cycles, terminals.task_data, t,
                              cfg.f_uav, cfg.f_gt).sum(-1)

    best = processed("optimal")
    rows = []
    for policy in POLICIES:
        value = processed(policy)
        loss = ((best - value) / best).clamp(min=0)
        rows.append({"num_gts": num_gts, "split_ratios": "/".join(f"{m:g}" for m in cfg.split_ratios), "policy": policy,
                     "optimal_share": float((loss <= 1e-6).float().mean()), "mean_loss_pct": 100 * float(loss.mean()),
                     "worst_loss_pct": 100 * float(loss.max()), "mean_processed_kbit_per_s": float(value.mean()),
                     "samples": samples})
    return rows
