"""A slot's allocation choices scored at UAV positions: each choice's throughput A (processed data per second,
kbit/s, weighted by lambda1: the slot's reward per second before energy) and its C10 flag, from the env's own
physics; the uplink rates (bit/s) are the physics'."""

from __future__ import annotations

import torch

from rsma_torchrl.envs.action_space import ActionBranches
from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.physics.computing import processed_data
from rsma_torchrl.envs.physics.multiple_access import (
    all_orders,
    decoding_order,
    fdma_rates,
    message_powers,
    message_snr,
    optimal_order,
    priority_weights,
    sic_rates,
    uplink_rates,
)
from rsma_torchrl.envs.physics.slot import rate_violation
from rsma_torchrl.solvers.frontier import gt_order


def best_orders(cfg: ScenarioConfig, snr: torch.Tensor, offload: torch.Tensor, cycles: torch.Tensor,
                data: torch.Tensor, repeats: int) -> torch.Tensor:
    """The env's ``decoding='optimal'`` order [P, C, M] of every choice's messages (snr [P, C, M], each GT's
    ``repeats`` messages adjacent in the flat index), searched over every order as ``optimal_order`` does in a
    slot; processed data is proportional to the duration, so the order found at 1 s is the slot's."""
    lead = snr.shape[:-1]
    message_gt = torch.arange(cfg.num_gts).repeat_interleave(repeats)
    return optimal_order(snr, all_orders(snr.shape[-1]), message_gt, offload.expand(*lead, -1),
                         cycles.expand(*lead, -1), data.expand(*lead, -1), torch.ones(*lead, 1, dtype=snr.dtype),
                         cfg)


def choice_throughputs(cfg: ScenarioConfig, gain: torch.Tensor, choices: torch.Tensor, cycles: torch.Tensor,
                 data: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """A (kbit/s) and the C10 flag of every choice at every position's gains [P, K]: [P, C] each.

    ``choices`` (offload_k, power_k) is [C, 2K], shared by all positions, or [P, C, 2K]. The SIC order is
    the scenario's, computed once per position. Shared choices are looked up once and broadcast against the
    positions, never expanded.
    """
    k = cfg.num_gts
    fractions_table = torch.tensor(ActionBranches.from_config(cfg).power_fractions, dtype=gain.dtype)
    offload = choices[..., :k] == 1
    fractions = fractions_table[choices[..., k:]]
    weights = priority_weights(cfg)
    repeats = cfg.num_submessages if cfg.access == "rsma" else 1
    g = gain[:, None, :]
    order = None
    if cfg.access != "fdma" and cfg.decoding == "optimal":
        snr = message_snr(g, message_powers(fractions, offload, cfg.p_max_w, cfg.access), repeats, cfg)
        order = best_orders(cfg, snr, offload, cycles, data, repeats)
    elif cfg.access != "fdma":
        order = decoding_order(gain, gain.repeat_interleave(repeats, dim=-1), cfg, weights=weights)[:, None, :]
    rate = uplink_rates(g, offload, fractions, cfg, weights=weights, order=order)
    return throughput_of_rates(cfg, offload, rate, cycles, data)


def throughput_of_rates(cfg: ScenarioConfig, offload: torch.Tensor, rate: torch.Tensor, cycles: torch.Tensor,
                        data: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """The throughput A (kbit/s) and the C10 flag of the GTs' uplink rates [P, C, K] (bit/s)."""
    one = torch.ones(1, dtype=rate.dtype)
    processed = processed_data(offload, rate / cfg.rate_unit, cycles, data, one, cfg.f_uav, cfg.f_gt)
    return cfg.reward_scale * processed.sum(-1), rate_violation(offload, rate, cfg)


def reduced_choice_throughputs(cfg: ScenarioConfig, gain: torch.Tensor, offload: torch.Tensor, power_w: torch.Tensor,
                         cycles: torch.Tensor, data: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """``choice_throughputs`` where ``reducible``: A and C10 [P, C] of choices given as offload flags and total
    transmit powers (W) [C, K], each GT's sub-messages decoded together in ``gt_order``."""
    g = gain[:, None, :]
    if cfg.access == "fdma":
        rate = fdma_rates(g, power_w, cfg)
    else:
        snr = message_snr(g, power_w, 1, cfg)
        if cfg.decoding == "optimal":
            order = best_orders(cfg, snr, offload, cycles, data, 1)
        else:
            order = gt_order(cfg, gain)[:, None, :].expand_as(snr)
        rate = sic_rates(snr, order, cfg.bandwidth_hz)
    return throughput_of_rates(cfg, offload, rate, cycles, data)
