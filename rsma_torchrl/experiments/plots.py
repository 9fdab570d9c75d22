"""The figures of the paper's experiments from the tidy tables: metric vs a parameter (mean and 95 % CI
error bars over seeds), training curves (mean and 95 % CI band) and 3D trajectories on one layout."""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rsma_torchrl.analysis.plotting import plot_trajectory, save_png  # noqa: E402
from rsma_torchrl.analysis.stats import group_rows, mean_ci  # noqa: E402

METHOD_LABELS = {
    "gdrs": "GDRS", "ppors": "PPORS", "dqnrs": "DQNRS", "gdrs_random": "GDRS-Random", "gdno": "GDNO (NOMA)",
    "gdfd": "GDFD (FDMA)", "sac_mlp": "SAC, MLP actor", "hover": "hover + full power (ref.)",
    "centroid": "centroid heuristic (ref.)", "dp": "DP optimum (ref.)",
}


def series_label(figure: dict, key: tuple) -> str:
    parts = []
    for column, value in zip(figure["series"], key):
        if column == "method":
            parts.append(METHOD_LABELS.get(value, value))
        else:
            parts.append(f"{figure.get('labels', {}).get(column, column)} = {value:.7g}"
                         if isinstance(value, float | int) else f"{column} = {value}")
    return ", ".join(parts)


def _panels(figure: dict, rows: list[dict]) -> dict:
    column = figure.get("panels")
    return group_rows(rows, [column]) if column else {(): rows}


def _axes(count: int, projection: str | None = None, columns: int = 3):
    """``count`` subplots, up to ``columns`` per row."""
    cols = min(count, columns)
    rows = math.ceil(count / cols)
    fig = plt.figure(figsize=(5.5 * cols, (4.5 if projection is None else 5.5) * rows))
    return fig, [fig.add_subplot(rows, cols, i + 1, projection=projection) for i in range(count)]


def _panel_title(figure: dict, key: tuple) -> str:
    if not key:
        return figure["title"]
    column = figure["panels"]
    return f"{figure['title']}\n{figure.get('labels', {}).get(column, column)} = {key[0]:.7g}"


def _half_widths(stats: list[dict]) -> np.ndarray:
    return np.array([0.0 if math.isnan(s["ci_high"]) else s["ci_high"] - s["mean"] for s in stats])


def paired_by_seed(figure: dict, rows: list[dict]) -> tuple[list[tuple], dict[object, list[float]]]:
    """The series keys in first-seen order and, per seed (one layout), its ``figure.metric`` in each series
    (NaN where that seed has no run of the series): what a grid of one x value compares."""
    groups = group_rows(rows, figure["series"])
    by_seed: dict[object, list[float]] = {}
    for i, series in enumerate(groups.values()):
        for row in series:
            by_seed.setdefault(row["seed"], [math.nan] * len(groups))[i] = row[figure["metric"]]
    return list(groups), by_seed


def _plot_paired(ax, figure: dict, rows: list[dict]) -> None:
    """One column per series: each seed's value as a grey line across the series (pairs by layout), and the
    series' mean with its 95 % CI over seeds."""
    keys, by_seed = paired_by_seed(figure, rows)
    columns = np.arange(len(keys))
    for values in by_seed.values():
        ax.plot(columns, values, color="0.6", lw=0.8, marker=".", zorder=1)
    stats = [mean_ci([v for v in column if not math.isnan(v)]) for column in zip(*by_seed.values())]
    ax.errorbar(columns, [s["mean"] for s in stats], yerr=_half_widths(stats), fmt="o", color="C0", capsize=4,
                zorder=2, label="mean, 95 % CI over seeds; grey: one seed (layout) each")
    ax.set_xticks(columns, [series_label(figure, key) for key in keys], rotation=20, ha="right", fontsize=8)
    ax.set_xlabel(f"{figure['x_label']} = {rows[0][figure['x']]:.7g}")


def plot_sweep(figure: dict, runs: list[dict], path: Path) -> None:
    """Metric vs ``figure.x``: one line per series, mean over seeds with 95 % CI error bars (series shifted
    sideways by 1.2 % of the x range each, so that their bars do not hide one another). A panel with one x
    value shows the series side by side instead, each seed's values joined across them (``_plot_paired``)."""
    panels = _panels(figure, runs)
    fig, axes = _axes(len(panels))
    for ax, (panel, rows) in zip(axes, panels.items()):
        values = [r[figure["x"]] for r in rows]
        if len(set(values)) == 1:
            _plot_paired(ax, figure, rows)
            ax.set_ylabel(figure["y_label"])
            ax.set_title(_panel_title(figure, panel), fontsize=10)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=8)
            continue
        groups = group_rows(rows, figure["series"])
        dodge = 0.012 * (max(values) - min(values))
        for i, (key, series) in enumerate(groups.items()):
            by_x = group_rows(series, [figure["x"]])
            xs = sorted(k[0] for k in by_x)
            stats = [mean_ci([r[figure["metric"]] for r in by_x[(x,)]]) for x in xs]
            shift = (i - (len(groups) - 1) / 2) * dodge
            ax.errorbar([x + shift for x in xs], [s["mean"] for s in stats], yerr=_half_widths(stats), marker="o",
                        capsize=3, label=series_label(figure, key))
        ax.set_xlabel(figure["x_label"])
        ax.set_ylabel(figure["y_label"])
        ax.set_title(_panel_title(figure, panel), fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, title="mean, 95 % CI over seeds", title_fontsize=8)
    fig.tight_layout()
    save_png(fig, path, dpi=120)
    plt.close(fig)


