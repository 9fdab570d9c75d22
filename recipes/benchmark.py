"""The named benchmark suite (rsma_torchrl.benchmark): solve a family's answer key, or write the suite's table.

    python recipes/benchmark.py --solve default scarce      # -> rsma_torchrl/benchmark_keys/<family>.json
    python recipes/benchmark.py --add-heuristics default    # the heuristics a committed key lacks, scored into it
    python recipes/benchmark.py --table                     # -> results/benchmark/suite.csv, suite_summary.csv
    python recipes/benchmark.py --learners scarce           # -> results/benchmark/learning_scarce{,_summary}.csv
    python recipes/benchmark.py --score scarce --policy centroid-exact      # any policy, scored on a family
    python recipes/benchmark.py --score default --policy results/demonstrations/imitation-mlp-500/seed_0/policy.pt \
        --exact-allocation --save cloned-mlp-500-exact      # -> results/benchmark/scores/default/<name>.csv
    python recipes/benchmark.py --leaderboard               # -> results/benchmark/leaderboard.{csv,md}

``--solve`` solves the exact DP optimum of each held-out layout of the family (cached on disk, about 3 s a layout
for K = 3, 4 s for K = 5 and 4 min for K = 20 at one thread) and scores the training-free heuristics (centroid,
centroid-exact, hover, one-step greedy) against it; the key records the family's fingerprint and the commit.
``--add-heuristics`` scores into a committed key the heuristics it lacks, with the commit that scored them.
``--table`` reads every key into one row per (family, method, layout) with ``optimality``, and its summary (mean,
95 % t interval, worst layout).
``--score`` scores one policy on a family's held-out layouts: a reference policy by name, a training checkpoint or
an imitation run's policy file (trained on the family's scenario), with ``--exact-allocation`` its motions with the
exact allocation; it prints each layout's optimality, the mean with its 95 % t interval and the difference from
``centroid-exact``, paired by layout (from the answer key), and writes them with ``--out``.
``--save NAME`` writes them as a leaderboard entry (from a clean checkout: the rows name its commit).
``--leaderboard`` puts every method on every family into one table: the answer keys' optimum and training-free
baselines, the per-layout agents of ``results/benchmark/learning/<family>/``, the cross-layout policies of
``results/benchmark/cross_layout/<family>/`` and the saved scores of ``results/benchmark/scores/<family>/``: mean
optimality, 95 % t interval, worst layout, the difference from centroid-exact paired by layout, the training cost
and the commit.
``--learners`` puts the per-layout agents trained on a family (``figure=study profile=final family=<name>``, in
``results/benchmark/learning/<name>/``) beside the heuristics and the optimum on the same layouts, paired by layout.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

import torch
import yaml

from rsma_torchrl.analysis.stats import group_rows, mean_ci, paired_difference
from rsma_torchrl.analysis.study import member_evaluations, row_names
from rsma_torchrl.benchmark import (
    ANSWER_KEYS_DIR,
    FAMILIES,
    SCORES_DIR,
    answer_key,
    entry_rows,
    family,
    save_scores,
    score,
    score_kind,
    scored_policy,
    solve_answer_key,
)
from rsma_torchrl.experiments.aggregate import read_csv, write_csv
from rsma_torchrl.solvers import REFERENCE_POLICIES, reference_policy
from rsma_torchrl.trainers.provenance import clean_commit, git_state
from rsma_torchrl.trainers.run_result import RunResult

HEURISTICS = ("centroid", "centroid-exact", "hover", "greedy")  # scored into each key solved from now on
RESULTS = Path(__file__).resolve().parents[1] / "results" / "benchmark"
LEADERBOARD_BASELINES = ("greedy", "centroid-exact", "centroid", "hover")  # beside dp, from every answer key
HEADLINE_CSV = RESULTS.parent / "learning" / "headline.csv"  # the same rows at the default scenario, layouts 0-4


def heuristic_returns(method: str, name: str) -> list[float]:
    """The return of the reference policy ``method`` on each held-out layout of family ``name``."""
    return [row["return"] for row in score(lambda env: reference_policy(method, env), name)]


def solve(name: str) -> Path:
    """Write family ``name``'s answer key: the optima first, then the heuristics' scores against them."""
    commit = clean_commit("solving an answer key")
    ANSWER_KEYS_DIR.mkdir(exist_ok=True)
    path = ANSWER_KEYS_DIR / f"{name}.json"
    key = solve_answer_key(name, commit)
    path.write_text(json.dumps(key, indent=1))
    key["heuristics"] = {method: heuristic_returns(method, name) for method in HEURISTICS}
    path.write_text(json.dumps(key, indent=1))
    return path


def add_heuristics(name: str, commit: str) -> Path:
    """Score the HEURISTICS that family ``name``'s committed key lacks against its optima and add them, each with
    the ``commit`` that scored it (``heuristics_commit``); scores already in the key are never rewritten."""
    path, key = ANSWER_KEYS_DIR / f"{name}.json", answer_key(name)
    for method in HEURISTICS:
        if method not in key["heuristics"]:
            key["heuristics"][method] = heuristic_returns(method, name)
            key.setdefault("heuristics_commit", {})[method] = commit
    path.write_text(json.dumps(key, indent=1))
    return path


def table() -> dict[str, Path]:
    """The suite's tidy table and summary from the committed answer keys."""
    rows = []
    for name in FAMILIES:
        if not (ANSWER_KEYS_DIR / f"{name}.json").is_file():
            continue
        key = answer_key(name)
        for method, returns in {"dp": [layout["return"] for layout in key["layouts"]], **key["heuristics"]}.items():
            for layout, value in zip(key["layouts"], returns):
                rows.append({"family": name, "method": method, "layout": layout["seed"], "return": value,
                             "optimum": layout["return"], "optimality": value / layout["return"],
                             "dp_solve_s": layout["solve_s"], "commit": key["commit"]})
    summary = []
    for (name, method), group in group_rows(rows, ["family", "method"]).items():
        stats = mean_ci([r["optimality"] for r in group])
        summary.append({"family": name, "method": method, "layouts": stats["n"], "optimality_mean": stats["mean"],
                        "ci_low": stats["ci_low"], "ci_high": stats["ci_high"],
                        "optimality_min": min(r["optimality"] for r in group),
                        "dp_solve_s_max": max(r["dp_solve_s"] for r in group)})
    RESULTS.mkdir(parents=True, exist_ok=True)
    paths = {"runs": RESULTS / "suite.csv", "summary": RESULTS / "suite_summary.csv"}
    write_csv(rows, paths["runs"])
    write_csv(summary, paths["summary"])
    return paths


