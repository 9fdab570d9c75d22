"""The learning study's tables: each row's members in % of the DP optimum, paired comparisons, the curves.

A part of the study (``results/learning/<part>/``, or a benchmark family's ``results/benchmark/learning/<family>/``)
holds one directory per row (``recipes/conf/row/``), with ``member_<i>/`` the run on the layout of env seed first + i
(first: the row's env_seed; 0 in the study, 5000 for a family), or the run itself for one layout. ``write_part`` writes
the part's ``runs.csv`` (a row per member: final evaluation, the mean and range of its last three),
``summary.csv`` (per row: mean and worst layout, and paired differences) and ``curves.png``;
``write_headline`` writes RESULTS.md's first table from the final and explore parts. Which rows a table holds, and
what each is compared with, the rows' own YAML says (``row_tables``).
"""

from __future__ import annotations

import csv
import json
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import yaml

from rsma_torchrl.analysis.plotting import plot_optimality_curves
from rsma_torchrl.analysis.row_tables import RowTables
from rsma_torchrl.analysis.stats import mean_ci, paired_difference
from rsma_torchrl.envs.config import OBSERVATION_FIELDS, ScenarioConfig
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.solvers import reference_policy
from rsma_torchrl.trainers.checkpoint import upgrade_config
from rsma_torchrl.trainers.curves import curve
from rsma_torchrl.trainers.evaluation import eval_optima, evaluate
from rsma_torchrl.trainers.run_result import RunResult

FIELDS = ("method", "layout_seed", "return", "optimality", "optimality_last3_mean", "optimality_last3_range",
          "optimum", "episodes", "updates", "wall_s")
SUMMARY_FIELDS = ("method", "n", "optimality_mean", "optimality_min", "last3_range_max", "vs", "diff_mean",
                  "diff_ci_low", "diff_ci_high")
SEED_FIELDS = ("method", "layout_seed", "seeds", "optimality_mean", "optimality_min", "optimality_max",
               "minus_centroid")
ROW_SUFFIX = {"": "", "online_": "-online", "kept_": "-kept-policy"}  # member_evaluations' rows of one run
POLICY_SUFFIX = {None: "", "kept": ROW_SUFFIX["kept_"]}  # a headline entry's policy -> its rows' suffix


def headline_fields(baseline: str) -> tuple[str, ...]:
    """The headline table's columns, its differences against the ``baseline`` row and the centroid."""
    return ("method", "what", "episodes", *(f"layout_{i}" for i in range(5)), "mean", "ci_low", "ci_high",
            *(f"{key}{end}" for key in (minus_key(baseline), "minus_centroid") for end in ("", "_low", "_high")),
            "wall_min")


def minus_key(row: str) -> str:
    """The headline's column of differences against ``row`` (``minus_<row>``, dashes as underscores)."""
    return "minus_" + row.replace("-", "_")


def layout_dirs(row_dir: Path) -> list[Path]:
    """Where a row's runs write, layout i at index i: member_<i>/ of a population, or the row directory
    itself for a single layout."""
    members = sorted(row_dir.glob("member_*"), key=lambda d: int(d.name.split("_")[1]))
    return members or ([row_dir] if (row_dir / "eval.json").is_file() else [])


def layout_of(member_dir: Path, first: int = 0) -> int:
    """The layout (env seed) a run trained on: first + i for member_<i>/, first for a single run's own directory."""
    return first + (int(member_dir.name.split("_")[1]) if member_dir.name.startswith("member_") else 0)


def first_layout(config: dict) -> int:
    """The env seed of a row's first member (its ``env_seed``, else its ``seed``; 0 before it ran)."""
    return config["env_seed"] if config.get("env_seed") is not None else config.get("seed", 0)


def row_names(part_dir: Path) -> list[str]:
    """The rows of a part: its directories holding a run, sorted."""
    return sorted(d.name for d in part_dir.iterdir() if d.is_dir() and layout_dirs(d))


def row_config(row_dir: Path) -> dict:
    """The configuration a row ran with (its config.yaml, else its first member's), in today's layout."""
    for path in (row_dir / "config.yaml", *(d / "config.yaml" for d in layout_dirs(row_dir))):
        if path.is_file():
            return upgrade_config(yaml.safe_load(path.read_text())["config"])
    return {}


