"""The exact DP optimum of one fresh layout against K: wall time by part, peak memory and the frontier search's
front width, each K in a fresh process with an empty DP cache, as a new user's first solve. The reference, timed in
the same run, is a cache-resident 64k-element float32 ``torch.mul``: each solve is also given in G of those
multiplies, a figure that compares across machines.

    python benchmarks/dp_scaling.py [--ks 3 5 8 10 15 20] [--threads 1] [--seed 0] [--plot docs/dp_scaling.png]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

import torch

from rsma_torchrl.trainers.provenance import git_state


def mul_rate(elements: int = 1 << 16, seconds: float = 2.0) -> float:
    """Float32 multiplies per second of ``torch.mul`` on two cache-resident 64k-element tensors."""
    a, b = torch.rand(elements), torch.rand(elements)
    out = torch.empty_like(a)
    for _ in range(200):
        torch.mul(a, b, out=out)
    count, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        for _ in range(1000):
            torch.mul(a, b, out=out)
        count += 1000
    return count * elements / (time.perf_counter() - start)


def one_k(k: int, seed: int) -> dict:
    """Solve the seed's layout at K GTs (default scenario otherwise): seconds by part, front widths, peak RSS."""
    from rsma_torchrl import RsmaMecEnv, ScenarioConfig
    from rsma_torchrl.envs.physics.slot import GroundTerminals
    from rsma_torchrl.solvers import allocation
    from rsma_torchrl.solvers.dynamic_programming import solve
    from rsma_torchrl.solvers.optimum import replay_optimum

    widths = []
    search = allocation.frontier_search

    def recorded(*args):
        picks = search(*args)
        widths.append(picks.width)
        return picks

    allocation.frontier_search = recorded
    cfg = ScenarioConfig(num_gts=k)
    terminals = GroundTerminals(*(v[0] for v in RsmaMecEnv(cfg, batch_size=1, seed=seed).terminals))
    start = time.perf_counter()
    table = allocation.allocation_table(cfg, *terminals)
    table_s = time.perf_counter() - start
    solution = solve(cfg, table)
    solve_s = time.perf_counter() - start - table_s
    optimum = replay_optimum(cfg, terminals, table, solution)
    total_s = time.perf_counter() - start
    width = torch.cat(widths).float()
    return {"k": k, "table_s": table_s, "solve_s": solve_s, "replay_s": total_s - table_s - solve_s,
            "total_s": total_s, "width_mean": float(width.mean()), "width_p99": float(width.quantile(0.99)),
            "width_max": int(width.max()), "peak_gb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20,
            "return": optimum["return"], "positions": int(width.numel())}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--ks", type=int, nargs="+", default=[3, 5, 8, 10, 15, 20], help="numbers of GTs")
    parser.add_argument("--threads", type=int, default=1, help="torch CPU threads")
    parser.add_argument("--seed", type=int, default=0, help="the env seed whose layout is solved")
    parser.add_argument("--plot", default=None, help="write the time / memory / width plot here")
    parser.add_argument("--json", default=None, help="write the rows as JSON here")
    parser.add_argument("--child", type=int, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    if args.child is not None:
        print(json.dumps(one_k(args.child, args.seed)), flush=True)
        return
    rate = mul_rate()
    print(f"torch {torch.__version__}, {args.threads} thread(s); reference: 64k-element float32 mul at "
          f"{rate / 1e9:.2f} G/s; layout of seed {args.seed}, default scenario, empty DP cache")
    print("| K | table s | motion + induction s | replay s | dp s | G muls | peak GB | front mean | p99 | max |")
    print("|---|---|---|---|---|---|---|---|---|---|", flush=True)
    rows = []
    for k in args.ks:
        with tempfile.TemporaryDirectory() as cache:
            out = subprocess.run([sys.executable, __file__, "--child", str(k), "--seed", str(args.seed),
                                  "--threads", str(args.threads)], capture_output=True, text=True, check=True,
                                 env={**os.environ, "RSMA_TORCHRL_CACHE": cache})
        row = json.loads(out.stdout.strip().splitlines()[-1])
        row["g_muls"] = row["total_s"] * rate / 1e9
        rows.append(row)
        print(f"| {k} | {row['table_s']:.1f} | {row['solve_s']:.1f} | {row['replay_s']:.1f} | {row['total_s']:.1f} | "
              f"{row['g_muls']:.0f} | {row['peak_gb']:.2f} | {row['width_mean']:.0f} | {row['width_p99']:.0f} | "
              f"{row['width_max']} |", flush=True)
    if args.json:
        with open(args.json, "w") as handle:
            json.dump({"commit": git_state()["commit"], "mul_rate": rate, "threads": args.threads, "seed": args.seed,
                       "rows": rows}, handle, indent=1)
    if args.plot:
        plot(rows, args.plot)


def plot(rows: list[dict], path: str) -> None:
    """DP seconds, peak memory and front width against K, one panel each."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ks = [row["k"] for row in rows]
    figure, axes = plt.subplots(1, 3, figsize=(12, 3.4))
    axes[0].plot(ks, [row["total_s"] for row in rows], "o-")
    axes[0].set(xlabel="K (GTs)", ylabel="dp_optimum s (one thread)", yscale="log")
    axes[1].plot(ks, [row["peak_gb"] for row in rows], "o-")
    axes[1].set(xlabel="K (GTs)", ylabel="peak RSS GB", ylim=(0, 1.2 * max(row["peak_gb"] for row in rows)))
    axes[2].plot(ks, [row["width_mean"] for row in rows], "o-", label="mean")
    axes[2].plot(ks, [row["width_p99"] for row in rows], "s--", label="99th percentile")
    axes[2].set(xlabel="K (GTs)", ylabel="front width (partial choices)", yscale="log")
    axes[2].legend()
    figure.tight_layout()
    figure.savefig(path, dpi=120)


if __name__ == "__main__":
    main()