def learners(name: str) -> dict[str, Path]:
    """Family ``name``'s per-layout agents (final evaluations) beside the answer key's optimum and heuristics on the
    layouts they trained on: a tidy table and per method the mean, 95 % t interval, worst layout and the paired
    differences (points) against the centroid and the greedy policy; ``default_minus_centroid`` is the same row's
    margin over the centroid at the default scenario (layouts 0-4, RESULTS.md's first table)."""
    key = answer_key(name)
    layouts = {layout["seed"]: layout for layout in key["layouts"]}
    part = RESULTS / "learning" / name
    rows = []
    for run in member_evaluations(part, row_names(part)):
        optimum = layouts[run["layout_seed"]]["return"]
        if abs(run["optimum"] - optimum) > 1e-5 * abs(optimum):
            raise ValueError(f"{part / run['method']}: layout {run['layout_seed']}'s optimum {run['optimum']} is not "
                             f"the answer key's {optimum}")
        rows.append({"family": name, "method": run["method"], "layout": run["layout_seed"], "return": run["return"],
                     "optimum": optimum, "optimality": run["return"] / optimum, "episodes": run["episodes"],
                     "wall_s": run["wall_s"]})
    trained = sorted({row["layout"] for row in rows})
    rows += cross_layout_rows(name, layouts, trained)
    for method, returns in {"dp": [layout["return"] for layout in key["layouts"]], **key["heuristics"]}.items():
        rows += [{"family": name, "method": method, "layout": layout["seed"], "return": value,
                  "optimum": layout["return"], "optimality": value / layout["return"]}
                 for layout, value in zip(key["layouts"], returns) if layout["seed"] in trained]
    default = {row["method"]: row["minus_centroid"] for row in read_csv(HEADLINE_CSV)}
    summary = []
    for (method,), group in group_rows(rows, ["method"]).items():
        stats = mean_ci([100 * r["optimality"] for r in group])
        entry = {"family": name, "method": method, "layouts": stats["n"], "optimality_mean": stats["mean"],
                 "ci_low": stats["ci_low"], "ci_high": stats["ci_high"],
                 "optimality_min": min(100 * r["optimality"] for r in group),
                 "episodes": max((r.get("episodes", 0) for r in group), default=0),
                 "wall_min": max(r.get("wall_s", 0.0) for r in group) / 60}
        for other in ("centroid", "greedy"):
            diff = paired_difference(rows, "optimality", {"method": method}, {"method": other}, pair_on=("layout",))
            entry |= {f"minus_{other}": 100 * diff["mean"], f"minus_{other}_low": 100 * diff["ci_low"],
                      f"minus_{other}_high": 100 * diff["ci_high"]}
        summary.append(entry | {"default_minus_centroid": default.get(method, math.nan)})
    paths = {"runs": RESULTS / f"learning_{name}.csv", "summary": RESULTS / f"learning_{name}_summary.csv"}
    write_csv(rows, paths["runs"])
    write_csv(summary, paths["summary"])
    return paths


