"""Checkpoints: safe to load (tensors and plain types only), atomic, and complete enough for an exact resume.

A checkpoint holds the loss (weights, targets, temperature), the optimisers, the exploration state, the
replay rows written so far, the counters and loop state, the config, every RNG state, the env's runtime
state and the collector's carrier. The file is a one-line header with the SHA-256 digest of the payload,
then the payload (``torch.save``); ``read_checkpoint`` verifies the digest, loads the payload with
``torch.load(weights_only=True)``, so a crafted file cannot run code, and checks its structure.
"""

from __future__ import annotations

import io
import os
import random
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.collectors import Collector
from torchrl.data import ReplayBuffer
from torchrl.envs.transforms import MultiStepTransform

from rsma_torchrl._torchrl_compat import (
    collector_carrier,
    collector_trajectory_pool,
    multistep_window,
    set_collector_carrier,
    set_multistep_window,
)
from rsma_torchrl.sealed_file import CorruptFileError, read_sealed, write_sealed
from rsma_torchrl.trainers.migration import CHECKPOINT_FORMAT, UPGRADES, upgrade_config
from rsma_torchrl.trainers.training_config import TrainingConfig

REQUIRED_KEYS = ("format", "agent", "agent_state", "counters", "config", "rng")
# Config fields a resumed run may change: how long it trains and how it evaluates, logs and checkpoints, except
# FIXED_ON_RESUME: the weight average is part of the training state.
RESUMABLE_FIELDS = ("episodes", "eval", "logger", "checkpoint", "resume", "exp_name", "threads")
FIXED_ON_RESUME = ("eval.ema_decay",)


ALLOW_UNVERIFIED_ENV = "RSMA_TORCHRL_ALLOW_UNVERIFIED"  # "1": load checkpoints without a digest (read_checkpoint)
KIND = "checkpoint"  # the sealed file's header: "rsma-torchrl checkpoint sha256=<hex>"
# The checkpoint's schema, its one definition, checked when a checkpoint is written and when it is read: the
# entries every checkpoint has (entry -> type), and those of a full one, which a run resumes from (the weights-only
# checkpoint of a member or a snapshot, marked "member", has only the first): the run's state (run_state.RunState),
# the evaluation's (evaluator.Evaluator), the env's and the collector's runtime state. A full checkpoint also has
# the entries of WRITTEN_SCHEMA, which those written before them lack.
SCHEMA = {"agent": str, "agent_state": dict, "counters": dict, "config": dict, "rng": dict}
RESUME_SCHEMA = {"member_episodes": list, "loop": dict, "tracker": dict, "update_sums": list, "update_count": int,
                 "last_eval": int, "last_checkpoint": int, "env": dict, "eval_env": dict, "collector": dict}
WRITTEN_SCHEMA = {"buffer": (dict, type(None)), "n_step_window": (dict, type(None)), "wall_s": float,
                  "last_evaluation": dict}
COUNTERS = ("frames", "updates", "episodes")


class CheckpointError(ValueError):
    """A checkpoint file that cannot be read, or one that does not fit the run resuming from it."""


def save_checkpoint(path: str | Path, state: dict[str, Any]) -> None:
    """Write ``state`` to ``path`` atomically behind the header with its digest (``sealed_file``), once its
    structure is the schema's (``check_structure``)."""
    state = {"format": CHECKPOINT_FORMAT, **state}
    check_structure(state, path, written=True)
    payload = io.BytesIO()
    torch.save(state, payload)
    write_sealed(path, payload.getvalue(), KIND)


def unverified_allowed(allow_unverified: bool | None) -> bool:
    """``read_checkpoint``'s opt-in: the argument, else ``$RSMA_TORCHRL_ALLOW_UNVERIFIED=1`` (for the recipes)."""
    if allow_unverified is not None:
        return allow_unverified
    value = os.environ.get(ALLOW_UNVERIFIED_ENV, "")
    if value not in ("", "0", "1"):
        raise CheckpointError(f"{ALLOW_UNVERIFIED_ENV}={value!r} is invalid: must be 1 (load checkpoints without a "
                              "digest), 0 or unset")
    return value == "1"


