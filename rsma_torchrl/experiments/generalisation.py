"""One policy for every layout, judged on held-out layouts: the tables and the figure of ``figure=generalisation``.

A part (``results/generalisation/<profile>/``) holds one directory per method: a population of cross-layout
runs (``member_<i>/``: training seed i), or a reference policy's single evaluation, each ``eval.json`` with
``held_out``: the seed, return, eta, optimum and optimality of every held-out layout. The per-layout runs of
the same agent (``results/learning/<part>/<row>/member_<i>/``: trained on layout i alone) are read beside them.
``write_generalisation`` writes ``layouts.csv`` (a row per method, training seed and layout), ``summary.csv``
(per method: mean over layouts of the mean over seeds, 95 % t intervals over layouts and seeds, worst layout,
each seed's mean), ``comparisons.csv`` (paired by layout), ``summary.md`` (RESULTS.md's table) and
``held_out.png``.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from rsma_torchrl.analysis.plotting import save_png  # noqa: E402
from rsma_torchrl.analysis.stats import mean_ci  # noqa: E402
from rsma_torchrl.experiments.aggregate import write_csv  # noqa: E402
from rsma_torchrl.trainers.run_result import RunResult  # noqa: E402

PER_LAYOUT = "-per-layout"  # the suffix of a method's per-layout runs (trained on the layout they are scored on)


def run_dirs(method_dir: Path) -> list[Path]:
    """A method's runs: member_<i>/ of a population in order, or the method directory itself."""
    members = sorted(method_dir.glob("member_*"), key=lambda d: int(d.name.split("_")[1]))
    return members or [method_dir]


def held_out_rows(part_dir: Path) -> list[dict]:
    """One row per (method, training seed, held-out layout) of a part's runs."""
    rows = []
    for method_dir in sorted(d for d in part_dir.iterdir() if d.is_dir()):
        for seed, run in enumerate(run_dirs(method_dir)):
            path = run / "eval.json"
            if not path.is_file():
                continue
            result = RunResult.read(path)
            held = result.held_out
            for i, layout in enumerate(held.seeds):
                rows.append({"method": method_dir.name, "seed": seed, "layout_seed": layout,
                             "return": held["return"][i], "eta": held["eta"][i], "optimum": held["optimum"][i],
                             "optimality": held["optimality"][i], "episodes": result.episodes or 0})
    return rows


def per_layout_rows(learning: Path, per_layout: Mapping[str, str]) -> list[dict]:
    """The per-layout runs of each method (``per_layout``: method -> ``<part>/<row>`` under ``learning``):
    member i was trained and evaluated on the fixed layout of seed i. A missing row is reported and left out."""
    rows = []
    for method, row in per_layout.items():
        if not (learning / row).is_dir():
            warnings.warn(f"{learning / row} not found: {method}'s per-layout runs are left out of the comparison",
                          stacklevel=2)
            continue
        for layout, run in enumerate(run_dirs(learning / row)):
            result = RunResult.read(run / "eval.json")
            rows.append({"method": method + PER_LAYOUT, "seed": 0, "layout_seed": layout, "return": result["return"],
                         "eta": result["eta"], "optimum": result["optimum"], "optimality": result["optimality"],
                         "episodes": result.episodes})
    return rows


def seed_means(rows: list[dict], method: str) -> dict[int, float]:
    """Layout -> the mean optimality over the method's training seeds."""
    by_layout: dict[int, list[float]] = {}
    for row in rows:
        if row["method"] == method:
            by_layout.setdefault(row["layout_seed"], []).append(row["optimality"])
    return {layout: sum(values) / len(values) for layout, values in sorted(by_layout.items())}


def summary(rows: list[dict]) -> list[dict]:
    """Per method: layouts, seeds, the mean over layouts of the seed mean with its 95 % t interval over layouts
    and over the training seeds (of each seed's mean), the worst layout of the seed mean, the worst (seed,
    layout), and each seed's mean over the layouts."""
    out = []
    for method in dict.fromkeys(row["method"] for row in rows):
        means = seed_means(rows, method)
        own = [row for row in rows if row["method"] == method]
        seeds = sorted({row["seed"] for row in own})
        per_seed = [sum(r["optimality"] for r in own if r["seed"] == s) / sum(r["seed"] == s for r in own)
                    for s in seeds]
        stats, over_seeds = mean_ci(list(means.values())), mean_ci(per_seed)
        worst = min(means, key=means.get)
        out.append({"method": method, "layouts": len(means), "seeds": len(seeds), "mean": stats["mean"],
                    "ci_low": stats["ci_low"], "ci_high": stats["ci_high"], "seeds_ci_low": over_seeds["ci_low"],
                    "seeds_ci_high": over_seeds["ci_high"], "worst": means[worst],
                    "worst_layout": worst, "worst_run": min(r["optimality"] for r in own),
                    "seed_means": " ".join(f"{value:.4f}" for value in per_seed),
                    "episodes": max(r["episodes"] for r in own)})
    return out


