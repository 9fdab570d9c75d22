"""The deterministic action of trained GDRS populations: one chain run against the policy's mode over N runs.

    python studies/mode_draws_study.py results/learning/final/gdrs-tuned results/learning/final/gdrs-T5
    python studies/mode_draws_study.py results/learning/final/gdrs-tuned --draws 1 16 --noise-seeds 5
    python studies/mode_draws_study.py                 # the report of the rows already in --out
    python studies/mode_draws_study.py --out results/learning/screen/mode_draws.csv \
        --table results/learning/screen/runs.csv --against sac-mlp-paper@200 gdrs-T5-scale

For every member of each run directory (its checkpoint, so only where checkpoints survive) this evaluates the
run's own deterministic episodes with ``eval.mode_draws`` = each N of ``--draws`` (1: the argmax of one chain
run, as the runs were evaluated in training; N > 1: the per-branch mode of the policy over N runs) and the
chain's noise from ``actor.eval_seed`` + 0 .. ``--noise-seeds`` - 1. It writes one row per (run, layout, N,
noise seed) to ``--out`` (method, layout_seed, episodes, draws, noise_seed, return, optimality; the rows
of other runs, and of the same run at other episodes, are kept) and prints,
per run and N, the optimality of noise seed 0 per layout, the mean over the noise seeds, and the differences
paired by layout against the runs named by ``--against``: another run of ``--out`` at the same N and noise
seed, else that method's rows of ``--table`` (e.g. the MLP actor and the centroid heuristic of the final
table's runs.csv).
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
from pathlib import Path

import torch

from rsma_torchrl.analysis.diagnosis import member_runs
from rsma_torchrl.analysis.stats import paired_difference
from rsma_torchrl.trainers.builders import make_agent, make_env, make_eval_env
from rsma_torchrl.trainers.evaluation import eval_optima, evaluate
from rsma_torchrl.trainers.training_config import TrainingConfig

FIELDS = ("method", "layout_seed", "episodes", "draws", "noise_seed", "return", "optimality")


def member_rows(method: str, checkpoint: dict, draws: list[int], noise_seeds: int) -> list[dict]:
    """One member's evaluations at every number of draws and noise seed, on the run's own eval envs."""
    config = TrainingConfig.of(checkpoint["config"])
    env = make_eval_env(config)
    optima = eval_optima(env)
    rows = []
    for n in draws:
        config = config.replace(eval=dataclasses.replace(config.eval, mode_draws=n))
        agent = make_agent(config, make_env(config, 1, config.effective_env_seed))
        agent.load_weights(checkpoint["agent_state"])
        base = agent.evaluation.noise_seed
        for offset in range(noise_seeds):
            metrics = evaluate(agent.evaluation.with_noise_seed(base + offset), env, optima=optima)[0]
            rows.append({"method": method, "layout_seed": config.effective_env_seed,
                         "episodes": checkpoint["counters"]["episodes"], "draws": n, "noise_seed": base + offset,
                         "return": metrics["return"],
                         "optimality": metrics["optimality"]})
    return rows


def report(rows: list[dict], pool: list[dict], table: Path, against: list[str]) -> None:
    """Per run, episode and number of draws of ``rows``: noise seed 0 per layout, the mean over noise seeds, and
    the pairs (with the latest episode of a run of ``pool``, every row of --out, or with ``table``'s rows)."""
    reference = [{"method": r["method"], "seed": int(r["layout_seed"]), "optimality": float(r["optimality"])}
                 for r in csv.DictReader(table.open())] if table.is_file() else []
    latest = {}
    for r in pool:
        latest[r["method"]] = max(latest.get(r["method"], 0), r["episodes"])
    for method, episodes in dict.fromkeys((r["method"], r["episodes"]) for r in rows):
        for n in dict.fromkeys(r["draws"] for r in rows if (r["method"], r["episodes"]) == (method, episodes)):
            mine = [r for r in rows if (r["method"], r["episodes"], r["draws"]) == (method, episodes, n)]
            first = min(r["noise_seed"] for r in mine)
            seed0 = [{"method": "this", "seed": r["layout_seed"], "optimality": r["optimality"]}
                     for r in mine if r["noise_seed"] == first]
            per_layout = " / ".join(f"{100 * r['optimality']:.1f}" for r in seed0)
            mean = sum(r["optimality"] for r in seed0) / len(seed0)
            noise_mean = sum(r["optimality"] for r in mine) / len(mine)
            pairs = []
            for name in against:
                # another run of --out at the same draws and noise seed, else the table's row of that name
                other = [{"method": name, "seed": r["layout_seed"], "optimality": r["optimality"]} for r in pool
                         if (r["method"], r["episodes"], r["draws"], r["noise_seed"]) == (name, latest.get(name), n,
                                                                                          first)]
                label = f"{name}@{latest.get(name)} (mode_draws={n})"
                if not other:
                    other, label = [r for r in reference if r["method"] == name], name
                if not other or name == method:
                    continue
                d = {k: 100 * v for k, v in paired_difference(seed0 + other, "optimality", {"method": "this"},
                                                               {"method": name}).items()}
                pairs.append(f"minus {label} {d['mean']:+.1f} [{d['ci_low']:+.1f}, {d['ci_high']:+.1f}]")
            print(f"{method} @{episodes}, mode_draws={n}: {per_layout} %, mean {100 * mean:.1f} %, over "
                  f"{len(mine) // len(seed0)} noise seeds {100 * noise_mean:.1f} %; " + "; ".join(pairs))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("runs", type=Path, nargs="*", help="GDRS run directories (a population's, or a single run's)")
    parser.add_argument("--draws", type=int, nargs="+", default=[1, 4, 16, 64])
    parser.add_argument("--noise-seeds", type=int, default=5)
    parser.add_argument("--out", type=Path, default=Path("results/learning/final/mode_draws.csv"))
    parser.add_argument("--table", type=Path, default=Path("results/learning/final/runs.csv"))
    parser.add_argument("--against", nargs="*", default=["sac-mlp-paper", "centroid"])
    args = parser.parse_args()
    if any(n < 1 for n in args.draws) or args.noise_seeds < 1:
        raise SystemExit(f"--draws {args.draws} / --noise-seeds {args.noise_seeds} are invalid: must be >= 1")
    torch.set_num_threads(1)
    if not args.runs:  # print the report of what --out already holds
        rows = read_rows(args.out)
        report(rows, rows, args.table, args.against)
        return
    rows = []
    for run in args.runs:
        for member in member_runs(run):
            rows += member_rows(run.name, member.checkpoint, args.draws, args.noise_seeds)
    done = {(row["method"], row["episodes"]) for row in rows}
    kept = [row for row in read_rows(args.out) if (row["method"], row["episodes"]) not in done] \
        if args.out.is_file() else []
    with args.out.open("w", newline="") as f:
        writer = csv.DictWriter(f, FIELDS)
        writer.writeheader()
        writer.writerows(kept + rows)
    report(rows, kept + rows, args.table, args.against)


def read_rows(path: Path) -> list[dict]:
    """The rows of an earlier ``--out``, typed as this script writes them."""
    kinds = {"layout_seed": int, "episodes": int, "draws": int, "noise_seed": int, "return": float,
             "optimality": float}
    return [{key: kinds.get(key, str)(value) for key, value in row.items()} for row in csv.DictReader(path.open())]


if __name__ == "__main__":
    main()
