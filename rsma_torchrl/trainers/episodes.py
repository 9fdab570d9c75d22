"""Per-episode metrics accumulated over collector batches of a batched env."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase

from rsma_torchrl.envs.metrics import SUMMED, episode_summary, slot_values


class EpisodeTracker:
    """Sums each env's slot metrics until its episode ends, then reports the episode metrics of
    docs/system_model.md section 7 (``envs.metrics.episode_summary``, the same six as ``episode_metrics``).

    Collector batches are [B, T] (env batch first, then time), with the slot metrics in "next"; sums are
    kept in float64 across batches.
    """

    def __init__(self, num_envs: int) -> None:
        self.sums = {key: torch.zeros(num_envs, dtype=torch.float64) for key in SUMMED}

    def state_dict(self) -> dict[str, torch.Tensor]:
        """The running sums of the episodes in progress (for an exact resume)."""
        return {key: value.clone() for key, value in self.sums.items()}

    def load_state_dict(self, state: dict[str, torch.Tensor]) -> None:
        self.sums = {key: state[key].clone() for key in SUMMED}

    def update(self, batch: TensorDictBase) -> list[tuple[int, dict[str, float]]]:
        """The (env index, metrics) of every episode the batch finished, in time order."""
        nxt = batch["next"]
        steps = slot_values(nxt)
        done = nxt["done"].squeeze(-1)
        progress = nxt["task_progress"]
        finished = []
        for t in range(done.shape[-1]):
            for key in SUMMED:
                self.sums[key] += steps[key][:, t].double()
            for env in done[:, t].nonzero().flatten().tolist():
                summary = episode_summary({key: self.sums[key][env] for key in SUMMED}, progress[env, t])
                finished.append((env, {key: float(value) for key, value in summary.items()}))
                for key in SUMMED:
                    self.sums[key][env] = 0.0
        return finished