def read_checkpoint(path: str | Path, allow_unverified: bool | None = None) -> dict[str, Any]:
    """Load a checkpoint with ``weights_only=True`` after verifying its digest; a missing, corrupt, garbage,
    truncated or foreign file, or one whose structure is not a checkpoint's, raises CheckpointError naming the
    path. A file without the header (written before checkpoints carried a digest, or with it cut off) is refused
    unless ``allow_unverified`` (``unverified_allowed``), then loaded with a warning."""
    path = Path(path)
    if not path.is_file():
        raise CheckpointError(f"checkpoint {str(path)!r} is invalid: no checkpoint file there")
    try:
        payload = read_sealed(path, KIND)
    except CorruptFileError as err:
        raise CheckpointError(f"{err}; use an earlier checkpoint or train again") from None
    if payload is None:
        if not unverified_allowed(allow_unverified):
            raise CheckpointError(f"checkpoint {str(path)!r} has no digest header, so its content cannot be verified "
                                  "(a checkpoint written before checkpoints carried one, or one whose header was "
                                  f"removed); to load it unverified, only if you trust the file, set "
                                  f"{ALLOW_UNVERIFIED_ENV}=1 (read_checkpoint(..., allow_unverified=True))")
        payload = path.read_bytes()
        warnings.warn(f"checkpoint {str(path)!r} has no digest (written before checkpoints carried one): it is "
                      "loaded unverified", stacklevel=2)
    try:
        state = torch.load(io.BytesIO(payload), weights_only=True, map_location="cpu")
    except Exception as err:  # the unpickler of a corrupt or truncated file can raise almost anything
        raise CheckpointError(
            f"checkpoint {str(path)!r} is not a readable rsma-torchrl checkpoint (corrupt, truncated, or holding "
            f"objects other than tensors and plain types): {str(err).splitlines()[0] if str(err) else err!r}"
        ) from None
    if not isinstance(state, dict) or any(key not in state for key in REQUIRED_KEYS):
        raise CheckpointError(f"checkpoint {str(path)!r} is not an rsma-torchrl checkpoint: it lacks "
                              f"{[k for k in REQUIRED_KEYS if not isinstance(state, dict) or k not in state]}")
    if state["format"] not in UPGRADES and state["format"] != CHECKPOINT_FORMAT:
        raise CheckpointError(f"checkpoint {str(path)!r} has format {state['format']!r}; this version reads "
                              f"formats {sorted(UPGRADES)} to {CHECKPOINT_FORMAT}")
    check_structure(state, path)
    while state["format"] != CHECKPOINT_FORMAT:
        state = UPGRADES[state["format"]](state)
    state["config"] = upgrade_config(state["config"])
    return state


