"""A critic of the joint action: per-option values plus pairwise interactions between the branches' options.

Q(s, a) = sum_b u_{a_b}(s) + sum_{b < c} <e_{a_b}(s), e_{a_c}(s)>, a factorisation machine over the one-hot
action: every one-hot entry j has a value u_j and an embedding e_j in R^r, all output by one network as
[..., n (1 + r)] for the n = sum(nvec) entries. Rank r = 0 is the per-branch sum that torchrl's
DiscreteSACLoss reads. The interactions let the value of a move depend on the duration, the offloading and
the powers chosen with it, which a sum of per-branch values cannot. Under a factorised policy the branches
are independent, so the expectation of Q is exact and in closed form, as the sum's is.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch


def split_option_values(values: torch.Tensor, n: int) -> tuple[torch.Tensor, torch.Tensor]:
    """The critic's outputs [..., n (1 + r)] -> the option values u [..., n] and embeddings e [..., n, r]."""
    if values.shape[-1] % n:
        raise ValueError(f"critic outputs have last dim {values.shape[-1]}, expected a multiple of the {n} "
                         "one-hot entries (n (1 + rank))")
    return values[..., :n], values[..., n:].unflatten(-1, (n, values.shape[-1] // n - 1))


def _branch_of_entry(nvec: Sequence[int], device: torch.device) -> torch.Tensor:
    """[n]: the branch of every one-hot entry."""
    return torch.repeat_interleave(torch.arange(len(nvec), device=device), torch.as_tensor(list(nvec), device=device))


def _branch_sums(weighted: torch.Tensor, nvec: Sequence[int]) -> torch.Tensor:
    """[..., n, r] -> [..., branches, r]: the sum over each branch's entries (one matmul with the 0/1 matrix of
    entry-in-branch)."""
    branch = _branch_of_entry(nvec, weighted.device)
    members = (branch == torch.arange(len(nvec), device=weighted.device)[:, None]).to(weighted.dtype)
    return members @ weighted


def joint_value(values: torch.Tensor, weights: torch.Tensor, nvec: Sequence[int]) -> torch.Tensor:
    """Q [...] under per-branch distributions ``weights`` [..., n]: a one-hot action gives Q(s, a), a factorised
    policy's probabilities the exact expectation E_pi Q(s, a).

    sum_j w_j u_j + (|sum_b m_b|^2 - sum_b |m_b|^2) / 2 with m_b = sum_{j in b} w_j e_j: the pairs of distinct
    branches, each independent of the other, so E <e_{a_b}, e_{a_c}> = <m_b, m_c>.
    """
    options, embeddings = split_option_values(values, sum(nvec))
    weights = weights.to(options.dtype)
    unary = (weights * options).sum(-1)
    if embeddings.shape[-1] == 0:
        return unary
    means = _branch_sums(weights.unsqueeze(-1) * embeddings, nvec)
    return unary + 0.5 * (means.sum(-2).pow(2).sum(-1) - means.pow(2).sum((-2, -1)))


def conditional_option_values(values: torch.Tensor, action: torch.Tensor, nvec: Sequence[int]) -> torch.Tensor:
    """[..., n]: entry j of branch b is Q(s, a with branch b set to option j) up to a constant of (s, a, b), so its
    argmax over branch b is the critic's best option there with the other branches at ``action`` (one-hot).

    u_j + <e_j, sum_{c != b} e_{a_c}>; rank 0 gives u, whatever the action.
    """
    options, embeddings = split_option_values(values, sum(nvec))
    if embeddings.shape[-1] == 0:
        return options
    chosen = _branch_sums(action.to(options.dtype).unsqueeze(-1) * embeddings, nvec)
    others = chosen.sum(-2, keepdim=True) - chosen
    return options + (embeddings * others[..., _branch_of_entry(nvec, values.device), :]).sum(-1)
