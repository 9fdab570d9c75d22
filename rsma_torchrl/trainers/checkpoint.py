"""Checkpoints: safe to load (tensors and plain types only), atomic, and complete enough for an exact resume.

A checkpoint holds the loss (weights, targets, temperature), the optimisers, the exploration state, the
replay rows written so far, the counters and loop state, the config, every RNG state, the env's runtime
state and the collector's carrier. ``read_checkpoint`` loads it with ``torch.load(weights_only=True)``,
so a crafted file cannot run code.
"""

from __future__ import annotations

import os
import random
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.collectors import Collector
from torchrl.data import ReplayBuffer

CHECKPOINT_FORMAT = 3
REQUIRED_KEYS = ("format", "agent", "agent_state", "counters", "config", "rng")
# Config fields a resumed run may change: how long it trains and how it evaluates, logs and checkpoints.
RESUMABLE_FIELDS = ("episodes", "eval", "logger", "checkpoint", "resume", "exp_name")
# Config fields added after checkpoints of this format were first written, each with the value that does
# what runs did before it existed: a checkpoint without the field resumes as if it held that value.
ADDED_FIELDS = {"actor.learn_logit_scale": True, "actor.eps_tanh": True, "actor.loss_noise": "fixed",
                "actor.saturation_penalty": 0.0, "actor.ema_decay": 0.0, "env_seed": None,
                "loss.critic_pairs": "none", "loss.critic_combine": "min"}


class CheckpointError(ValueError):
    """A checkpoint file that cannot be read, or one that does not fit the run resuming from it."""


def save_checkpoint(path: str | Path, state: dict[str, Any]) -> None:
    """Write ``state`` to ``path`` atomically: a temporary file, flushed and fsynced, then renamed."""
    path = Path(path)
    tmp = path.with_name(path.name + ".tmp")
    with open(tmp, "wb") as f:
        torch.save({"format": CHECKPOINT_FORMAT, **state}, f)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    directory = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(directory)
    finally:
        os.close(directory)


