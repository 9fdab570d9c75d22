"""The factorised discrete action of SPEC section 3 and its one-hot encoding."""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product

import torch

from rsma_torchrl.envs.config import ScenarioConfig

MOVES = ("N", "S", "E", "W", "I")
CLIMBS = ("U", "D", "I")
MOVE_DELTA = ((0, 1), (0, -1), (1, 0), (-1, 0), (0, 0))
CLIMB_DELTA = (1, -1, 0)


def power_tuples(levels: tuple[float, ...], num_submessages: int) -> tuple[tuple[float, ...], ...]:
    """All I-tuples of power fractions whose sum is <= 1, in lexicographic order."""
    return tuple(t for t in product(levels, repeat=num_submessages) if sum(t) <= 1 + 1e-9)


@dataclass(frozen=True)
class ActionLayout:
    """Branch sizes (nvec) and names of the action: move, altitude, duration, offload_k, power_k."""

    nvec: tuple[int, ...]
    names: tuple[str, ...]
    power_fractions: tuple[tuple[float, ...], ...]

    @classmethod
    def from_config(cls, cfg: ScenarioConfig) -> ActionLayout:
        powers = power_tuples(cfg.power_levels, cfg.num_submessages)
        k = cfg.num_gts
        nvec = (len(MOVES), len(CLIMBS), cfg.n_duration) + (2,) * k + (len(powers),) * k
        names = ("move", "altitude", "duration") + tuple(f"offload_{i}" for i in range(k)) + tuple(
            f"power_{i}" for i in range(k)
        )
        return cls(nvec=nvec, names=names, power_fractions=powers)

    @property
    def num_branches(self) -> int:
        return len(self.nvec)

    @property
    def onehot_size(self) -> int:
        return sum(self.nvec)

    def decoder(self, device: torch.device | str | None = None) -> torch.Tensor:
        """[sum(nvec), 2 * branches] matrix: one-hot @ decoder = (ones per branch, index per branch)."""
        rows = []
        for branch, n in enumerate(self.nvec):
            for option in range(n):
                row = [0.0] * (2 * self.num_branches)
                row[branch] = 1.0
                row[self.num_branches + branch] = float(option)
                rows.append(row)
        return torch.tensor(rows, device=device)

    def encode(self, index: torch.Tensor) -> torch.Tensor:
        """Index actions [..., branches] -> concatenated one-hots [..., sum(nvec)] (bool)."""
        parts = [torch.nn.functional.one_hot(index[..., b], n) for b, n in enumerate(self.nvec)]
        return torch.cat(parts, dim=-1).bool()

    def decode(self, onehot: torch.Tensor, decoder: torch.Tensor) -> torch.Tensor:
        """Concatenated one-hots [..., sum(nvec)] -> index actions [..., branches] (int64).

        Raises ValueError on a wrong last dim or a branch without exactly one option set.
        """
        if onehot.shape[-1] != self.onehot_size:
            raise ValueError(
                f"action has last dim {onehot.shape[-1]}, expected sum(nvec)={self.onehot_size} "
                f"(nvec={list(self.nvec)}, branches {list(self.names)})"
            )
        out = onehot.to(decoder.dtype) @ decoder
        counts = out[..., : self.num_branches]
        if not bool((counts == 1).all()):
            bad = (counts != 1).nonzero()[0]
            raise ValueError(
                f"action must be one-hot in every branch: branch '{self.names[int(bad[-1])]}' "
                f"has {int(counts[tuple(bad)])} options set at batch index {tuple(bad[:-1].tolist())}"
            )
        return out[..., self.num_branches:].round().long()

    def check_index(self, index: torch.Tensor) -> None:
        """Raise ValueError if an index action has the wrong shape or an option out of range."""
        if index.shape[-1] != self.num_branches:
            raise ValueError(f"index action has last dim {index.shape[-1]}, expected {self.num_branches} "
                             f"branches {list(self.names)}")
        high = torch.tensor(self.nvec, device=index.device)
        if not bool(((index >= 0) & (index < high)).all()):
            raise ValueError(f"index action out of range: each branch b must be in [0, nvec[b]) "
                             f"with nvec={list(self.nvec)}")
