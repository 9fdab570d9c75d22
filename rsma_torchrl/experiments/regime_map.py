"""Where learning pays: the heuristics in % of the exact DP optimum over the scenario space.

The map's runs are one multirun per axis (``figure=regime_map profile=map grid=regime_map/<axis>``, each in
``<root>/<axis>/``): every job evaluates one method (the DP optimum, the centroid, hover and one-step greedy
heuristics) on the layouts of seeds 0..9 at one point of the axis, the other parameters at their defaults; the
corners vary several at once. ``write_regime_map`` reads every axis under the root into one tidy table (a row per
axis, value, method and layout), its summary (mean, 95 % t interval, worst layout) and the figure. The run
directories are not kept, so the table already written is merged in: a point run again replaces its rows, the
others stay as they were.
"""

from __future__ import annotations

import dataclasses
import json
import math
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from rsma_torchrl.analysis.plotting import save_png  # noqa: E402
from rsma_torchrl.analysis.stats import group_rows, mean_ci  # noqa: E402
from rsma_torchrl.envs.config import ScenarioConfig  # noqa: E402
from rsma_torchrl.experiments.aggregate import collect_runs, read_csv, write_csv  # noqa: E402
from rsma_torchrl.experiments.plots import METHOD_LABELS  # noqa: E402

HEURISTICS = ("centroid", "hover", "greedy")
METHODS = ("dp", *HEURISTICS)
CORNERS = "corners"  # the axis whose points vary several parameters at once


def _default(key: str):
    """The ScenarioConfig default of an ``env.<field>`` parameter, as the tidy table writes it."""
    value = {f.name: f.default for f in dataclasses.fields(ScenarioConfig)}[key.removeprefix("env.")]
    return "-".join(f"{v:g}" for v in value) if isinstance(value, tuple) else value


def point_label(row: dict, params: list[str]) -> str:
    """The parameters of a run that differ from the default scenario, ``"env.f_uav=100; ..."`` ("default")."""
    changed = [f"{key.removeprefix('env.')}={row[key]:g}" if isinstance(row[key], float | int)
               else f"{key.removeprefix('env.')}={row[key]}" for key in params
               if key.startswith("env.") and row[key] != _default(key)]
    return "; ".join(changed) or "default"


def _provenance(run: Path) -> dict:
    """The commit the job ran at and whether tracked files differed from it (experiment.json's ``commit`` and
    ``dirty``), None for a job recorded before they were."""
    record = json.loads((run / "experiment.json").read_text())
    return {"commit": record.get("commit"), "dirty": record.get("dirty")}


def _finished_runs(root: Path) -> list[dict]:
    """The runs of every axis directory under ``root`` whose jobs have all finished; an axis still running (or
    stopped) is left out with a warning naming it, so that axes can run side by side."""
    runs = []
    for axis_dir in sorted(p for p in root.iterdir() if p.is_dir()):
        try:
            runs += collect_runs(axis_dir)
        except FileNotFoundError as err:
            warnings.warn(f"regime map: axis {axis_dir.name!r} left out: {err}", stacklevel=2)
    return runs


def map_rows(root: str | Path, params: list[str]) -> list[dict]:
    """The tidy map: one row per (axis, value, method, layout) with optimality, return, eta, wall time and the
    job's commit (its run directory, outside the repository, is not kept)."""
    rows = []
    for run in _finished_runs(Path(root)):
        axis = run["axis"]
        value = point_label(run, params) if axis == CORNERS else run[axis]
        rows.append({"axis": axis, "value": value, "point": point_label(run, params), "method": run["method"],
                     "layout": run["seed"], "optimality": run.get("optimality", math.nan), "return": run["return"],
                     "eta": run["eta"], "wall_s": run["wall_s"], **_provenance(Path(run["run"]))})
    return rows


def _order(row: dict) -> tuple:
    """Axes by name, the corners last; values by their (first) number; methods as METHODS lists them."""
    value = row["value"]
    number = value if isinstance(value, float | int) else float(str(value).split("-")[0]) \
        if str(value).split("-")[0].replace(".", "", 1).isdigit() else math.inf
    return row["axis"] == CORNERS, row["axis"], number, str(value), METHODS.index(row["method"]), row.get("layout", 0)