def _commit_of(config_yaml: Path) -> str | None:
    """The commit the run recorded in its config.yaml (its first process's)."""
    return yaml.safe_load(config_yaml.read_text())["processes"][0]["commit"] if config_yaml.is_file() else None


def leaderboard_rows(name: str) -> list[dict]:
    """Every method's rows on family ``name``, one per (method, layout): the key's optimum and baselines, the
    per-layout agents, the cross-layout policies and the saved scores, each with its kind, cost and commit."""
    key = answer_key(name)
    layouts = {layout["seed"]: layout for layout in key["layouts"]}
    commits = key.get("heuristics_commit", {})
    rows = [{"family": name, "method": "dp", "kind": "exact optimum", "layout": seed, "optimality": 1.0,
             "training_min": layout["solve_s"] / 60, "commit": key["commit"]} for seed, layout in layouts.items()]
    for method in LEADERBOARD_BASELINES:
        rows += [{"family": name, "method": method, "kind": "training-free", "layout": seed,
                  "optimality": value / layouts[seed]["return"], "training_min": 0.0,
                  "commit": commits.get(method, key["commit"])}
                 for seed, value in zip(layouts, key["heuristics"][method])]
    part = RESULTS / "learning" / name
    if part.is_dir():
        for run in member_evaluations(part, row_names(part)):
            if run["method"].endswith(("-online", "-kept-policy")):
                continue
            member = part / run["method"] / f"member_{family(name).layout_seeds.index(run['layout_seed'])}"
            rows.append({"family": name, "method": run["method"], "kind": "per-layout RL", "layout": run["layout_seed"],
                         "optimality": run["return"] / layouts[run["layout_seed"]]["return"],
                         "training_min": run["wall_s"] / 60, "commit": _commit_of(member / "config.yaml")})
    for path in sorted((RESULTS / "cross_layout" / name).glob("*/seed_*/eval.json")):
        result = RunResult.read(path)
        for seed, value in zip(result.held_out.seeds, result.held_out["return"]):
            rows.append({"family": name, "method": f"cross-{path.parent.parent.name}", "kind": "one policy (cloned)",
                         "layout": seed, "optimality": value / layouts[seed]["return"],
                         "training_min": result.wall_s / 60, "commit": _commit_of(path.parent / "config.yaml")})
    for path in sorted((SCORES_DIR / name).glob("*.csv")):
        rows += [{"family": name, "method": row["method"], "kind": row["kind"], "layout": row["layout"],
                  "optimality": row["optimality"], "training_min": row["training_min"], "commit": row["commit"]}
                 for row in read_csv(path)]
    return rows


