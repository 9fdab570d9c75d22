"""The learning ablation: each option of the agents, one at a time, as a population of layouts at a short budget.

Every configuration trains ``--population`` members (member i on the fixed layout of seed i) through the
recipe, with DP-optimality in every evaluation; the table (``ablation.csv``) has one row per member with
its final return, optimality, the mean and spread of its last three evaluations. Runs whose eval.json
exists are not run again, so the table can be completed over several sessions.

    python scripts/learning_ablation.py                      # every configuration
    python scripts/learning_ablation.py --only gdrs-paper gdrs-bound3
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
# name -> (recipe, overrides): one option changed from the paper's configuration per row
ABLATIONS = {
    "gdrs-paper": ("gdrs.py", []),
    "gdrs-bound3": ("gdrs.py", ["actor.logit_bound=3"]),
    "gdrs-nstep3": ("gdrs.py", ["optim.n_steps=3"]),
    "gdrs-gamma0.99": ("gdrs.py", ["optim.gamma=0.99"]),
    "gdrs-alpha0.01": ("gdrs.py", ["loss.alpha=0.01"]),
    "gdrs-alpha0.2": ("gdrs.py", ["loss.alpha=0.2"]),
    "gdrs-lr1e-4": ("gdrs.py", ["optim.lr_actor=1e-4", "optim.lr_critic=1e-4"]),
    "gdrs-T5": ("gdrs.py", ["actor.denoising_steps=5"]),
    "gdrs-tuned": ("gdrs.py", ["agent=gdrs_tuned"]),
    "sac-mlp-paper": ("gdrs.py", ["actor=mlp"]),
    "sac-mlp-tuned": ("gdrs.py", ["agent=sac_mlp_tuned"]),
    "dqnrs-paper": ("dqn.py", []),
    "dqnrs-tuned": ("dqn.py", ["agent=dqnrs_tuned"]),
    "ppors-paper": ("ppo.py", []),
    "ppors-tuned": ("ppo.py", ["agent=ppors_tuned"]),
}
FIELDS = ("config", "layout_seed", "return", "optimality", "optimality_last3_mean", "optimality_last3_range",
          "optimum", "updates", "wall_s")


def run(name: str, out: Path, episodes: int, population: int, every: int, extra: list[str]) -> None:
    recipe, overrides = ABLATIONS[name]
    run_dir = out / name
    if (run_dir / "member_0" / "eval.json").is_file():
        return
    cmd = [sys.executable, str(ROOT / "recipes" / recipe), f"hydra.run.dir={run_dir}", f"episodes={episodes}",
           f"population={population}", "seed=0", f"eval.every_episodes={every}",
           f"checkpoint.every_episodes={episodes}", "logger.mode=disabled", "eval.optimality=true", *overrides, *extra]
    print(" ".join(cmd[1:]), flush=True)
    subprocess.run(cmd, cwd=ROOT, check=True, env={**os.environ, "WANDB_SILENT": "true"})


def eval_optimality(member_dir: Path) -> list[float]:
    """The member's deterministic evaluations' optimality, in order (its CSVLogger file: step,value lines)."""
    (path,) = member_dir.glob("*/scalars/eval/optimality.csv")
    return [float(line.split(",")[1]) for line in path.read_text().splitlines() if line]


def table(out: Path) -> list[dict]:
    rows = []
    for name in ABLATIONS:
        for member_dir in sorted((out / name).glob("member_*")):
            if not (member_dir / "eval.json").is_file():
                continue
            result = json.loads((member_dir / "eval.json").read_text())
            last = eval_optimality(member_dir)[-3:]
            rows.append({"config": name, "layout_seed": int(member_dir.name.split("_")[1]),
                         "return": result["return"], "optimality": result["optimality"],
                         "optimality_last3_mean": sum(last) / len(last),
                         "optimality_last3_range": max(last) - min(last), "optimum": result["optimum"],
                         "updates": result["updates"], "wall_s": result["wall_s"]})
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "results" / "learning" / "ablation")
    parser.add_argument("--only", nargs="*", default=list(ABLATIONS), choices=list(ABLATIONS))
    parser.add_argument("--episodes", type=int, default=60)
    parser.add_argument("--population", type=int, default=3)
    parser.add_argument("--every", type=int, default=10, help="episodes between two evaluations")
    parser.add_argument("overrides", nargs="*", help="extra recipe overrides for every run")
    args = parser.parse_args()
    for name in args.only:
        run(name, args.out, args.episodes, args.population, args.every, args.overrides)
    rows = table(args.out)
    with (args.out / "ablation.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=FIELDS)
        writer.writeheader()
        writer.writerows(rows)
    for row in rows:
        print(f"{row['config']:16s} layout {row['layout_seed']}  optimality {row['optimality']:.3f}  "
              f"last3 {row['optimality_last3_mean']:.3f} ± {row['optimality_last3_range']:.3f}")


if __name__ == "__main__":
    main()