def read_checkpoint(path: str | Path) -> dict[str, Any]:
    """Load a checkpoint with ``weights_only=True``; a missing, garbage, truncated or foreign file raises
    CheckpointError naming the path."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"checkpoint {str(path)!r} is invalid: no checkpoint file there")
    try:
        state = torch.load(path, weights_only=True, map_location="cpu")
    except Exception as err:  # the unpickler of a corrupt or truncated file can raise almost anything
        raise CheckpointError(
            f"checkpoint {str(path)!r} is not a readable rsma-torchrl checkpoint (corrupt, truncated, or holding "
            f"objects other than tensors and plain types): {str(err).splitlines()[0] if str(err) else err!r}"
        ) from None
    if not isinstance(state, dict) or any(key not in state for key in REQUIRED_KEYS):
        raise CheckpointError(f"checkpoint {str(path)!r} is not an rsma-torchrl checkpoint: it lacks "
                              f"{[k for k in REQUIRED_KEYS if not isinstance(state, dict) or k not in state]}")
    if state["format"] != CHECKPOINT_FORMAT:
        raise CheckpointError(f"checkpoint {str(path)!r} has format {state['format']!r}; this version reads "
                              f"format {CHECKPOINT_FORMAT}")
    return state


def _flatten(tree: Any, prefix: str = "") -> dict[str, Any]:
    if not isinstance(tree, dict):
        return {prefix: tree}
    out: dict[str, Any] = {}
    for key, value in tree.items():
        out.update(_flatten(value, f"{prefix}.{key}" if prefix else str(key)))
    return out


def check_resume_config(saved: dict[str, Any], current: dict[str, Any], saved_episodes: int) -> None:
    """Refuse a resume whose scenario or agent differs from the checkpoint's (every differing field named with
    both values), or whose episode budget is below the checkpoint's; a budget equal to it only finishes the run
    (writes its results, as for a process stopped between its last checkpoint and eval.json). Only
    RESUMABLE_FIELDS may change; a field of ADDED_FIELDS that the checkpoint lacks counts as its value there."""
    old, new = _flatten(saved), _flatten(current)
    old.update({key: value for key, value in ADDED_FIELDS.items() if key in new and key not in old})
    changed = sorted(
        key for key in set(old) | set(new)
        if key.split(".")[0] not in RESUMABLE_FIELDS and old.get(key, "<absent>") != new.get(key, "<absent>")
    )
    if changed:
        details = "; ".join(f"{key}: checkpoint {old.get(key, '<absent>')!r}, this run {new.get(key, '<absent>')!r}"
                            for key in changed)
        raise CheckpointError(f"resume={current.get('resume')!r} is invalid: the run differs from the checkpoint in "
                              f"{details}. Only {list(RESUMABLE_FIELDS)} may change on resume")
    if current["episodes"] < saved_episodes:
        raise CheckpointError(f"episodes={current['episodes']} is invalid with resume: the checkpoint has already "
                              f"trained {saved_episodes} episodes; give episodes >= {saved_episodes} (equal "
                              "only writes the run's results)")


def rng_state() -> dict[str, Any]:
    """The global torch, numpy and python RNG states as tensors and plain types."""
    kind, keys, pos, has_gauss, cached = np.random.get_state()
    version, internal, gauss = random.getstate()
    return {
        "torch": torch.get_rng_state(),
        "numpy": {"kind": kind, "keys": torch.from_numpy(keys.astype(np.int64)), "pos": int(pos),
                  "has_gauss": int(has_gauss), "cached_gaussian": float(cached)},
        "python": {"version": version, "internal": list(internal), "gauss": gauss},
    }


def set_rng_state(state: dict[str, Any]) -> None:
    torch.set_rng_state(state["torch"])
    numpy = state["numpy"]
    np.random.set_state((numpy["kind"], numpy["keys"].numpy().astype(np.uint32), numpy["pos"], numpy["has_gauss"],
                         numpy["cached_gaussian"]))
    python = state["python"]
    random.setstate((python["version"], tuple(python["internal"]), python["gauss"]))


def buffer_state(buffer: ReplayBuffer) -> dict[str, Any]:
    """The rows written so far (never the preallocated, unwritten rest) and the writer's cursor."""
    rows = len(buffer)
    data = buffer.storage[:rows].clone() if rows else None  # a copy: a slice would save the whole storage
    return {"rows": data.to_dict() if isinstance(data, TensorDictBase) else None, "num_rows": rows,
            "batch_shape": list(data.batch_size) if isinstance(data, TensorDictBase) else [rows],
            "writer": buffer.writer.state_dict()}


def load_buffer_state(buffer: ReplayBuffer, state: dict[str, Any], left_out: list = ()) -> None:
    """Refill an empty buffer with ``buffer_state``'s rows without the keys ``left_out`` (which the rows of a
    checkpoint written before they were left out still hold), then restore the writer's cursor."""
    if state["num_rows"]:
        buffer.extend(TensorDict(state["rows"], batch_size=state["batch_shape"]).exclude(*left_out))
    buffer.writer.load_state_dict(state["writer"])


def collector_state(collector: Collector) -> dict[str, Any]:
    """The carrier (the tensordict the next step starts from) and the trajectory-id pool.

    torchrl's ``Collector.state_dict`` keeps the frame counters but not the carrier ("runtime environment
    state is not generally serializable"), so a resume would restart every env from a reset; saving the
    carrier lets a resumed run take exactly the step the interrupted one would have taken.
    """
    return {"carrier": collector._carrier.to_dict(),
            "traj_pool": collector._traj_pool.state_dict() if collector.track_traj_ids else None}


def load_collector_state(collector: Collector, state: dict[str, Any]) -> None:
    collector._carrier = TensorDict(state["carrier"], batch_size=collector._carrier.batch_size)
    if state["traj_pool"] is not None:
        collector._traj_pool.load_state_dict(state["traj_pool"])
