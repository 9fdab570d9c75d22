"""The exact DP optimum of one (scenario, placement of the ground terminals), solved once and cached on disk.

The cache key is a SHA-256 of everything the optimum depends on: every ScenarioConfig field (but what the agent
observes, ``OBSERVATION_FIELDS``), the terminals'
positions and tasks (their float32 bytes), the discount and ``OPTIMUM_VERSION`` (raised whenever the model
or the solver changes what an optimum is). A cached file also stores those inputs and is used only if
they equal the request, so a hash collision or a stale file can never pass one scenario's optimum off as
another's. Cache files are sealed (``sealed_file``): one whose digest does not match is reported and solved
again, never used. The optimum's return is that of the DP policy replayed in RsmaMecEnv, the same evaluation
code as every agent's, so ``optimality = return / optimum`` is 1 for the DP policy.
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
import json
import os
import time
import warnings
from collections.abc import Callable, Iterable
from pathlib import Path

import torch
from torchrl.envs.utils import ExplorationType, set_exploration_type
from tqdm import tqdm

from rsma_torchrl.envs.config import OBSERVATION_FIELDS, ScenarioConfig
from rsma_torchrl.envs.metrics import episode_metrics, summarize
from rsma_torchrl.envs.physics.slot import GroundTerminals
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.paths import blocking_file
from rsma_torchrl.sealed_file import CorruptFileError, read_sealed, write_sealed
from rsma_torchrl.solvers.allocation import AllocationTable, allocation_table
from rsma_torchrl.solvers.dynamic_programming import DPSolution, solve, start_state
from rsma_torchrl.solvers.policies import TablePolicy
from rsma_torchrl.solvers.solvability import check_solvable

OPTIMUM_VERSION = 2  # 2: sealed cache files
CACHE_KIND = "dp-cache"
CACHE_ENV = "RSMA_TORCHRL_CACHE"


def solving(items: Iterable, description: str, total: int | None = None, disable: bool = False) -> tqdm:
    """``items`` with a progress bar of layouts solved and the time left (each a DP solve, seconds to minutes)."""
    return tqdm(items, desc=description, total=total, unit="layout", disable=disable)


def cache_dir() -> Path:
    """``$RSMA_TORCHRL_CACHE``, else ``$XDG_CACHE_HOME/rsma-torchrl``, else ``~/.cache/rsma-torchrl``; one that
    exists but is not a directory is a NotADirectoryError naming the variable it came from."""
    if os.environ.get(CACHE_ENV):
        directory, source = Path(os.environ[CACHE_ENV]), CACHE_ENV
    else:
        directory = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "rsma-torchrl"
        source = "XDG_CACHE_HOME" if os.environ.get("XDG_CACHE_HOME") else "HOME"
    blocked = blocking_file(directory)
    if blocked is not None:
        raise NotADirectoryError(f"the DP cache directory {str(directory)!r} (from ${source}) is invalid: "
                                 f"{str(blocked)!r} is a file; point {CACHE_ENV} at a directory")
    return directory


def _inputs(cfg: ScenarioConfig, terminals: GroundTerminals, discount: float) -> dict:
    scenario = json.loads(json.dumps(dataclasses.asdict(cfg), default=list))
    for name in OBSERVATION_FIELDS:
        scenario.pop(name)
    tensors = {name: value.detach().to("cpu", torch.float32).tolist() for name, value in terminals._asdict().items()}
    return {"version": OPTIMUM_VERSION, "scenario": scenario, "terminals": tensors, "discount": float(discount)}


def optimum_key(cfg: ScenarioConfig, terminals: GroundTerminals, discount: float = 1.0) -> str:
    """The hash naming the cache file of this optimum (terminals of one env: [K, 2], [K], [K])."""
    return hashlib.sha256(json.dumps(_inputs(cfg, terminals, discount), sort_keys=True).encode()).hexdigest()


def _table_inputs(cfg: ScenarioConfig, terminals: GroundTerminals) -> dict:
    return {k: v for k, v in _inputs(cfg, terminals, 0.0).items() if k != "discount"} | {"kind": "allocation_table"}


def table_path(cfg: ScenarioConfig, terminals: GroundTerminals, directory: Path | None = None) -> Path:
    """The cache file of one placement's allocation table (``cached_allocation_table``)."""
    key = hashlib.sha256(json.dumps(_table_inputs(cfg, terminals), sort_keys=True).encode()).hexdigest()
    return (directory or cache_dir()) / "table" / f"{key}.pt"


def cached_allocation_table(cfg: ScenarioConfig, terminals: GroundTerminals,
                            directory: Path | None = None) -> AllocationTable:
    """The per-position best choices of one placement (seconds for the default area), cached on disk
    under the same key rules as the optimum (``table/<key>.pt``, its inputs checked on every read)."""
    inputs, path = _table_inputs(cfg, terminals), table_path(cfg, terminals, directory)
    stored = _read_cache(path, _load_table)
    if stored is not None and stored["inputs"] == inputs:
        return AllocationTable(**stored["table"])
    table = allocation_table(cfg, *terminals)
    payload = io.BytesIO()
    torch.save({"inputs": json.dumps(inputs), "table": dataclasses.asdict(table)}, payload)
    _write_cache(path, payload.getvalue())
    return table


