"""Per-episode metrics of docs/system_model.md section 7 from a rollout tensordict of shape [B, N]."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase

SUMMED = ("return", "energy", "processed", "violations")


def slot_values(nxt: TensorDictBase) -> dict[str, torch.Tensor]:
    """The per-slot quantities an episode sums, from the "next" tensordict [..., 1 / K] -> [...]."""
    return {
        "return": nxt["reward"].squeeze(-1),
        "energy": nxt["energy"].squeeze(-1),
        "processed": nxt["processed"].sum(-1),
        "violations": nxt["violation"].squeeze(-1),
    }


def episode_summary(totals: dict[str, torch.Tensor], final_progress: torch.Tensor) -> dict[str, torch.Tensor]:
    """The six episode metrics from the episode's sums of ``slot_values`` and its final task progress [..., K]:
    return, eta (kbit/J, ratio of sums), energy (J), processed (kbit), C2 satisfied, violation count."""
    return {
        "return": totals["return"],
        "eta": totals["processed"] / totals["energy"],
        "energy": totals["energy"],
        "processed": totals["processed"],
        "c2_satisfied": (final_progress >= 1).all(-1),
        "violations": totals["violations"],
    }


def episode_metrics(rollout: TensorDictBase) -> dict[str, torch.Tensor]:
    """``episode_summary`` of every env's episode in a rollout [B, N] (slot metrics in "next")."""
    nxt = rollout["next"]
    totals = {key: value.sum(-1) for key, value in slot_values(nxt).items()}
    totals["processed"] = nxt["processed"].sum((-1, -2))  # one reduction over slots and GTs, as always summed
    return episode_summary(totals, nxt["task_progress"][..., -1, :])


def summarize(metrics: dict[str, torch.Tensor]) -> dict[str, float]:
    """Mean over envs of each episode metric, as plain floats."""
    return {key: float(value.float().mean()) for key, value in metrics.items()}