def compare(rows: list[dict], a: str, b: str) -> dict | None:
    """a - b in optimality over the layouts both have (each the mean over its seeds), with its 95 % t interval."""
    left, right = seed_means(rows, a), seed_means(rows, b)
    shared = sorted(set(left) & set(right))
    if not shared:
        return None
    stats = mean_ci([left[k] - right[k] for k in shared])
    return {"a": a, "b": b, "layouts": len(shared), "diff_mean": stats["mean"], "ci_low": stats["ci_low"],
            "ci_high": stats["ci_high"]}


def comparisons(rows: list[dict], reference: str = "centroid") -> list[dict]:
    """Paired by layout: each cross-layout method against the reference heuristic and against its own
    per-layout runs; every pair of cross-layout methods; and the per-layout runs against each other."""
    methods = list(dict.fromkeys(row["method"] for row in rows))
    learned = [m for m in methods if m != reference and not m.endswith(PER_LAYOUT)]
    pairs = [(m, reference) for m in learned] + [(m, m + PER_LAYOUT) for m in learned if m + PER_LAYOUT in methods]
    pairs += [(a, b) for i, a in enumerate(learned) for b in learned[i + 1:]]
    local = [m for m in methods if m.endswith(PER_LAYOUT)]
    pairs += [(a, b) for i, a in enumerate(local) for b in local[i + 1:]]
    return [result for a, b in pairs if (result := compare(rows, a, b)) is not None]


def summary_markdown(table: list[dict], pairs: list[dict], reference: str = "centroid") -> str:
    """RESULTS.md's table: per method the mean over the held-out layouts (95 % t interval over layouts, and over
    the training seeds), each seed's mean, the worst layout, and the paired differences to the reference and to
    the method's per-layout runs, in % of the optimum and points."""
    by_pair = {(p["a"], p["b"]): p for p in pairs}

    def diff(a: str, b: str) -> str:
        p = by_pair.get((a, b))
        return "" if p is None else (f"{100 * p['diff_mean']:+.1f} [{100 * p['ci_low']:+.1f}, "
                                     f"{100 * p['ci_high']:+.1f}] (n = {p['layouts']})")

    lines = ["| method | layouts | seeds | mean [95 % CI over layouts] | [95 % CI over seeds] | each seed "
             f"| worst layout | minus {reference} | minus its per-layout runs |", "|---" * 9 + "|"]
    for row in table:
        seeds = "" if row["seeds"] < 2 else f"[{100 * row['seeds_ci_low']:.1f}, {100 * row['seeds_ci_high']:.1f}]"
        each = " / ".join(f"{100 * float(v):.1f}" for v in row["seed_means"].split()) if row["seeds"] > 1 else ""
        interval = "" if row["layouts"] < 2 else f" [{100 * row['ci_low']:.1f}, {100 * row['ci_high']:.1f}]"
        lines.append(f"| {row['method']} | {row['layouts']} | {row['seeds']} | **{100 * row['mean']:.1f}**{interval} "
                     f"| {seeds} | {each} | {100 * row['worst']:.1f} (L{row['worst_layout']}) "
                     f"| {diff(row['method'], reference)} | {diff(row['method'], row['method'] + PER_LAYOUT)} |")
    return "\n".join(lines) + "\n"


def plot_held_out(rows: list[dict], path: Path, title: str) -> None:
    """Each method's optimality on every held-out layout (the mean over its seeds; each seed faint)."""
    methods = list(dict.fromkeys(row["method"] for row in rows))
    fig, ax = plt.subplots(figsize=(1.8 + 1.5 * len(methods), 4.2))
    for x, method in enumerate(methods):
        own = [row for row in rows if row["method"] == method]
        ax.scatter([x + 0.12] * len(own), [100 * r["optimality"] for r in own], s=8, color="0.7", zorder=1)
        means = seed_means(rows, method)
        ax.scatter([x] * len(means), [100 * v for v in means.values()], s=18, zorder=2)
        ax.hlines(100 * sum(means.values()) / len(means), x - 0.3, x + 0.3, color="k", zorder=3)
    ax.set_xticks(range(len(methods)), methods, rotation=20, ha="right")
    ax.set_ylabel("return, % of the layout's DP optimum")
    ax.set_title(title, fontsize=9)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    save_png(fig, path)
    plt.close(fig)


def write_generalisation(part_dir: Path, learning: Path, per_layout: Mapping[str, str],
                         title: str = "held-out layouts") -> dict[str, Path]:
    """The part's layouts.csv, summary.csv, comparisons.csv and held_out.png (module docstring)."""
    return write_held_out_tables(held_out_rows(part_dir) + per_layout_rows(learning, per_layout), part_dir, title)


def write_held_out_tables(rows: list[dict], out_dir: Path, title: str) -> dict[str, Path]:
    """``out_dir``'s layouts.csv, summary.csv, comparisons.csv, summary.md and held_out.png of held-out rows."""
    paths = {name: out_dir / f"{name}.csv" for name in ("layouts", "summary", "comparisons")}
    write_csv(rows, paths["layouts"])
    table, pairs = summary(rows), comparisons(rows)
    write_csv(table, paths["summary"])
    write_csv(pairs, paths["comparisons"])
    paths["markdown"] = out_dir / "summary.md"
    paths["markdown"].write_text(summary_markdown(table, pairs))
    paths["figure"] = out_dir / "held_out.png"
    plot_held_out(rows, paths["figure"], title)
    return paths