def member_evaluations(part_dir: Path, names: Sequence[str]) -> list[dict]:
    """One row per member with an eval.json: its final evaluation and the last three evaluations up to it. A
    run that evaluates a moving average of its actor also gets the row ``<name>-online``: its trained weights; a run
    that keeps its best-evaluated policy (``eval.keep_best``) the row ``<name>-kept-policy``: that policy."""
    rows = []
    for name in names:
        first = first_layout(row_config(part_dir / name))
        for member_dir in layout_dirs(part_dir / name):
            seed = layout_of(member_dir, first)
            if not (member_dir / "eval.json").is_file():
                continue
            result = RunResult.read(member_dir / "eval.json")
            prefixes = ("", *(prefix for prefix in ("online_", "kept_") if f"{prefix}optimality" in result))
            for prefix in prefixes:
                last = [value for episode, value in curve(member_dir, "eval", f"{prefix}optimality")
                        if episode <= result.episodes][-3:]
                rows.append({"method": name + ROW_SUFFIX[prefix], "layout_seed": seed,
                             "return": result[f"{prefix}return"], "optimality": result[f"{prefix}optimality"],
                             "optimality_last3_mean": sum(last) / len(last),
                             "optimality_last3_range": max(last) - min(last), "optimum": result["optimum"],
                             "episodes": result.episodes, "updates": result.updates, "wall_s": result.wall_s})
    return rows


def rows_at_episode(part_dir: Path, names: Sequence[str], episode: int) -> list[dict]:
    """Each member of each row that evaluated at ``episode``, as method '<name>@<episode>': the rows the row
    would have had, trained to ``episode`` only (resume is exact)."""
    rows = []
    for name in names:
        first = first_layout(row_config(part_dir / name))
        for member_dir in layout_dirs(part_dir / name):
            seed = layout_of(member_dir, first)
            points = [p for p in curve(member_dir, "eval", "optimality") if p[0] <= episode]
            if not points or points[-1][0] != episode:
                continue
            last = [value for _, value in points[-3:]]
            rows.append({"method": f"{name}@{episode}", "layout_seed": seed,
                         "return": dict(curve(member_dir, "eval", "return"))[episode],
                         "optimality": points[-1][1], "optimality_last3_mean": sum(last) / len(last),
                         "optimality_last3_range": max(last) - min(last),
                         "optimum": dict(curve(member_dir, "eval", "optimum"))[episode], "episodes": episode})
    return rows


def summary_rows(rows: list[dict], papers: dict[str, str], pairs: Sequence[Sequence[str]] = ()) -> list[dict]:
    """Per row: the mean and minimum optimality over its layouts, the largest range of a layout's last three
    evaluations, and the paired difference (same layout) against its paper configuration (``papers``), the
    centroid heuristic and each of ``pairs``, as a 95 % t interval; comparisons with absent rows are left out."""
    methods = list(dict.fromkeys(r["method"] for r in rows))
    comparisons = [(m, papers[m]) for m in methods if m in papers and m != papers[m] and papers[m] in methods]
    comparisons += [(m, "centroid") for m in methods if m != "centroid"]
    comparisons += [tuple(pair) for pair in pairs if pair[0] in methods and pair[1] in methods]
    out = []
    for method, other in comparisons:
        own = [r for r in rows if r["method"] == method]
        stats = mean_ci([r["optimality"] for r in own])
        diff = paired_difference(rows, "optimality", {"method": method}, {"method": other}, pair_on=("layout_seed",))
        out.append({"method": method, "n": stats["n"], "optimality_mean": stats["mean"],
                    "optimality_min": min(r["optimality"] for r in own),
                    "last3_range_max": max(r["optimality_last3_range"] for r in own), "vs": other,
                    "diff_mean": diff["mean"], "diff_ci_low": diff["ci_low"], "diff_ci_high": diff["ci_high"]})
    return out


def seed_rows(rows: list[dict]) -> list[dict]:
    """Per row with rows ``<name>-seed<s>`` (other training seeds, same layouts) and per layout: the
    optimality's mean, minimum and maximum over the row's seeds, and the mean minus the centroid's."""
    centroid = {r["layout_seed"]: r["optimality"] for r in rows if r["method"] == "centroid"}
    methods = list(dict.fromkeys(r["method"] for r in rows))
    out = []
    for name in methods:
        seeds = [name] + [m for m in methods if re.fullmatch(re.escape(name) + r"-seed\d+", m)]
        if len(seeds) == 1:
            continue
        for layout in sorted({r["layout_seed"] for r in rows if r["method"] == name}):
            values = [r["optimality"] for r in rows if r["method"] in seeds and r["layout_seed"] == layout]
            mean = sum(values) / len(values)
            out.append({"method": f"{name}-seeds", "layout_seed": layout, "seeds": len(values),
                        "optimality_mean": mean, "optimality_min": min(values), "optimality_max": max(values),
                        "minus_centroid": mean - centroid[layout]})
    return out