def leaderboard() -> dict[str, Path]:
    """``results/benchmark/leaderboard.csv`` and ``.md``: per family and method, on the method's layouts, the mean
    optimality with its 95 % t interval, the worst layout, the difference from centroid-exact paired by layout
    (points), the training cost (minutes: a DP solve for dp, the training run's wall time for a learner, a
    seed's mean where several) and the commit."""
    table = []
    for name in FAMILIES:
        if not (ANSWER_KEYS_DIR / f"{name}.json").is_file():
            continue
        rows = leaderboard_rows(name)
        for (method,), group in group_rows(rows, ["method"]).items():
            stats = mean_ci([100 * r["optimality"] for r in group])
            diff = paired_difference(rows, "optimality", {"method": method}, {"method": "centroid-exact"},
                                     pair_on=("layout",)) if method != "centroid-exact" else None
            minus = {"minus_centroid_exact": 100 * diff["mean"], "minus_centroid_exact_low": 100 * diff["ci_low"],
                     "minus_centroid_exact_high": 100 * diff["ci_high"]} if diff else {}
            table.append({"family": name, "method": method, "kind": group[0]["kind"], "layouts": stats["n"],
                          "mean": stats["mean"], "ci_low": stats["ci_low"], "ci_high": stats["ci_high"],
                          "worst": min(100 * r["optimality"] for r in group), **minus,
                          "training_min": sum(r["training_min"] for r in group) / len(group),
                          "commit": ",".join(sorted({str(r["commit"])[:7] for r in group}))})
    paths = {"table": RESULTS / "leaderboard.csv", "markdown": RESULTS / "leaderboard.md"}
    write_csv(table, paths["table"])
    paths["markdown"].write_text(leaderboard_markdown(table))
    return paths


def verdict(row: dict) -> str:
    """A leaderboard row against centroid-exact by its paired 95 % interval: above, level or **below**."""
    if row["minus_centroid_exact_low"] > 0:
        return "above"
    return "**below**" if row["minus_centroid_exact_high"] < 0 else "level"


def leaderboard_markdown(table: list[dict]) -> str:
    """The leaderboard as RESULTS.md shows it: one line per (family, method), best first within a family."""
    lines = ["| family | method | kind | layouts | % of the optimum [95 % CI] | worst | minus centroid-exact (paired) "
             "| training |", "|---|---|---|---|---|---|---|---|"]
    for name in dict.fromkeys(r["family"] for r in table):
        for r in sorted((r for r in table if r["family"] == name), key=lambda r: -r["mean"]):
            diff = (f"{r['minus_centroid_exact']:+.1f} [{r['minus_centroid_exact_low']:+.1f}, "
                    f"{r['minus_centroid_exact_high']:+.1f}] {verdict(r)}") if "minus_centroid_exact" in r else ""
            digits = 1 if r["training_min"] < 10 else 0
            cost = "" if r["kind"] == "training-free" else f"{r['training_min']:.{digits}f} min"
            lines.append(f"| {name} | {r['method']} | {r['kind']} | {r['layouts']} | **{r['mean']:.1f}** "
                         f"[{r['ci_low']:.1f}, {r['ci_high']:.1f}] | {r['worst']:.1f} | {diff} | {cost} |")
    return "\n".join(lines) + "\n"


def cross_layout_rows(name: str, layouts: dict[int, dict], trained: list[int]) -> list[dict]:
    """The cross-layout policies of family ``name`` (recipes/imitate.py's runs,
    ``results/benchmark/cross_layout/<name>/<run>/seed_<i>/eval.json``: one policy for every layout, never trained
    on a held-out one) on the layouts the per-layout agents trained on: one row per (run, layout), its return the
    mean over the run's training seeds."""
    returns: dict[tuple[str, int], list[float]] = {}
    for path in sorted((RESULTS / "cross_layout" / name).glob("*/seed_*/eval.json")):
        outcome = RunResult.read(path).held_out
        for seed, value, optimum in zip(outcome.seeds, outcome["return"], outcome["optimum"]):
            if abs(optimum - layouts[seed]["return"]) > 1e-5 * abs(optimum):
                raise ValueError(f"{path}: layout {seed}'s optimum {optimum} is not the answer key's "
                                 f"{layouts[seed]['return']}")
            returns.setdefault((f"cross-{path.parent.parent.name}", seed), []).append(value)
    return [{"family": name, "method": method, "layout": seed, "return": sum(values) / len(values),
             "optimum": layouts[seed]["return"], "optimality": sum(values) / len(values) / layouts[seed]["return"],
             "seeds": len(values)}
            for (method, seed), values in returns.items() if seed in trained]


