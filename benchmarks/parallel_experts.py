"""Wall time of many layouts' DP experts (allocation table and induction) solved in one process, then in N worker
processes (``layout_policies(..., processes=N)``, ``solvers.parallel``), each from an empty DP cache, in one run.

    python benchmarks/parallel_experts.py --num-gts 5 --layouts 8 --processes 2

The experts (``layout_policies('dp', ...)``) come out the same either way (checked: every layout's motions);
the ratio is the speed-up of the labels an imitation run with ``processes=N`` waits for.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time

import torch

from rsma_torchrl.envs import ScenarioConfig
from rsma_torchrl.imitation.demonstrations import layout_policies
from rsma_torchrl.solvers.optimum import CACHE_ENV


def experts(cfg: ScenarioConfig, seeds: list[int], processes: int) -> tuple[float, list[torch.Tensor]]:
    """Seconds to build the layouts' DP experts from an empty cache, and each expert's motions."""
    os.environ[CACHE_ENV] = tempfile.mkdtemp(prefix="rsma-parallel-")
    start = time.perf_counter()
    policies = layout_policies("dp", cfg, seeds, processes).policies
    return time.perf_counter() - start, [policy.motions for policy in policies]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--num-gts", type=int, default=5)
    parser.add_argument("--layouts", type=int, default=8)
    parser.add_argument("--processes", type=int, default=2)
    parser.add_argument("--first-seed", type=int, default=300000, help="the layouts' env seeds start here")
    args = parser.parse_args()
    torch.set_num_threads(1)
    cfg, seeds = ScenarioConfig(num_gts=args.num_gts), list(range(args.first_seed, args.first_seed + args.layouts))
    serial_s, serial = experts(cfg, seeds, 1)
    parallel_s, parallel = experts(cfg, seeds, args.processes)
    same = all(torch.equal(a, b) for a, b in zip(serial, parallel))
    print(f"K = {args.num_gts}, {args.layouts} layouts, one thread a process, torch {torch.__version__}")
    print(f"1 process: {serial_s:.1f} s; {args.processes} processes: {parallel_s:.1f} s; "
          f"speed-up {serial_s / parallel_s:.2f}x; experts identical: {same}")


if __name__ == "__main__":
    main()
