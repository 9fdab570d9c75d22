"""Uplink rates under RSMA, NOMA and FDMA, and the SIC decoding orders of docs/system_model.md section 5.

Received powers are handled as SNRs (g p / (B N0)) so that float32 never meets the
1e-15 W noise floor directly. Every function is batched over arbitrary leading dims.
"""

from __future__ import annotations

from itertools import permutations

import torch

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.physics.computing import processed_data


def message_powers(
    fractions: torch.Tensor, offload: torch.Tensor, p_max_w: float, access: str
) -> torch.Tensor:
    """Transmit power of every message in W: [..., K*I] for rsma, [..., K] (sum over i) otherwise.

    Only offloading GTs transmit: p_{k,i} = a_k * fraction_{k,i} * P_max.
    """
    powers = fractions * (offload[..., None] * p_max_w)
    if access == "rsma":
        return powers.flatten(-2)
    return powers.sum(-1)


def message_snr(gain: torch.Tensor, powers: torch.Tensor, repeats: int, cfg: ScenarioConfig) -> torch.Tensor:
    """g_k p_{k,i} / (B N0) of every message [..., K*I] (``repeats`` = I messages a GT): the gains are scaled
    before they broadcast against the powers, so a [P, 1, K] gain meets [C, K*I] powers in one product."""
    return (gain / cfg.noise_power_w).repeat_interleave(repeats, dim=-1) * powers


def sic_rates(snr: torch.Tensor, order: torch.Tensor, bandwidth: float) -> torch.Tensor:
    """Rate in bit/s of each message decoded in SIC order ``order`` (decoding position -> message).

    R_j = B log2(1 + snr_j / (1 + sum of snr of the messages decoded after j)): the uplink
    SIC rate (rsma_rate equation); the sum over j equals B log2(1 + sum snr) for any order.
    """
    ordered = snr.gather(-1, order)
    later = (ordered.sum(-1, keepdim=True) - ordered.cumsum(-1)).clamp_min(0)
    ordered_rates = bandwidth * torch.log2(1 + ordered / (1 + later))
    return torch.empty_like(ordered_rates).scatter_(-1, order, ordered_rates)


def fdma_rates(gain: torch.Tensor, power: torch.Tensor, cfg: ScenarioConfig) -> torch.Tensor:
    """R_k = (B/K) log2(1 + g_k p_k / ((B/K) N0)): each GT owns B/K and sees no interference."""
    share = cfg.bandwidth_hz / cfg.num_gts
    snr = gain * power / (cfg.noise_power_w / cfg.num_gts)
    return share * torch.log2(1 + snr)


def priority_weights(cfg: ScenarioConfig, device: torch.device | str | None = None) -> torch.Tensor:
    """1 + 1/rho_i per sub-message, rho_i = 2^(mu_i R_min) - 1 (inf where R_min = 0); mu = 1 for noma."""
    split = cfg.split_ratios if cfg.access == "rsma" else (1.0,)
    rho = torch.tensor([2 ** (mu * cfg.r_min) - 1 for mu in split], device=device)
    return 1 + 1 / rho


def priority_order(gain: torch.Tensor, weights: torch.Tensor) -> torch.Tensor:
    """Proposition 1: sort sub-messages by upsilon_{k,i} = g_k (1 + 1/rho_{k,i}) descending.

    ``weights`` = 1 + 1/rho_i from ``priority_weights``. Stable sort, so ties go by GT index,
    then sub-message index. ``gain`` is [..., K]; the result indexes the K*I flattened messages.
    """
    upsilon = gain[..., None] * weights
    return torch.sort(upsilon.flatten(-2), dim=-1, descending=True, stable=True).indices


def gain_order(message_gain: torch.Tensor) -> torch.Tensor:
    """Descending channel gain of each message's GT; ties by message index."""
    return torch.sort(message_gain, dim=-1, descending=True, stable=True).indices


def random_order(shape: torch.Size, generator: torch.Generator | None, device: torch.device) -> torch.Tensor:
    """A fresh uniform permutation of the last dim for every leading index (GDRS-Random)."""
    return torch.rand(shape, generator=generator, device=device).argsort(dim=-1)


