"""Resident memory of a long tiny-scenario training run, sampled from outside: does it grow once warm?

    python benchmarks/soak_memory.py [--updates 20000] [--interval 1.0] [--out soak.csv] [-- OVERRIDE ...]

Runs ``recipes/gdrs.py`` (one thread, wandb offline as by default, a checkpoint and an evaluation every 50
episodes) on a 5-slot, 2-GT scenario for ``--updates`` gradient steps (one per transition: updates / 5
episodes), reads the process's VmRSS from /proc every ``--interval`` seconds, and prints the RSS at the end of
warm-up (the first fifth of the samples), at the end, their growth in %, and the peak. ``--out`` keeps the
samples (seconds, MiB) as CSV. Overrides after ``--`` go to the recipe (e.g. ``actor=mlp``).
"""

from __future__ import annotations

import argparse
import csv
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SLOTS = 5
SCENARIO = [f"env.num_slots={SLOTS}", "env.num_gts=2", "env.area_x=200", "env.area_y=200", "actor.denoising_steps=3",
            "eval.optimality=false", "threads=1"]


def rss_mib(pid: int) -> float | None:
    """The process's resident set in MiB, None once it is gone."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    except OSError:
        return None
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--updates", type=int, default=20_000)
    parser.add_argument("--interval", type=float, default=1.0)
    parser.add_argument("--out", type=Path, default=None)
    parser.add_argument("overrides", nargs="*")
    args = parser.parse_args()
    episodes = args.updates // SLOTS
    with tempfile.TemporaryDirectory() as run_dir, open(Path(run_dir) / "stderr.log", "w+") as log:
        cmd = [sys.executable, str(ROOT / "recipes" / "gdrs.py"), *SCENARIO, f"episodes={episodes}",
               f"hydra.run.dir={run_dir}/run", *args.overrides]
        env = {**os.environ, "WANDB_SILENT": "true", "OMP_NUM_THREADS": "1"}
        start = time.perf_counter()
        # stderr to a file, not a pipe: the progress bar would fill a pipe nobody reads and block the run
        proc = subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.DEVNULL, stderr=log, text=True)
        samples = []
        while proc.poll() is None:
            rss = rss_mib(proc.pid)
            if rss is not None:
                samples.append((time.perf_counter() - start, rss))
            time.sleep(args.interval)
        if proc.returncode != 0:
            log.seek(0)
            raise SystemExit(f"the run failed ({proc.returncode}):\n{log.read()[-3000:]}")
    if len(samples) < 10:
        raise SystemExit(f"only {len(samples)} samples: give more --updates or a shorter --interval")
    warm = samples[len(samples) // 5][1]
    end = samples[-1][1]
    print(f"{args.updates} updates ({episodes} episodes of {SLOTS} slots) in {samples[-1][0]:.0f} s, {len(samples)} "
          f"samples: RSS after warm-up {warm:.1f} MiB, at the end {end:.1f} MiB ({100 * (end - warm) / warm:+.2f} %), "
          f"peak {max(r for _, r in samples):.1f} MiB")
    if args.out is not None:
        with args.out.open("w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["seconds", "rss_mib"])
            writer.writerows((f"{t:.2f}", f"{r:.2f}") for t, r in samples)


if __name__ == "__main__":
    main()