def map_summary(rows: list[dict]) -> list[dict]:
    """Per (axis, value, method): mean optimality with its 95 % t interval over the layouts, the worst layout, and
    for the DP rows the solve's mean and largest wall time per layout."""
    summary = []
    for (axis, value, method), group in group_rows(rows, ["axis", "value", "method"]).items():
        stats = mean_ci([r["optimality"] for r in group])
        worst = min(group, key=lambda r: r["optimality"])
        summary.append({"axis": axis, "value": value, "method": method, "layouts": stats["n"],
                        "optimality_mean": stats["mean"], "ci_low": stats["ci_low"], "ci_high": stats["ci_high"],
                        "optimality_min": worst["optimality"], "worst_layout": worst["layout"],
                        **({"dp_wall_s_mean": sum(r["wall_s"] for r in group) / len(group),
                            "dp_wall_s_max": max(r["wall_s"] for r in group)} if method == "dp" else {})})
    return summary


def plot_map(summary: list[dict], path: Path) -> None:
    """One panel per axis: each heuristic's mean optimality per value (95 % t interval as error bars) and its
    worst layout (open marker)."""
    axes_rows = group_rows([r for r in summary if r["method"] in HEURISTICS], ["axis"])
    columns = 3
    lines = math.ceil(len(axes_rows) / columns)
    fig, panels = plt.subplots(lines, columns, figsize=(5.2 * columns, 3.6 * lines), squeeze=False)
    colours = {"centroid": "tab:blue", "hover": "tab:orange", "greedy": "tab:green"}
    for panel, ((axis,), group) in zip(panels.flat, axes_rows.items()):
        values = list(dict.fromkeys(r["value"] for r in group))
        for offset, method in zip((-0.15, 0.0, 0.15), HEURISTICS):
            rows = {r["value"]: r for r in group if r["method"] == method}
            xs = [i + offset for i, v in enumerate(values) if v in rows]
            means = [100 * rows[v]["optimality_mean"] for v in values if v in rows]
            errors = [[100 * (rows[v]["optimality_mean"] - rows[v]["ci_low"]) for v in values if v in rows],
                      [100 * (rows[v]["ci_high"] - rows[v]["optimality_mean"]) for v in values if v in rows]]
            panel.errorbar(xs, means, yerr=errors, fmt="o-", color=colours[method], capsize=3,
                           label=METHOD_LABELS.get(method, method))
            panel.plot(xs, [100 * rows[v]["optimality_min"] for v in values if v in rows], "v", mfc="none",
                       color=colours[method])
        panel.set_xticks(range(len(values)))
        panel.set_xticklabels([str(v) for v in values], rotation=20 if axis == CORNERS else 0, fontsize=7)
        panel.set_title(axis.removeprefix("env."), fontsize=9)
        panel.set_ylabel("% of the DP optimum")
        panel.grid(alpha=0.3)
    for panel in list(panels.flat)[len(axes_rows):]:
        panel.set_visible(False)
    panels.flat[0].legend(fontsize=7, loc="lower left")
    fig.suptitle("Where learning pays: each heuristic in % of the exact optimum (mean, 95 % CI; v: worst of 10 "
                 "layouts)", fontsize=10)
    fig.tight_layout()
    save_png(fig, path)
    plt.close(fig)


def merged_rows(new: list[dict], written: list[dict]) -> list[dict]:
    """The new rows, and the rows already written of every (axis, value, method) the new ones do not cover."""
    covered = {(r["axis"], r["value"], r["method"]) for r in new}
    return new + [r for r in written if (r["axis"], r["value"], r["method"]) not in covered]


def write_regime_map(root: str | Path, out_dir: str | Path, params: list[str]) -> dict[str, Path]:
    """``regime_map.csv`` (tidy), ``regime_map_summary.csv`` and ``regime_map.png`` from every axis under ``root``,
    merged with the ``regime_map.csv`` already in ``out_dir``."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = {"runs": out_dir / "regime_map.csv", "summary": out_dir / "regime_map_summary.csv",
             "figure": out_dir / "regime_map.png"}
    written = read_csv(paths["runs"]) if paths["runs"].is_file() else []
    rows = sorted(merged_rows(map_rows(root, params), written), key=_order)
    write_csv(rows, paths["runs"])
    summary = sorted(map_summary(rows), key=_order)
    write_csv(summary, paths["summary"])
    plot_map(read_csv(paths["summary"]), paths["figure"])
    return paths