def check_structure(state: dict[str, Any], path: str | Path, written: bool = False) -> None:
    """Refuse a checkpoint whose entries are not of SCHEMA's (and, for a full one, RESUME_SCHEMA's; ``written``
    by this version, WRITTEN_SCHEMA's too) types, whose counters are not integers >= 0 or whose agent state has no
    loss weights, naming the entry."""
    schema = SCHEMA if "member" in state else {**SCHEMA, **RESUME_SCHEMA, **(WRITTEN_SCHEMA if written else {})}
    for key, kind in schema.items():
        value = state.get(key, "<absent>")
        kinds = kind if isinstance(kind, tuple) else (kind,)
        if not isinstance(value, kinds) or (int in kinds and isinstance(value, bool)):
            raise CheckpointError(f"checkpoint {str(path)!r} is invalid: entry {key!r} must be a "
                                  f"{' or '.join(k.__name__ for k in kinds)}, "
                                  f"found {type(value).__name__ if key in state else 'no such entry'}")
    for key in COUNTERS:
        value = state["counters"].get(key)
        if not isinstance(value, int) or isinstance(value, bool) or value < 0:
            raise CheckpointError(f"checkpoint {str(path)!r} is invalid: entry 'counters.{key}' must be an integer "
                                  f">= 0, found {value!r}")
    if not isinstance(state["agent_state"].get("loss"), dict):
        raise CheckpointError(f"checkpoint {str(path)!r} is invalid: entry 'agent_state.loss' (the loss's weights) "
                              "is missing")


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
    RESUMABLE_FIELDS (but FIXED_ON_RESUME) may change; the checkpoint's config is read through ``upgrade_config``."""
    old, new = _flatten(upgrade_config(saved)), _flatten(current)
    changed = sorted(
        key for key in set(old) | set(new)
        if (key.split(".")[0] not in RESUMABLE_FIELDS or key in FIXED_ON_RESUME)
        and old.get(key, "<absent>") != new.get(key, "<absent>")
    )
    if changed:
        details = "; ".join(f"{key}: checkpoint {old.get(key, '<absent>')!r}, this run {new.get(key, '<absent>')!r}"
                            for key in changed)
        raise CheckpointError(f"resume={current.get('resume')!r} is invalid: the run differs from the checkpoint in "
                              f"{details}. Only {list(RESUMABLE_FIELDS)} may change on resume, not "
                              f"{list(FIXED_ON_RESUME)}")
    if current["episodes"] < saved_episodes:
        raise CheckpointError(f"episodes={current['episodes']} is invalid with resume: the checkpoint has already "
                              f"trained {saved_episodes} episodes; give episodes >= {saved_episodes} (equal "
                              "only writes the run's results)")


def check_resumable(saved: dict[str, Any], config: TrainingConfig, agent_name: str) -> None:
    """Refuse to resume ``config``'s run from a member's weights-only checkpoint, from another agent's, or from
    one whose config differs where a resume may not change it (``check_resume_config``)."""
    if "member_of" in saved:
        raise CheckpointError(f"resume={config.resume!r} is invalid: it holds the weights of member "
                              f"{saved['member']} of a population, for evaluation; resume the population "
                              f"from its checkpoint {saved['member_of']!r}")
    if saved["agent"] != agent_name:
        raise CheckpointError(f"resume={config.resume!r} is invalid: the checkpoint holds agent "
                              f"{saved['agent']!r}, this run builds {agent_name!r}")
    check_resume_config(saved["config"], config.to_dict(), saved["counters"]["episodes"])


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


def n_step_window_state(n_step: MultiStepTransform) -> dict[str, Any] | None:
    """The last n collected steps that the n-step transform holds back (their transitions are not written yet)."""
    window = multistep_window(n_step)
    return None if window is None else {"rows": window.to_dict(), "batch_shape": list(window.batch_size)}


def load_n_step_window(n_step: MultiStepTransform, state: dict[str, Any]) -> None:
    set_multistep_window(n_step, TensorDict(state["rows"], batch_size=state["batch_shape"]))


def collector_state(collector: Collector) -> dict[str, Any]:
    """The carrier (the tensordict the next step starts from) and the trajectory-id pool.

    torchrl's ``Collector.state_dict`` keeps the frame counters but not the carrier ("runtime environment
    state is not generally serializable"), so a resume would restart every env from a reset; saving the
    carrier lets a resumed run take exactly the step the interrupted one would have taken.
    """
    return {"carrier": collector_carrier(collector).to_dict(),
            "traj_pool": collector_trajectory_pool(collector).state_dict() if collector.track_traj_ids else None}


def load_collector_state(collector: Collector, state: dict[str, Any]) -> None:
    set_collector_carrier(collector, state["carrier"])
    if state["traj_pool"] is not None:
        collector_trajectory_pool(collector).load_state_dict(state["traj_pool"])