def optimal_order(
    snr: torch.Tensor,
    permutations: torch.Tensor,
    message_gt: torch.Tensor,
    offload: torch.Tensor,
    task_cycles: torch.Tensor,
    task_data: torch.Tensor,
    duration: torch.Tensor,
    cfg: ScenarioConfig,
    chunk_elements: int = 1 << 22,
) -> torch.Tensor:
    """Exhaustive search over all SIC orders for the one maximising the slot's processed data.

    ``permutations`` is [P, M] (every order), ``message_gt`` [M] the GT of each message.
    Leading dims are flattened and handled in chunks of at most ``chunk_elements`` rates.
    Ties keep the first order in ``permutations``.
    """
    lead = snr.shape[:-1]
    num_perm, num_msg = permutations.shape
    k = offload.shape[-1]
    flat = (snr.reshape(-1, num_msg), offload.reshape(-1, k), task_cycles.reshape(-1, k),
            task_data.reshape(-1, k), duration.reshape(-1, 1))
    gt_onehot = torch.nn.functional.one_hot(message_gt, k).to(snr.dtype)
    chunk = max(1, chunk_elements // (num_perm * num_msg))
    best = []
    for start in range(0, flat[0].shape[0], chunk):
        s, a, c, d, t = (x[start:start + chunk] for x in flat)
        orders = permutations.expand(s.shape[0], num_perm, num_msg)
        rates = sic_rates(s[:, None, :].expand_as(orders), orders, cfg.bandwidth_hz)
        gt_rates = rates @ gt_onehot
        processed = processed_data(a[:, None], gt_rates / cfg.rate_unit, c[:, None], d[:, None],
                                   t[:, None], cfg.f_uav, cfg.f_gt)
        best.append(permutations[processed.sum(-1).argmax(-1)])
    return torch.cat(best).reshape(*lead, num_msg)


def decoding_order(
    gain: torch.Tensor,
    snr: torch.Tensor,
    cfg: ScenarioConfig,
    generator: torch.Generator | None = None,
    permutations: torch.Tensor | None = None,
    optimal_inputs: tuple[torch.Tensor, ...] | None = None,
    weights: torch.Tensor | None = None,
) -> torch.Tensor:
    """The SIC order of the scenario's decoding policy for every env: [..., M].

    For noma each GT sends one message with the whole rate (mu = 1), so ``priority`` and
    ``gain`` both decode by descending g_k, as docs/system_model.md section 5 prescribes for NOMA.
    """
    repeats = cfg.num_submessages if cfg.access == "rsma" else 1
    if cfg.decoding == "priority":
        return priority_order(gain, priority_weights(cfg, gain.device) if weights is None else weights)
    if cfg.decoding == "gain":
        return gain_order(gain.repeat_interleave(repeats, dim=-1))
    if cfg.decoding == "random":
        return random_order(snr.shape, generator, snr.device)
    if permutations is None or optimal_inputs is None:
        raise ValueError("decoding='optimal' needs the permutation table and the computing inputs")
    message_gt = torch.arange(cfg.num_gts, device=snr.device).repeat_interleave(repeats)
    return optimal_order(snr, permutations, message_gt, *optimal_inputs, cfg)


def uplink_rates(
    gain: torch.Tensor,
    offload: torch.Tensor,
    fractions: torch.Tensor,
    cfg: ScenarioConfig,
    generator: torch.Generator | None = None,
    permutations: torch.Tensor | None = None,
    optimal_inputs: tuple[torch.Tensor, ...] | None = None,
    weights: torch.Tensor | None = None,
    order: torch.Tensor | None = None,
) -> torch.Tensor:
    """R_k = sum_i R_{k,i} in bit/s for every GT under the scenario's access scheme: [..., K].

    ``gain`` [..., K], ``offload`` bool [..., K], ``fractions`` [..., K, I] of P_max.
    ``optimal_inputs`` = (offload, task_cycles, task_data, duration) for decoding='optimal';
    ``weights`` the cached ``priority_weights`` (computed from ``cfg`` when None); ``order`` the SIC order
    [..., M] when the caller has it (the priority and gain orders depend on the gains only: the DP sorts once
    per position, not once per choice).
    """
    powers = message_powers(fractions, offload, cfg.p_max_w, cfg.access)
    if cfg.access == "fdma":
        return fdma_rates(gain, powers, cfg)
    repeats = cfg.num_submessages if cfg.access == "rsma" else 1
    snr = message_snr(gain, powers, repeats, cfg)
    if order is None:
        order = decoding_order(gain, snr, cfg, generator, permutations, optimal_inputs, weights)
    rates = sic_rates(snr, order.expand_as(snr), cfg.bandwidth_hz)
    return sum_submessages(rates, repeats)


def sum_submessages(rates: torch.Tensor, repeats: int) -> torch.Tensor:
    """R_k = sum_i R_{k,i} of the flattened [..., K*I] message rates, by I strided adds: the same sums as a
    reduction over a trailing dim of I, at 3x its speed."""
    total = rates[..., 0::repeats]
    for i in range(1, repeats):
        total = total + rates[..., i::repeats]
    return total


def all_orders(num_messages: int, device: torch.device | None = None) -> torch.Tensor:
    """Every permutation of ``num_messages`` messages, [M!, M], in lexicographic order."""
    return torch.tensor(list(permutations(range(num_messages))), dtype=torch.long, device=device)
