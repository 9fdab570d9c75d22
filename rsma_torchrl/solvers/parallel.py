"""Many placements' allocation tables, the heavy part of every DP solve, solved side by side into the one DP cache:
in worker processes on this machine, or as Ray tasks on a cluster whose nodes share the cache directory. What runs
after (the experts, the optima) reads them from the cache; each table is the same whichever process solved it.
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import torch

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.physics.slot import GroundTerminals
from rsma_torchrl.solvers.optimum import cache_dir, cached_allocation_table, solving, table_path

PlacementJob = tuple[ScenarioConfig, GroundTerminals]


def _solve_one(cfg: ScenarioConfig, terminals: GroundTerminals, directory: str) -> bool:
    """One placement's table into the cache at ``directory`` (a worker's task, one torch thread): whether exact."""
    torch.set_num_threads(1)
    return cached_allocation_table(cfg, terminals, Path(directory)).exact


def solve_tables(jobs: Sequence[PlacementJob], processes: int = 1, ray_address: str | None = None,
                 description: str = "allocation tables") -> int:
    """Solve into the DP cache the tables of ``jobs`` it lacks, over ``processes`` worker processes (1: none, the
    callers solve as they go) or, with ``ray_address`` ('auto', 'local' or a cluster's address, the ``ray`` extra),
    as Ray tasks; a progress bar counts them. Returns how many were solved."""
    if isinstance(processes, bool) or not isinstance(processes, int) or processes < 1:
        raise ValueError(f"processes={processes!r} is invalid: must be an integer >= 1")
    directory = cache_dir()
    missing = list({table_path(cfg, terminals, directory): (cfg, terminals) for cfg, terminals in jobs
                    if not table_path(cfg, terminals, directory).is_file()}.values())
    if not missing or (processes == 1 and ray_address is None):
        return 0
    if ray_address is not None:
        return _solve_on_ray(missing, directory, ray_address, description)
    context = multiprocessing.get_context("spawn")  # no forked torch state
    with ProcessPoolExecutor(max_workers=min(processes, len(missing)), mp_context=context) as pool:
        futures = [pool.submit(_solve_one, cfg, terminals, str(directory)) for cfg, terminals in missing]
        for future in solving(as_completed(futures), description, total=len(futures)):
            future.result()
    return len(missing)


def _solve_on_ray(missing: list[PlacementJob], directory: Path, address: str, description: str) -> int:
    """``solve_tables`` as one Ray task per table, one CPU each, on the cluster at ``address``."""
    try:
        import ray
    except ImportError:
        raise ValueError(f"ray_address={address!r} is invalid here: Ray is not installed (pip install "
                         "'rsma-torchrl[ray]')") from None
    if not ray.is_initialized():
        ray.init(address=None if address == "local" else address, include_dashboard=False,
                 log_to_driver=False)
    task = ray.remote(num_cpus=1)(_solve_one)
    pending = [task.remote(cfg, terminals, str(directory)) for cfg, terminals in missing]
    bar = solving(range(len(pending)), description, total=len(pending))
    while pending:
        done, pending = ray.wait(pending, num_returns=1)
        ray.get(done)
        bar.update(1)
    bar.close()
    return len(missing)
