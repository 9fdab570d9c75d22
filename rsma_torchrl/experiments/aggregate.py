"""Read a figure's runs (experiment.json, eval.json, curves.csv; never wandb) into tidy tables,
summarise them over seeds and draw the figure."""

from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path

from rsma_torchrl.analysis.stats import summarize
from rsma_torchrl.experiments.plots import plot_figure
from rsma_torchrl.trainers.curves import curve
from rsma_torchrl.trainers.run_result import RunResult

METRICS = ("return", "eta", "energy", "processed", "c2_satisfied", "violations")
OPTIONAL_METRICS = ("optimality",)  # where the run's evaluation had a DP optimum (eval.optimality)
RUN_COLUMNS = ("figure", "profile", "method", "kind", "seed")


def run_dirs(sweep_dir: str | Path) -> list[Path]:
    """The job directories under a multirun sweep directory (those holding experiment.json), in job order."""
    dirs = [p.parent for p in Path(sweep_dir).rglob("experiment.json")]
    if not dirs:
        raise FileNotFoundError(f"no experiment.json under {sweep_dir}: is it a sweep directory of "
                                "recipes/experiments.py?")
    return sorted(dirs, key=lambda p: (len(p.parts), int(p.name) if p.name.isdigit() else p.name))


def _read_json(path: Path) -> dict:
    _check_finished(path)
    return json.loads(path.read_text())


def _read_result(path: Path) -> RunResult:
    _check_finished(path)
    return RunResult.read(path)


def _check_finished(path: Path) -> None:
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: the job in {path.parent} did not finish")


def flat_params(params: dict) -> dict:
    """Scalar parameters as they are; a [low, high] range as ``"low-high"`` plus its midpoint ``<key>_mid``."""
    flat = {}
    for key, value in params.items():
        if isinstance(value, list):
            flat[key] = "-".join(f"{v:g}" for v in value)
            flat[f"{key}_mid"] = sum(value) / len(value)
        else:
            flat[key] = value
    return flat


def collect_runs(sweep_dir: str | Path) -> list[dict]:
    """The tidy run table: one row per job with its method, parameters, seed, final metrics and wall time."""
    rows = []
    for run in run_dirs(sweep_dir):
        record, result = _read_json(run / "experiment.json"), _read_result(run / "eval.json")
        rows.append({**{k: record[k] for k in RUN_COLUMNS}, **flat_params(record["params"]),
                     **{m: result[m] for m in METRICS}, **{m: result[m] for m in OPTIONAL_METRICS if m in result},
                     "wall_s": result.wall_s, "run": os.path.relpath(run)})
    return rows


def collect_curves(sweep_dir: str | Path, metric: str = "return") -> list[dict]:
    """The training curves of the trained runs: one row per (run, episode) from curves.csv's train rows; for
    the return of a run whose evaluation had a DP optimum, also ``optimality`` (return / that optimum)."""
    rows = []
    for run in run_dirs(sweep_dir):
        record = _read_json(run / "experiment.json")
        if record["kind"] != "train":
            continue
        optimum = _read_result(run / "eval.json").get("optimum") if metric == "return" else None
        for step, value in curve(run, "train", metric):
            rows.append({**{k: record[k] for k in RUN_COLUMNS}, **flat_params(record["params"]),
                         "episode": step, metric: value, **({"optimality": value / optimum} if optimum else {})})
    return rows


def write_csv(rows: list[dict], path: str | Path) -> None:
    """Rows as CSV, the union of their keys as columns (NaN written as an empty cell)."""
    columns = list(dict.fromkeys(key for row in rows for key in row))
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=columns)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: "" if isinstance(v, float) and math.isnan(v) else v for k, v in row.items()})


def read_csv(path: str | Path) -> list[dict]:
    """A table written by write_csv, numbers parsed back (empty cells as NaN)."""
    def parse(value: str):
        if value == "":
            return math.nan
        for kind in (int, float):
            try:
                return kind(value)
            except ValueError:
                pass
        return value

    with open(path, newline="") as f:
        return [{k: parse(v) for k, v in row.items()} for row in csv.DictReader(f)]


def aggregate(sweep_dir: str | Path, out_dir: str | Path, figure: dict) -> dict[str, Path]:
    """Write ``<figure>.csv`` (runs), ``<figure>_summary.csv`` (mean and 95 % CI over seeds),
    ``<figure>_curves.csv`` for curve figures, ``<figure>_trajectories.json`` (run -> path) for trajectory
    figures, and ``<figure>.png``; returns their paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    name = figure["name"]
    runs = collect_runs(sweep_dir)
    groups = ["method", *[p for p in figure["params"] if p != "seed"]]
    metrics = [*METRICS, *(m for m in OPTIONAL_METRICS if all(m in run for run in runs))]
    summary = [row for metric in metrics for row in summarize(runs, groups, metric)]
    paths = {"runs": out_dir / f"{name}.csv", "summary": out_dir / f"{name}_summary.csv",
             "figure": out_dir / f"{name}.png"}
    write_csv(runs, paths["runs"])
    write_csv(summary, paths["summary"])
    curves = trajectories = None
    if figure["kind"] == "curve":
        curves = collect_curves(sweep_dir, figure["metric"])
        paths["curves"] = out_dir / f"{name}_curves.csv"
        write_csv(curves, paths["curves"])
    if figure["kind"] == "trajectory":
        trajectories = {row["run"]: {"method": row["method"], "seed": row["seed"],
                                     **_read_json(Path(row["run"]) / "trajectory.json")}
                        for row in runs if row["seed"] == figure["seed"]}
        paths["trajectories"] = out_dir / f"{name}_trajectories.json"
        paths["trajectories"].write_text(json.dumps(trajectories))
    plot_figure(figure, runs, paths["figure"], curves, trajectories)
    return paths