TABLE_RENAMES = {"rate_ok": "throughput_ok", "rate_all": "throughput_all"}  # AllocationTable fields, old -> new


def _load_table(payload: bytes) -> dict:
    """A cached table's inputs and fields (by today's names: a table cached before ``TABLE_RENAMES`` reads as one
    cached after)."""
    stored = torch.load(io.BytesIO(payload), weights_only=True)
    table = {TABLE_RENAMES.get(name, name): value for name, value in stored["table"].items()}
    return {"inputs": json.loads(stored["inputs"]), "table": table}


def _load_optimum(payload: bytes) -> dict:
    stored = json.loads(payload)
    return {"inputs": stored["inputs"], "optimum": dict(stored["optimum"])}


def _read_cache(path: Path, load: Callable[[bytes], dict]) -> dict | None:
    """A cache file's content as ``load`` reads its payload; None when it is absent, unsealed, corrupt, or holds
    what ``load`` cannot read (a sealed file of the other cache, say): each of the last two with a warning naming
    the file, and the optimum is solved again."""
    if not path.is_file():
        return None
    try:
        payload = read_sealed(path, CACHE_KIND)
        return None if payload is None else load(payload)
    except CorruptFileError as err:
        warnings.warn(f"{err}: solving again", stacklevel=3)
    except Exception as err:  # json's and torch's unpicklers raise many kinds on a payload of the other format
        warnings.warn(f"{CACHE_KIND} {str(path)!r} is unreadable as this cache's file ({type(err).__name__}: "
                      f"{str(err).splitlines()[0] if str(err) else ''}): solving again", stacklevel=3)
    return None


def _write_cache(path: Path, payload: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    write_sealed(path, payload, CACHE_KIND)


def solve_optimum(cfg: ScenarioConfig, terminals: GroundTerminals, discount: float = 1.0) -> dict:
    """Solve the DP for one placement and replay its policy in RsmaMecEnv: return, eta, value and C2."""
    start = time.perf_counter()
    table = cached_allocation_table(cfg, terminals)
    solution = solve(cfg, table, discount)
    return {**replay_optimum(cfg, terminals, table, solution), "solve_s": time.perf_counter() - start}


def replay_optimum(cfg: ScenarioConfig, terminals: GroundTerminals, table: AllocationTable,
                   solution: DPSolution) -> dict:
    """The DP policy's episode in RsmaMecEnv, the evaluation code of every agent: return, eta, value and C2."""
    env = RsmaMecEnv(cfg, batch_size=1)
    env.pin_terminals(GroundTerminals(*(value[None] for value in terminals)))
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        rollout = env.rollout(cfg.num_slots, TablePolicy(cfg, table, solution.model, solution.policy),
                              break_when_any_done=False)
    metrics = summarize(episode_metrics(rollout))
    return {"return": metrics["return"], "eta": metrics["eta"], "c2_satisfied": metrics["c2_satisfied"],
            "value_from_start": float(solution.values[0, start_state(cfg)]), "exact": table.exact}


def _optimum_path(key: str, directory: Path | None = None) -> Path:
    """The cache file of the optimum of ``key`` (``optimum_key``)."""
    return (directory or cache_dir()) / "dp" / f"{key}.json"


def dp_optimum(cfg: ScenarioConfig, terminals: GroundTerminals, discount: float = 1.0,
               directory: Path | None = None) -> dict:
    """The cached optimum of this (scenario, terminals, discount), solved and stored on a miss."""
    check_solvable(cfg)
    inputs = _inputs(cfg, terminals, discount)
    path = _optimum_path(optimum_key(cfg, terminals, discount), directory)
    stored = _read_cache(path, _load_optimum)
    if stored is not None and stored["inputs"] == inputs:
        return stored["optimum"]
    optimum = solve_optimum(cfg, terminals, discount)
    _write_cache(path, json.dumps({"inputs": inputs, "optimum": optimum}).encode())
    return optimum


def placements(terminals: GroundTerminals) -> list[GroundTerminals]:
    """Each env copy's terminals of a batch [B, ...], as the one placement [K, ...] a solve takes."""
    return [GroundTerminals(*(value[i] for value in terminals)) for i in range(terminals.gt_position.shape[0])]


def episode_optima(cfg: ScenarioConfig, terminals: GroundTerminals, discount: float = 1.0) -> torch.Tensor:
    """The DP optimum's return for each env copy of a batch of terminals [B, ...] (each distinct placement
    solved once, with a progress bar where more than one is not yet cached), as a [B] tensor."""
    layouts = placements(terminals)
    keys = [optimum_key(cfg, one, discount) for one in layouts]
    unique = dict(zip(keys, layouts))
    unsolved = sum(not _optimum_path(key).is_file() for key in unique)
    bar = solving(unique.items(), "DP optima", total=len(unique), disable=unsolved < 2)
    returns = {key: dp_optimum(cfg, one, discount)["return"] for key, one in bar}
    return torch.tensor([returns[key] for key in keys], dtype=torch.float64)
