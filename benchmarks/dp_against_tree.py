"""One fresh layout's exact DP (allocation table + backward induction) at K, in this tree and in another checkout
of the project, each in its own process at one thread, interleaved, with the run's torch.mul reference:

    git worktree add /tmp/old f90f71d
    python benchmarks/dp_against_tree.py /tmp/old --ks 10 --rounds 2

Prints each solve's seconds, its G multiplies of a cache-resident 64k-element float32 ``torch.mul`` (timed in the
same process) and peak RSS, and the speed-up of this tree over the other (median seconds), with the two optima's
values (they must agree).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
from pathlib import Path

CHILD = r"""
import json, resource, sys, time, torch
torch.set_num_threads(1)
from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.envs.physics.slot import GroundTerminals
from rsma_torchrl.solvers.allocation import allocation_table
from rsma_torchrl.solvers.dynamic_programming import solve
a, b = torch.rand(1 << 16), torch.rand(1 << 16)
out = torch.empty_like(a)
for _ in range(200):
    torch.mul(a, b, out=out)
count, start = 0, time.perf_counter()
while time.perf_counter() - start < 2.0:
    for _ in range(1000):
        torch.mul(a, b, out=out)
    count += 1000
rate = count * (1 << 16) / (time.perf_counter() - start)
cfg = ScenarioConfig(num_gts=int(sys.argv[1]))
terminals = GroundTerminals(*(v[0] for v in RsmaMecEnv(cfg, batch_size=1, seed=0).terminals))
start = time.perf_counter()
solution = solve(cfg, allocation_table(cfg, *terminals))
seconds = time.perf_counter() - start
print(json.dumps({"s": seconds, "rate": rate, "peak_gb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20,
                  "value": float(solution.values.max())}))
"""


def solve_in(tree: Path, k: int) -> dict:
    """The child's record of one solve at K with ``tree``'s package."""
    env = {**os.environ, "PYTHONPATH": str(tree), "OMP_NUM_THREADS": "1"}
    proc = subprocess.run([sys.executable, "-c", CHILD, str(k)], env=env, cwd=tree, capture_output=True, text=True,
                          check=True)
    return json.loads(proc.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("other", type=Path, help="another checkout of the project (a git worktree of a commit)")
    parser.add_argument("--ks", type=int, nargs="+", default=[10])
    parser.add_argument("--rounds", type=int, default=2)
    args = parser.parse_args()
    here = Path(__file__).resolve().parents[1]
    for k in args.ks:
        times: dict[str, list[float]] = {"this tree": [], "other": []}
        for _ in range(args.rounds):
            for name, tree in (("this tree", here), ("other", args.other)):
                record = solve_in(tree, k)
                times[name].append(record["s"])
                muls = record["s"] * record["rate"] / 1e9
                print(f"K = {k}, {name} ({tree}): {record['s']:.1f} s = {muls:.0f} G muls at "
                      f"{record['rate'] / 1e9:.2f} G/s, peak {record['peak_gb']:.2f} GB, best value "
                      f"{record['value']:.4f}", flush=True)
        ratio = statistics.median(times["other"]) / statistics.median(times["this tree"])
        print(f"K = {k}: this tree is {ratio:.2f}x as fast as {args.other} (median of {args.rounds})")


if __name__ == "__main__":
    main()