def part_scenario(part_dir: Path) -> ScenarioConfig:
    """The scenario every row of the part trained on (from their config.yaml; the default before any ran), up to what
    the agent observes (``OBSERVATION_FIELDS``: a row may observe the tasks), which no layout's optimum depends on."""
    scenarios = {json.dumps({k: v for k, v in row_config(part_dir / name).get("env", {}).items()
                             if k not in OBSERVATION_FIELDS}, sort_keys=True) for name in row_names(part_dir)}
    scenarios.discard("{}")
    if len(scenarios) > 1:
        raise ValueError(f"{part_dir} is invalid: its rows trained on {len(scenarios)} different scenarios, "
                         "one allowed")
    return ScenarioConfig.from_dict(json.loads(scenarios.pop())) if scenarios else ScenarioConfig()


def part_layouts(part_dir: Path, layouts: int) -> list[int]:
    """The env seeds of the part's ``layouts`` layouts: from the rows' first member on (0 .. for the study's parts,
    5000 .. for a benchmark family's); the rows must agree."""
    firsts = {first_layout(row_config(part_dir / name)) for name in row_names(part_dir)} or {0}
    if len(firsts) > 1:
        raise ValueError(f"{part_dir} is invalid: its rows start at the layouts of env seeds {sorted(firsts)}, one "
                         "allowed")
    first = firsts.pop()
    return list(range(first, first + layouts))


def centroid_rows(seeds: Sequence[int], cfg: ScenarioConfig) -> list[dict]:
    """The centroid heuristic's deterministic episode on the layout of each env seed, as a fraction of its optimum."""
    rows = []
    for seed in seeds:
        env = RsmaMecEnv(cfg, batch_size=1, seed=seed)
        metrics, _ = evaluate(reference_policy("centroid", env), env, optima=eval_optima(env))
        rows.append({"method": "centroid", "layout_seed": seed, "return": metrics["return"],
                     "optimality": metrics["optimality"], "optimality_last3_mean": metrics["optimality"],
                     "optimality_last3_range": 0.0, "optimum": metrics["optimum"], "episodes": 0, "updates": 0,
                     "wall_s": 0.0})
    return rows


def write_rows(rows: list[dict], path: Path, fields: Sequence[str]) -> None:
    with path.open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=fields, restval="")
        writer.writeheader()
        writer.writerows(rows)


def write_part(part_dir: Path, tables: RowTables, episodes: int, layouts: int, pairs: Sequence[Sequence[str]] = (),
               references: Sequence[str] = ()) -> dict[str, Path]:
    """The part's runs.csv (every member so far, runs in progress with their ``episodes``), summary.csv (the
    rows finished at ``episodes``), seeds.csv (rows with other training seeds) and curves.png; each row is compared
    with its paper configuration (``tables``); ``references`` (beside the part's own in ``tables``) are rows of the
    sibling ``final`` part read at ``episodes`` and compared with every row, paired."""
    references = list(dict.fromkeys([*references, *tables.references_of(part_dir.name)]))
    names = row_names(part_dir)
    configs = {name: row_config(part_dir / name) for name in names}
    papers = {name: tables.paper_of(name, configs[name]) for name in names}
    papers |= {f"{name}-online": papers[name] for name in names}
    final = part_dir.parent / "final"
    reference_rows = rows_at_episode(final, references, episodes) if references else []
    rows = member_evaluations(part_dir, names) + reference_rows + centroid_rows(part_layouts(part_dir, layouts),
                                                                          part_scenario(part_dir))
    methods = {row["method"] for row in rows}
    pairs = [*pairs, *((name, f"{ref}@{episodes}") for name in names for ref in references),
             *((name, f"{name}-online") for name in names if f"{name}-online" in methods)]
    paths = {"runs": part_dir / "runs.csv", "summary": part_dir / "summary.csv", "curves": part_dir / "curves.png"}
    write_rows(rows, paths["runs"], FIELDS)
    finished = [r for r in rows if r["method"] == "centroid" or r["episodes"] == episodes]
    write_rows(summary_rows(finished, papers, pairs), paths["summary"], SUMMARY_FIELDS)
    seeds = seed_rows(finished)
    if seeds:
        paths["seeds"] = part_dir / "seeds.csv"
        write_rows(seeds, paths["seeds"], SEED_FIELDS)
    curves = {name: [curve(d, "eval", "optimality") for d in layout_dirs(part_dir / name)
                     if (d / "eval.json").is_file()] for name in names}
    curves |= {f"{name}-online": [curve(d, "eval", "online_optimality") for d in layout_dirs(part_dir / name)
                                  if (d / "eval.json").is_file()] for name in names if f"{name}-online" in methods}
    for ref in references:
        curves[f"{ref}@{episodes}"] = [[p for p in curve(d, "eval", "optimality") if p[0] <= episodes]
                                       for d in layout_dirs(final / ref)]
    centroid = sum(r["optimality"] for r in rows if r["method"] == "centroid") / layouts
    plot_optimality_curves({k: v for k, v in curves.items() if v}, centroid, paths["curves"],
                           panel_of=lambda name: next(f for f in tables.families if name.startswith(f)),
                           title=f"{part_dir.name}: deterministic evaluations, {layouts} layouts",
                           secondary=lambda name: name.endswith("-online") or "@" in name)
    return paths