def smooth(values: np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average over up to ``window`` episodes (shorter at the start)."""
    sums = np.cumsum(np.insert(values, 0, 0.0))
    idx = np.arange(1, len(values) + 1)
    lo = np.maximum(idx - window, 0)
    return (sums[idx] - sums[lo]) / (idx - lo)


def plot_curves(figure: dict, runs: list[dict], curves: list[dict], path: Path) -> None:
    """Training ``figure.metric`` per episode (moving average over ``figure.smooth``), mean over seeds with a
    95 % CI band; reference methods as horizontal lines at their evaluation mean with a band. The return is
    drawn in % of each run's DP optimum, with the 100 % line, where every run has one."""
    metric, window = figure["metric"], figure.get("smooth", 1)
    y_label, scale = figure["y_label"], 1.0
    if metric == "return" and curves and all("optimality" in r for r in curves) and all(
            "optimality" in r and not math.isnan(r["optimality"]) for r in runs):
        metric, y_label, scale = "optimality", "training return (% of the DP optimum)", 100.0
    fig, (ax,) = _axes(1)
    colors = (f"C{i}" for i in range(100))
    for key, rows in group_rows(curves, figure["series"]).items():
        per_seed = group_rows(rows, ["seed"])
        length = min(len(r) for r in per_seed.values())
        smoothed = scale * np.stack([smooth(np.array([r[metric] for r in sorted(seed_rows, key=lambda r: r["episode"])]
                                                     [:length]), window) for seed_rows in per_seed.values()])
        episodes = np.arange(1, length + 1)
        stats = [mean_ci(smoothed[:, t]) for t in range(length)]
        mean = np.array([s["mean"] for s in stats])
        color = next(colors)
        ax.plot(episodes, mean, color=color, label=f"{series_label(figure, key)} (n = {len(per_seed)})")
        ax.fill_between(episodes, [s["ci_low"] for s in stats], [s["ci_high"] for s in stats], color=color,
                        alpha=0.2)
    references = [r for r in runs if r["kind"] != "train"]
    for key, rows in group_rows(references, figure["series"]).items():
        s = mean_ci([scale * r[metric] for r in rows])
        color = next(colors)
        ax.axhline(s["mean"], ls="--", lw=1, color=color, label=f"{series_label(figure, key)} (n = {s['n']})")
        if not math.isnan(s["ci_low"]):
            ax.axhspan(s["ci_low"], s["ci_high"], color=color, alpha=0.1)
    if metric == "optimality":
        ax.axhline(100.0, color="k", lw=1, label="DP optimum (100 %)")
    ax.set_xlabel(figure["x_label"])
    ax.set_ylabel(y_label)
    ax.set_title(figure["title"], fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, title="mean, 95 % CI over seeds", title_fontsize=8)
    fig.tight_layout()
    save_png(fig, path, dpi=120)
    plt.close(fig)


def plot_trajectories(figure: dict, runs: list[dict], trajectories: dict[str, dict], path: Path) -> None:
    """One 3D subplot per method: the UAV path of its evaluation episode on the layout of ``figure.seed``
    (``trajectories``: run -> trajectory.json's content)."""
    rows = [r for r in runs if r["seed"] == figure["seed"]]
    if not rows:
        raise ValueError(f"figure.seed={figure['seed']} has no run to draw")
    fig, axes = _axes(len(rows), projection="3d")
    for ax, row in zip(axes, rows):
        title = f"{METHOD_LABELS.get(row['method'], row['method'])}\neta = {row['eta']:.3f} kbit/J"
        plot_trajectory(trajectories[row["run"]], path, title=title, ax=ax)
    fig.tight_layout()
    save_png(fig, path, dpi=110)
    plt.close(fig)


def plot_figure(figure: dict, runs: list[dict], path: str | Path, curves: list[dict] | None = None,
                trajectories: dict[str, dict] | None = None) -> None:
    """Draw the figure of ``figure.kind`` (sweep, curve or trajectory) to ``path``."""
    path = Path(path)
    if figure["kind"] == "sweep":
        plot_sweep(figure, runs, path)
    elif figure["kind"] == "curve":
        plot_curves(figure, runs, curves or [], path)
    elif figure["kind"] == "trajectory":
        plot_trajectories(figure, runs, trajectories or {}, path)
    else:
        raise ValueError(f"figure.kind={figure['kind']!r} is invalid: must be 'sweep', 'curve' or 'trajectory'")