def training_minutes(spec: str) -> float:
    """What the policy ``spec`` cost to train, from the run that wrote it (its eval.json beside it): 0 for a
    reference policy, NaN where the run left no result."""
    if spec in REFERENCE_POLICIES:
        return 0.0
    result = Path(spec).parent / "eval.json"
    return RunResult.read(result).wall_s / 60 if result.is_file() else math.nan


def score_one(name: str, spec: str, exact_allocation: bool, out: str | None, save: str | None) -> str:
    """``--score``: the policy ``spec`` on family ``name``, one line per layout and the summary."""
    policy, observe = scored_policy(spec, name, exact_allocation)
    scored = [row | {"policy": spec + (" + exact allocation" if exact_allocation else "")}
              for row in score(policy, name, **observe)]
    if save:
        rows = read_csv(save_scores(scored, name, save, score_kind(spec), training_minutes(spec)))
    else:
        rows = entry_rows(scored, name, spec, score_kind(spec), training_minutes(spec), git_state()["commit"])
        if out:
            write_csv(rows, out)
    stats, diff = mean_ci([r["optimality"] for r in rows]), mean_ci([r["minus_centroid_exact"] for r in rows])
    lines = [f"{r['layout']}: {100 * r['optimality']:.1f} % of the optimum" for r in rows]
    lines.append(f"{name}: {100 * stats['mean']:.1f} % [{100 * stats['ci_low']:.1f}, {100 * stats['ci_high']:.1f}] "
                 f"on {stats['n']} layouts, worst {100 * min(r['optimality'] for r in rows):.1f}; minus centroid-exact "
                 f"{100 * diff['mean']:+.1f} [{100 * diff['ci_low']:+.1f}, {100 * diff['ci_high']:+.1f}] points")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--solve", nargs="+", choices=sorted(FAMILIES), default=[])
    parser.add_argument("--add-heuristics", nargs="+", choices=sorted(FAMILIES), default=[])
    parser.add_argument("--table", action="store_true")
    parser.add_argument("--learners", nargs="+", choices=sorted(FAMILIES), default=[])
    parser.add_argument("--score", choices=sorted(FAMILIES), help="score --policy on this family's held-out layouts")
    parser.add_argument("--policy", help=f"a reference policy {REFERENCE_POLICIES}, a checkpoint or a policy file")
    parser.add_argument("--exact-allocation", action="store_true", help="the policy's motions, the exact allocation")
    parser.add_argument("--out", help="--score: write its rows to this CSV")
    parser.add_argument("--save", metavar="NAME", help="--score: save its rows as leaderboard entry NAME")
    parser.add_argument("--leaderboard", action="store_true", help="write results/benchmark/leaderboard.{csv,md}")
    args = parser.parse_args()
    if not (args.solve or args.add_heuristics or args.table or args.learners or args.score or args.leaderboard):
        parser.error("give --solve FAMILY ..., --add-heuristics FAMILY ..., --table, --learners FAMILY ... and/or "
                     "--score FAMILY --policy POLICY")
    if args.score and not args.policy:
        parser.error("--score needs --policy: a reference policy's name, a checkpoint or a policy file")
    torch.set_num_threads(1)
    if args.score:
        try:
            print(score_one(args.score, args.policy, args.exact_allocation, args.out, args.save))
        except ValueError as err:  # an invalid policy, or one trained on another scenario
            parser.exit(2, f"error: {err}\n")
    for name in args.solve:
        print(f"{name}: {solve(name)}")
    if args.add_heuristics:
        commit = clean_commit("scoring into an answer key")  # once: each key scored into dirties the checkout
        for name in args.add_heuristics:
            print(f"{name}: {add_heuristics(name, commit)}")
    if args.table:
        print(table())
    for name in args.learners:
        print(f"{name}: {learners(name)}")
    if args.leaderboard:
        print(leaderboard())


if __name__ == "__main__":
    main()