@dataclass(frozen=True)
class Headline:
    """RESULTS.md's first table: its members in order (``(method, label, part, policy)``; part None for a member
    that is not a study row), the row every other is compared with (its label), the cloned policy's run and the
    ranking's claims (``(claim, a, b)``: a > b)."""

    members: tuple[tuple[str, str, str | None, str | None], ...]
    baseline: str
    baseline_label: str
    cloned: str
    cloned_run: str
    claims: tuple[tuple[str, str, str], ...]

    @classmethod
    def of(cls, tables: RowTables, beside: Mapping) -> Headline:
        """From the rows' ``headline`` and ``ranking`` entries and the members beside them (tables.yaml's
        ``headline``: the cloned policy, then the centroid last)."""
        cloned = beside["cloned"]
        entries = [(e.order, (e.row + POLICY_SUFFIX[e.get("policy")], e["what"], e["part"], e.get("policy")))
                   for e in tables.table("headline")]
        entries.append((cloned["order"], (cloned["name"], cloned["what"], None, None)))
        members = [member for _, member in sorted(entries)] + [("centroid", beside["centroid"], None, None)]
        baseline = [e for e in tables.table("headline") if e.get("baseline")]
        if len(baseline) != 1:
            raise ValueError(f"the headline's rows are invalid: {len(baseline)} of them are its baseline, one allowed")
        return cls(tuple(members), baseline[0].row, baseline[0]["baseline"], cloned["name"], cloned["run"],
                   tuple((e["claim"], e.row, e["over"]) for e in tables.table("ranking")))


def headline_rows(results: Path, table: Headline) -> list[dict]:
    """The members of the headline's rows (at their final evaluation, whatever its episode: the table shows it;
    a kept policy's rows for an entry with ``policy: kept``), the cloned policy's and the centroid heuristic's
    episodes on layouts 0-4."""
    rows = []
    for method, _, part, policy in table.members:
        if part is not None:
            row = method.removesuffix(POLICY_SUFFIX[policy])
            rows += [r for r in member_evaluations(results / part, (row,))
                     if (r["method"] == method if policy else not r["method"].endswith("-online"))]
    return (rows + cloned_rows(results.parent / table.cloned_run, table.cloned)
            + centroid_rows(range(5), ScenarioConfig()))


def cloned_rows(run: Path, name: str) -> list[dict]:
    """The cloned policy's held-out evaluation (its imitation run's eval.json) on layouts 0-4, one row per layout
    as method ``name``; its wall time the imitation run's, DP solves included."""
    result = RunResult.read(run / "eval.json")
    held_out = result.held_out
    return [{"method": name, "layout_seed": seed, "return": held_out["return"][i],
             "optimality": held_out["optimality"][i], "optimum": held_out["optimum"][i], "episodes": 0,
             "updates": 0, "wall_s": result.wall_s}
            for i, seed in enumerate(held_out.seeds) if seed in range(5)]


