"""A critic of the joint action: per-option values plus a value for every pair of options of two branches.

Q(s, a) = sum_b u_{a_b}(s) + sum_{(b, c) in pairs} W_bc(s)[a_b, a_c]: the network outputs u (one value per
one-hot entry, n = sum(nvec) of them) and, for each pair of branches (b, c) it interacts, the n_b x n_c table
W_bc, [..., n + sum n_b n_c] in all. Without pairs it is the per-branch sum that torchrl's DiscreteSACLoss
reads. With them the value of a move can depend on the duration, the offloading and the powers chosen with
it. Q stays linear in the network's outputs, as the sum is (a product of two outputs, a factorisation
machine, diverged in training: RESULTS.md), and under a factorised policy its expectation is exact and in
closed form, sum_j p_j u_j + sum_(b,c) p_b^T W_bc p_c, since the branches are independent.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cached_property

import torch

# which pairs of branches the critic interacts: none (the paper's per-branch sum), those with a flight branch
# (move, altitude, duration: the first three) or every pair
CRITIC_PAIRS = ("none", "flight", "all")
FLIGHT_BRANCHES = 3


@dataclass(frozen=True)
class PairwiseLayout:
    """Where each pair's table lies in the critic's outputs, for branches of sizes ``nvec``."""

    nvec: tuple[int, ...]
    pairs: str = "all"

    def __post_init__(self) -> None:
        if self.pairs not in CRITIC_PAIRS:
            raise ValueError(f"critic pairs {self.pairs!r} is invalid: must be one of {CRITIC_PAIRS}")

    @property
    def options(self) -> int:
        return sum(self.nvec)

    @cached_property
    def branch_pairs(self) -> tuple[tuple[int, int], ...]:
        """The interacting pairs (b, c), b < c."""
        count = len(self.nvec)
        if self.pairs == "none":
            return ()
        return tuple((b, c) for b in range(count) for c in range(b + 1, count)
                     if self.pairs == "all" or b < FLIGHT_BRANCHES)

    @cached_property
    def entry_pairs(self) -> tuple[torch.Tensor, torch.Tensor]:
        """The one-hot entries (j, k) [m] of every table cell, in output order (row-major per pair)."""
        starts = [sum(self.nvec[:b]) for b in range(len(self.nvec))]
        rows, cols = [], []
        for b, c in self.branch_pairs:
            j, k = torch.meshgrid(torch.arange(self.nvec[b]), torch.arange(self.nvec[c]), indexing="ij")
            rows.append(starts[b] + j.flatten())
            cols.append(starts[c] + k.flatten())
        if not rows:
            return torch.zeros(0, dtype=torch.long), torch.zeros(0, dtype=torch.long)
        return torch.cat(rows), torch.cat(cols)

    @property
    def outputs(self) -> int:
        """The critic's outputs: n option values and the cells of every pair's table."""
        return self.options + len(self.entry_pairs[0])

    def split(self, values: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """The critic's outputs [..., outputs] -> the option values [..., n] and the table cells [..., m]."""
        if values.shape[-1] != self.outputs:
            raise ValueError(f"critic outputs have last dim {values.shape[-1]}, expected {self.outputs} "
                             f"({self.options} option values and the tables of critic pairs {self.pairs!r})")
        return values[..., :self.options], values[..., self.options:]

    def joint_value(self, values: torch.Tensor, weights: torch.Tensor) -> torch.Tensor:
        """Q [...] under per-branch distributions ``weights`` [..., n]: a one-hot action gives Q(s, a), a
        factorised policy's probabilities the exact expectation E_pi Q(s, a)."""
        options, cells = self.split(values)
        weights = weights.to(options.dtype)
        value = (weights * options).sum(-1)
        if cells.shape[-1] == 0:
            return value
        j, k = (index.to(values.device) for index in self.entry_pairs)
        return value + (cells * weights[..., j] * weights[..., k]).sum(-1)

    def conditional_option_values(self, values: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """[..., n]: entry j of branch b is Q(s, a with branch b set to option j) minus the terms without
        branch b, so its argmax over branch b is the critic's best option there with the other branches at
        ``action`` (one-hot). Without pairs it is u, whatever the action."""
        options, cells = self.split(values)
        if cells.shape[-1] == 0:
            return options
        action = action.to(options.dtype).expand(*options.shape[:-1], self.options)
        j, k = (index.to(values.device) for index in self.entry_pairs)
        out = options.clone()
        out.index_add_(-1, j, cells * action[..., k])
        return out.index_add_(-1, k, cells * action[..., j])


def critic_outputs(nvec: Sequence[int], pairs: str) -> int:
    """How many outputs a critic of critic pairs ``pairs`` has for branches of sizes ``nvec``."""
    return PairwiseLayout(tuple(nvec), pairs).outputs
