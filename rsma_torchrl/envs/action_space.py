"""The factorised discrete action of docs/system_model.md section 3 and its one-hot encoding."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from itertools import product

import numpy as np
import torch

from rsma_torchrl.envs.config import ScenarioConfig

MOVES = ("N", "S", "E", "W", "I")
CLIMBS = ("U", "D", "I")
MOVE_DELTA = ((0, 1), (0, -1), (1, 0), (-1, 0), (0, 0))
CLIMB_DELTA = (1, -1, 0)
MOVE = {name: option for option, name in enumerate(MOVES)}      # MOVE["I"]: the option that stays
CLIMB = {name: option for option, name in enumerate(CLIMBS)}
MOVE_BRANCH, ALTITUDE_BRANCH, DURATION_BRANCH = 0, 1, 2
# decode by one matrix product while sum(nvec) x branches is at most this (K <= 6 GTs), else by runs of branches
DECODER_MATRIX_LIMIT = 2048


def offload_branches(num_gts: int) -> slice:
    """Where the K offload branches stand in an index action [..., branches]."""
    return slice(DURATION_BRANCH + 1, DURATION_BRANCH + 1 + num_gts)


def power_branches(num_gts: int) -> slice:
    """Where the K power branches stand in an index action [..., branches]."""
    return slice(DURATION_BRANCH + 1 + num_gts, DURATION_BRANCH + 1 + 2 * num_gts)


def power_tuples(levels: tuple[float, ...], num_submessages: int) -> tuple[tuple[float, ...], ...]:
    """All I-tuples of power fractions whose sum is <= 1, in lexicographic order."""
    return tuple(t for t in product(levels, repeat=num_submessages) if sum(t) <= 1 + 1e-9)


@dataclass(frozen=True)
class ActionBranches:
    """Branch sizes (nvec) and names of the action: move, altitude, duration, offload_k, power_k."""

    nvec: tuple[int, ...]
    names: tuple[str, ...]
    power_fractions: tuple[tuple[float, ...], ...]

    @classmethod
    def from_config(cls, cfg: ScenarioConfig) -> ActionBranches:
        powers = power_tuples(cfg.power_levels, cfg.num_submessages)
        k = cfg.num_gts
        nvec = (len(MOVES), len(CLIMBS), cfg.n_duration) + (2,) * k + (len(powers),) * k
        names = ("move", "altitude", "duration") + tuple(f"offload_{i}" for i in range(k)) + tuple(
            f"power_{i}" for i in range(k)
        )
        return cls(nvec=nvec, names=names, power_fractions=powers)

    @property
    def full_power(self) -> int:
        """The first power option whose fractions sum to 1 (e.g. (1/4, 3/4)): every sub-message budget spent."""
        return next(i for i, p in enumerate(self.power_fractions) if abs(sum(p) - 1) < 1e-9)

    @property
    def num_branches(self) -> int:
        return len(self.nvec)

    @property
    def onehot_size(self) -> int:
        return sum(self.nvec)

    @property
    def branch_groups(self) -> tuple[tuple[int, int, int], ...]:
        """Runs of consecutive branches of equal size as (first one-hot column, options, branches).

        Decoding one run is one reshape, so a step costs O(sum(nvec)) for any K: the offload and
        power branches form two runs of K branches each.
        """
        groups, column, b = [], 0, 0
        while b < self.num_branches:
            n, count = self.nvec[b], 1
            while b + count < self.num_branches and self.nvec[b + count] == n:
                count += 1
            groups.append((column, n, count))
            column, b = column + n * count, b + count
        return tuple(groups)

    def encode(self, index: torch.Tensor) -> torch.Tensor:
        """Index actions [..., branches] -> concatenated one-hots [..., sum(nvec)] (bool), as torchrl's
        ``MultiCategorical.to_one_hot`` (tested), without building a spec per call."""
        parts = [torch.nn.functional.one_hot(index[..., b], n) for b, n in enumerate(self.nvec)]
        return torch.cat(parts, dim=-1).bool()

    def decode(self, onehot: torch.Tensor) -> torch.Tensor:
        """Concatenated one-hots [..., sum(nvec)] -> index actions [..., branches] (int64).

        The same result as torchrl's ``MultiOneHot.to_categorical`` on valid actions (tested), which takes
        the per-branch argmax of anything, so an action of 0.5 / 0.5 or NaN would pass it silently.

        Raises ValueError unless the last dim is sum(nvec), every entry is exactly 0 or 1 (bool or a
        number; NaN, inf and 0.999999 are refused) and every branch has exactly one option set.
        """
        if onehot.dim() == 0 or onehot.shape[-1] != self.onehot_size:
            shape = tuple(onehot.shape)
            raise ValueError(
                f"action has shape {shape}, expected last dim sum(nvec)={self.onehot_size} "
                f"(nvec={list(self.nvec)}, branches {list(self.names)})"
            )
        if onehot.dtype != torch.bool:
            binary = (onehot == 0) | (onehot == 1)
            if not bool(binary.all()):
                bad = (~binary).nonzero()[0].tolist()
                raise ValueError(
                    f"action must be one-hot with entries exactly 0 or 1 (bool or numbers) in every branch; "
                    f"found {onehot[tuple(bad)].item()!r} at index {tuple(bad)} (branch '{self._branch_of(bad[-1])}')"
                )
        flat = onehot.reshape(-1, self.onehot_size)
        if self.onehot_size * self.num_branches <= DECODER_MATRIX_LIMIT:
            bits = flat.view(torch.uint8) if flat.dtype == torch.bool else flat  # uint8 -> float is the fast cast
            coded = (bits.to(torch.float32) @ _decoder(self.nvec, flat.device))[:, :self.num_branches].contiguous()
            base = max(self.nvec)
            counts = torch.div(coded, base, rounding_mode="floor")
            index = coded - counts * base
        else:
            index, counts = self._decode_by_groups(flat)
        ones = counts == 1
        if not bool(ones.all()):
            row, branch = (int(i) for i in (~ones).nonzero()[0])
            start = sum(self.nvec[:branch])
            options = int(flat[row, start:start + self.nvec[branch]].sum())
            raise ValueError(
                f"action must be one-hot in every branch: branch '{self.names[branch]}' has {options} options set "
                f"at batch index {tuple(int(i) for i in torch.unravel_index(torch.tensor(row), onehot.shape[:-1]))}"
            )
        return index.to(torch.int64).reshape(*onehot.shape[:-1], self.num_branches)

    def _decode_by_groups(self, flat: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """Each branch's option index and number of options set [N, branches] by one reshape per run of
        equal-size branches: O(sum(nvec)) per row, for many GTs where the decoder matrix grows as K^2."""
        index, counts = [], []
        for column, n, count in self.branch_groups:
            block = flat[:, column:column + n * count].unflatten(-1, (count, n))
            counts.append(block.sum(-1, dtype=torch.int64))
            index.append(block.to(torch.uint8).argmax(-1))
        return torch.cat(index, dim=-1), torch.cat(counts, dim=-1)

    def _branch_of(self, column: int) -> str:
        edges = torch.tensor(self.nvec).cumsum(0)
        return self.names[int((edges <= column).sum())]

    def multidiscrete_index(self, actions, batch_shape: tuple[int, ...] = ()) -> torch.Tensor:
        """Integer actions of shape (*batch_shape, branches) (numpy, lists or scalars; integral floats accepted)
        as int64; ValueError saying what a MultiDiscrete(nvec) action is, for the gymnasium fronts."""
        expected_shape = (*batch_shape, self.num_branches)
        expected = (f"a MultiDiscrete action of shape {expected_shape}: integers, branch b in [0, nvec[b]) with "
                    f"nvec={list(self.nvec)}")
        array = np.asarray(actions)
        if array.shape != expected_shape:
            raise ValueError(f"action has shape {array.shape}, expected {expected_shape}: {expected}")
        if array.dtype.kind == "b":
            raise ValueError(f"action {array.tolist()} is boolean: expected {expected}")
        if array.dtype.kind not in "iu" and not (
                array.dtype.kind == "f" and np.isfinite(array).all() and (array == np.round(array)).all()):
            raise ValueError(f"action {array.tolist()} is not integer-valued: expected {expected}")
        index = torch.as_tensor(array.astype(np.int64))
        self.check_index(index)
        return index

    def check_index(self, index: torch.Tensor) -> None:
        """Raise ValueError if an index action has the wrong shape or an option out of range."""
        if index.shape[-1] != self.num_branches:
            raise ValueError(f"index action has last dim {index.shape[-1]}, expected {self.num_branches} "
                             f"branches {list(self.names)}")
        high = torch.tensor(self.nvec, device=index.device)
        if not bool(((index >= 0) & (index < high)).all()):
            raise ValueError(f"index action out of range: each branch b must be in [0, nvec[b]) "
                             f"with nvec={list(self.nvec)}")


DECODER_COLUMNS = 16  # the decoder matrix's columns are padded to a multiple of this: sgemm runs 3x faster at 16
# output columns than at 9 (K = 3) at large batches (docs/benchmarks.md)


@lru_cache(maxsize=64)
def _decoder(nvec: tuple[int, ...], device: torch.device) -> torch.Tensor:
    """[sum(nvec), branches padded with zero columns]: one-hots times it give, per branch, count * max(nvec) + the
    sum of the set options' indices (exact in float32: sums of a few small integers), so a branch is valid iff that
    lies in [max(nvec), 2 max(nvec)) and its option is the remainder: decoding is one matrix product."""
    matrix = torch.zeros(sum(nvec), -(-len(nvec) // DECODER_COLUMNS) * DECODER_COLUMNS)
    column = 0
    for b, n in enumerate(nvec):
        matrix[column:column + n, b] = torch.arange(n, dtype=torch.float32) + max(nvec)
        column += n
    return matrix.to(device)
