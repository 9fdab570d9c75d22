"""DP solves side by side: many placements' allocation tables (the heavy part of every solve) into the one DP cache,
or any per-layout solve whose result comes back, in worker processes on this machine or as Ray tasks on a cluster
whose nodes share the cache directory. Each result is the same whichever process computed it.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path
from typing import Any

import torch

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.physics.slot import GroundTerminals
from rsma_torchrl.solvers.optimum import cache_dir, cached_allocation_table, solving, table_path

PlacementJob = tuple[ScenarioConfig, GroundTerminals]


def _check_processes(processes: int) -> None:
    if isinstance(processes, bool) or not isinstance(processes, int) or processes < 1:
        raise ValueError(f"processes={processes!r} is invalid: must be an integer >= 1")


def _one_thread(function: Callable, *args) -> Any:
    """``function(*args)`` at one torch thread: a worker's task."""
    torch.set_num_threads(1)
    return function(*args)


def pool_map(function: Callable, jobs: Sequence[tuple], processes: int = 1, ray_address: str | None = None,
             description: str = "layouts") -> list:
    """``[function(*job) for job in jobs]``, in order, over ``processes`` spawned worker processes (1: here, one after
    another) or, with ``ray_address`` ('local' starts a cluster, 'auto' or an address joins one; the ``ray`` extra),
    as one Ray task per job with one CPU each; a progress bar counts the jobs done. ``function`` must be importable
    by its module's name (a module-level function)."""
    _check_processes(processes)
    bar = solving(range(len(jobs)), description, total=len(jobs))
    if ray_address is not None:
        try:
            import ray
        except ImportError:
            raise ValueError(f"ray_address={ray_address!r} is invalid here: Ray is not installed (pip install "
                             "'rsma-torchrl[ray]')") from None
        if not ray.is_initialized():
            ray.init(address=None if ray_address == "local" else ray_address, include_dashboard=False,
                     log_to_driver=False)
        task = ray.remote(num_cpus=1)(_one_thread)
        refs = [task.remote(function, *job) for job in jobs]
        remaining = list(refs)
        while remaining:
            _, remaining = ray.wait(remaining, num_returns=1)
            bar.update(1)
        bar.close()
        return ray.get(refs)
    if processes == 1:
        return _counted((function(*job) for job in jobs), bar)
    context = multiprocessing.get_context("spawn")  # no forked torch state
    with ProcessPoolExecutor(max_workers=min(processes, max(len(jobs), 1)), mp_context=context) as pool:
        futures = [pool.submit(_one_thread, function, *job) for job in jobs]
        return _counted((future.result() for future in futures), bar)


def _counted(results: Iterable, bar) -> list:
    """``results`` as a list, the progress bar advanced at each and closed after the last."""
    out = []
    for result in results:
        out.append(result)
        bar.update(1)
    bar.close()
    return out


def _solve_table(cfg: ScenarioConfig, terminals: GroundTerminals, directory: str) -> bool:
    """One placement's table into the cache at ``directory``: whether it is exact."""
    return cached_allocation_table(cfg, terminals, Path(directory)).exact


def solve_tables(jobs: Sequence[PlacementJob], processes: int = 1, ray_address: str | None = None,
                 description: str = "allocation tables") -> int:
    """Solve into the DP cache the tables of ``jobs`` it lacks, side by side (``pool_map``; with one process and no
    Ray, nothing: the callers solve as they go). Returns how many were solved."""
    _check_processes(processes)
    if processes == 1 and ray_address is None:
        return 0
    directory = cache_dir()
    missing = list({table_path(cfg, terminals, directory): (cfg, terminals) for cfg, terminals in jobs
                    if not table_path(cfg, terminals, directory).is_file()}.values())
    if not missing:
        return 0
    pool_map(_solve_table, [(cfg, terminals, str(directory)) for cfg, terminals in missing], processes, ray_address,
             description)
    return len(missing)
