"""Per-episode metrics accumulated over collector batches of a batched env."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase


class EpisodeTracker:
    """Sums each env's slot metrics until its episode ends, then reports the episode metrics of
    docs/system_model.md section 7.

    Collector batches are [B, T] (env batch first, then time), with the slot metrics in "next".
    """

    KEYS = ("return", "energy", "processed", "violations")

    def __init__(self, num_envs: int) -> None:
        self.sums = {key: torch.zeros(num_envs, dtype=torch.float64) for key in self.KEYS}

    def state_dict(self) -> dict[str, torch.Tensor]:
        """The running sums of the episodes in progress (for an exact resume)."""
        return {key: value.clone() for key, value in self.sums.items()}

    def load_state_dict(self, state: dict[str, torch.Tensor]) -> None:
        self.sums = {key: state[key].clone() for key in self.KEYS}

    def update(self, batch: TensorDictBase) -> list[dict[str, float]]:
        nxt = batch["next"]
        steps = {
            "return": nxt["reward"].squeeze(-1),
            "energy": nxt["energy"].squeeze(-1),
            "processed": nxt["processed"].sum(-1),
            "violations": nxt["violation"].squeeze(-1).to(torch.float64),
        }
        done = nxt["done"].squeeze(-1)
        progress = nxt["task_progress"]
        finished = []
        for t in range(done.shape[-1]):
            for key in self.KEYS:
                self.sums[key] += steps[key][:, t].double()
            for env in done[:, t].nonzero().flatten().tolist():
                ep = {key: float(self.sums[key][env]) for key in self.KEYS}
                ep["eta"] = ep["processed"] / ep["energy"]
                ep["c2_satisfied"] = float((progress[env, t] >= 1).all())
                finished.append(ep)
                for key in self.KEYS:
                    self.sums[key][env] = 0.0
        return finished
