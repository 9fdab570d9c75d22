"""Time of the exact DP optimum of one layout, by part, for K = 2..5 at the defaults: the allocation table over the
reduced (total-power) choices and, where it is affordable, over every joint choice; the motion model and
backward induction; the replay in the env. Each K runs in a fresh process, as a first solve does (a process that
has already solved a larger K reuses its heap and times faster). An elementwise reference (a float32 multiply-add
over 2^24 elements) is timed in the same run, so figures from different machines compare as ratios.

    python benchmarks/dp_solve.py [--threads 1] [--full-max-k 3] [--chunk-rows N]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import time

import torch

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.envs.action_space import ActionBranches
from rsma_torchrl.envs.physics.slot import GroundTerminals
from rsma_torchrl.solvers.allocation import allocation_table
from rsma_torchrl.solvers.choices import total_power_options
from rsma_torchrl.solvers.dynamic_programming import solve
from rsma_torchrl.solvers.optimum import replay_optimum


def timed(function, *args, **kwargs):
    start = time.perf_counter()
    result = function(*args, **kwargs)
    return result, time.perf_counter() - start


def elementwise_rate(elements: int = 1 << 24, repeats: int = 20) -> float:
    """Float32 elements per second of ``a * b + c`` (torch.addcmul), the reference of this run."""
    a, b, c = (torch.rand(elements) for _ in range(3))
    out = torch.empty_like(a)
    torch.addcmul(c, a, b, out=out)
    start = time.perf_counter()
    for _ in range(repeats):
        torch.addcmul(c, a, b, out=out)
    return elements * repeats / (time.perf_counter() - start)


def one_row(k: int, full_max_k: int, chunk_rows: int | None) -> str:
    """The table row of K GTs: both enumerations' tables, the solve and the replay of the seed-0 layout."""
    cfg = ScenarioConfig(num_gts=k)
    terminals = GroundTerminals(*(v[0] for v in RsmaMecEnv(cfg, batch_size=1, seed=0).terminals))
    chunk = {} if chunk_rows is None else {"chunk_rows": chunk_rows}
    table, reduced_s = timed(allocation_table, cfg, *terminals, **chunk)
    full_s = None
    if k <= full_max_k:
        full, full_s = timed(allocation_table, cfg, *terminals, reduce=False, **chunk)
        assert torch.allclose(full.throughput_all, table.throughput_all, rtol=1e-4, atol=0)  # float32 split sums
    solution, solve_s = timed(solve, cfg, table)
    _, replay_s = timed(replay_optimum, cfg, terminals, table, solution)
    total = reduced_s + solve_s + replay_s
    n_reduced = len(total_power_options(cfg)[0]) ** k
    n_full = (1 + len(ActionBranches.from_config(cfg).power_fractions)) ** k
    full_cells = ("-", "-") if full_s is None else (f"{full_s:.1f}", f"{full_s / reduced_s:.0f}x")
    return (f"| {k} | {n_reduced:,} | {reduced_s:.2f} | {n_full:,} | {full_cells[0]} | {full_cells[1]} | "
            f"{solve_s:.2f} | {replay_s:.2f} | {total:.2f} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--threads", type=int, default=1, help="torch CPU threads")
    parser.add_argument("--full-max-k", type=int, default=3, help="largest K timed with the full enumeration")
    parser.add_argument("--chunk-rows", type=int, default=None, help="allocation_table's chunk_rows (its default)")
    parser.add_argument("--k", type=int, default=None, help="time this K only, in this process (what each child runs)")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    if args.k is not None:
        print(one_row(args.k, args.full_max_k, args.chunk_rows), flush=True)
        return
    reference = elementwise_rate()
    print(f"torch {torch.__version__}, {args.threads} thread(s); reference: addcmul at {reference / 1e9:.2f} "
          f"G elements/s; chunk_rows {args.chunk_rows or 'default'}")
    print("| K | reduced choices | reduced table s | full choices | full table s | full / reduced | "
          "motion + induction s | replay s | dp_optimum s |")
    print("|---|---|---|---|---|---|---|---|---|", flush=True)
    child = [sys.executable, __file__, "--threads", str(args.threads), "--full-max-k", str(args.full_max_k)]
    if args.chunk_rows is not None:
        child += ["--chunk-rows", str(args.chunk_rows)]
    for k in range(2, 6):
        subprocess.run([*child, "--k", str(k)], check=True)


if __name__ == "__main__":
    main()