def headline(rows: list[dict], table: Headline) -> list[dict]:
    """Each member of the headline in ``rows``, in % of the optimum per layout, the mean with its 95 % t interval,
    the paired differences against the baseline row and the centroid (points), and the wall time of its job
    (minutes; a row trained as several jobs: the longest)."""
    what = {method: label for method, label, _, _ in table.members}
    out = []
    for method in [name for name in what if any(r["method"] == name for r in rows)]:
        own = sorted((r for r in rows if r["method"] == method), key=lambda r: r["layout_seed"])
        stats = mean_ci([100 * r["optimality"] for r in own])
        episodes = sorted({r["episodes"] for r in own})
        entry = {"method": method, "what": what[method],
                 "episodes": "-".join(str(e) for e in (episodes[0], episodes[-1]) if e) if len(episodes) > 1
                 else str(episodes[0] or ""),
                 **{f"layout_{r['layout_seed']}": 100 * r["optimality"] for r in own},
                 "mean": stats["mean"], "ci_low": stats["ci_low"], "ci_high": stats["ci_high"],
                 "wall_min": max(r["wall_s"] for r in own) / 60}
        for other in (table.baseline, "centroid"):
            key = minus_key(other)
            if other != method and any(r["method"] == other for r in rows):
                diff = paired_difference(rows, "optimality", {"method": method}, {"method": other},
                                         pair_on=("layout_seed",))
                entry |= {key: 100 * diff["mean"], f"{key}_low": 100 * diff["ci_low"],
                          f"{key}_high": 100 * diff["ci_high"]}
        out.append(entry)
    return out


def ranking(rows: list[dict], claims: Sequence[tuple[str, str, str]]) -> list[dict]:
    """Each claim (``(claim, a, b)``: a > b) whose two rows are in ``rows``: a - b in points with its 95 % t
    interval, paired by layout, and the verdict: holds (interval above 0), fails (below 0) or not shown (the
    interval holds 0)."""
    methods = {r["method"] for r in rows}
    out = []
    for claim, a, b in claims:
        if a in methods and b in methods:
            diff = paired_difference(rows, "optimality", {"method": a}, {"method": b}, pair_on=("layout_seed",))
            verdict = "holds" if diff["ci_low"] > 0 else "fails" if diff["ci_high"] < 0 else "not shown either way"
            out.append({"claim": claim, "a": a, "b": b, "diff": 100 * diff["mean"], "low": 100 * diff["ci_low"],
                        "high": 100 * diff["ci_high"], "verdict": verdict})
    return out


def headline_markdown(table: list[dict], claims: list[dict], baseline: str, baseline_label: str) -> str:
    """The headline table and the ranking as RESULTS.md shows them."""
    def diff(row, key):
        return f"{row[key]:+.1f} [{row[key + '_low']:+.1f}, {row[key + '_high']:+.1f}]" if key in row else ""

    lines = [f"| agent | episodes | L0 | L1 | L2 | L3 | L4 | mean [95 % CI] | minus {baseline_label} | minus centroid "
             "| wall |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in table:
        layouts = " | ".join(f"{row[f'layout_{i}']:.1f}" if f"layout_{i}" in row else "-" for i in range(5))
        wall = f"{row['wall_min']:.0f} min" if row["wall_min"] else ""
        lines.append(f"| {row['what']} | {row['episodes']} | {layouts} | **{row['mean']:.1f}** [{row['ci_low']:.1f}, "
                     f"{row['ci_high']:.1f}] | {diff(row, minus_key(baseline))} | {diff(row, 'minus_centroid')} "
                     f"| {wall} |")
    lines += ["", "| claim | a - b, points, paired by layout [95 % CI] | verdict |", "|---|---|---|"]
    lines += [f"| {c['claim']} | {c['diff']:+.1f} [{c['low']:+.1f}, {c['high']:+.1f}] | {c['verdict']} |"
              for c in claims]
    return "\n".join(lines) + "\n"


def write_headline(results: Path, table: Headline) -> str:
    """Write ``<results>/headline.csv`` and ``headline.md``; returns the markdown."""
    rows = headline_rows(results, table)
    entries = headline(rows, table)
    write_rows(entries, results / "headline.csv", headline_fields(table.baseline))
    text = headline_markdown(entries, ranking(rows, table.claims), table.baseline, table.baseline_label)
    (results / "headline.md").write_text(text)
    return text
