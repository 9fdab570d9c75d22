"""Per-episode metrics of docs/system_model.md section 7 from a rollout tensordict of shape [B, N]."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase


def episode_metrics(rollout: TensorDictBase) -> dict[str, torch.Tensor]:
    """Return, eta (kbit/J, ratio of sums), energy (J), processed (kbit), C2 satisfied and
    violation count of every env's episode; ``rollout`` is [B, N] with the slot metrics in "next"."""
    nxt = rollout["next"]
    energy = nxt["energy"].squeeze(-1).sum(-1)
    processed = nxt["processed"].sum((-1, -2))
    progress = nxt["task_progress"][..., -1, :]
    return {
        "return": nxt["reward"].squeeze(-1).sum(-1),
        "eta": processed / energy,
        "energy": energy,
        "processed": processed,
        "c2_satisfied": (progress >= 1).all(-1),
        "violations": nxt["violation"].squeeze(-1).sum(-1),
    }


def summarize(metrics: dict[str, torch.Tensor]) -> dict[str, float]:
    """Mean over envs of each episode metric, as plain floats."""
    return {key: float(value.float().mean()) for key, value in metrics.items()}
