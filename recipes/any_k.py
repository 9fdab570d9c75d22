"""One policy for any number of terminals, judged against the optimum across K: results/any_k/'s tables and plot.

    python recipes/any_k.py --judge 4 6 --runs set-k3-5-8 set-k3   # at K no family uses -> results/any_k/extra_k.csv
    python recipes/any_k.py --table    # -> results/any_k/layouts.csv, summary.csv, comparisons.csv, optimality_vs_k.png

Every run under ``results/any_k/<run>/seed_<i>/`` is a set actor cloned by recipes/imitate.py (``actor=set``, its
``imitation.num_gts`` the trained K). ``--judge K ...`` scores each run's policy file, alone and with each slot's
exact allocation (``-exact``: its motions only), with ``centroid`` and ``centroid-exact`` beside it, on the held-out
layouts (env seeds 5000-5009) of the run's scenario at each K, each against its DP optimum (solved and cached).
``--table`` puts those beside the benchmark families' saved scores of the same runs
(``results/benchmark/scores/<family>/any-k-<run>[-exact].csv``), the families' keys' ``centroid`` and
``centroid-exact`` and the MLP cloned on the family's own scenario and K where one exists: one row per (method,
training seed, family, K, layout) with its optimality; the summary per (method, family) has the mean with its 95 % t
interval, the worst layout and the difference from ``centroid-exact`` paired by layout; comparisons.csv has the
``COMPARISONS``, paired by layout; the plot is optimality against K with the trained K marked.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import matplotlib
import torch
import yaml

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from rsma_torchrl.analysis.stats import group_rows, mean_ci, paired_difference  # noqa: E402
from rsma_torchrl.benchmark import FAMILIES, HELD_OUT_SEEDS, SCORES_DIR, answer_key  # noqa: E402
from rsma_torchrl.envs.config import OBSERVATION_FIELDS, ScenarioConfig  # noqa: E402
from rsma_torchrl.experiments.aggregate import read_csv, write_csv  # noqa: E402
from rsma_torchrl.imitation.demonstrations import layouts_env  # noqa: E402
from rsma_torchrl.objectives.policy_file import acting_policy, read_policy  # noqa: E402
from rsma_torchrl.solvers.policies import ExactAllocationPolicy  # noqa: E402
from rsma_torchrl.solvers.references import reference_policy  # noqa: E402
from rsma_torchrl.trainers.evaluation import eval_optima, evaluate, per_episode  # noqa: E402
from rsma_torchrl.trainers.provenance import clean_commit  # noqa: E402

RESULTS = Path(__file__).resolve().parents[1] / "results" / "any_k"
# the MLP cloned on the family's own scenario and K (strict_rate's: 200 layouts of it, saved with the exact allocation)
PER_FAMILY_CLONES = {"default": "cloned-mlp-500", "crowded": "cloned-mlp-500-k5", "strict_rate": "cross-imitation-mlp"}
# (a method, the one it is set against): comparisons.csv has a - b paired by layout on every family both were judged
# on, alone and with the exact allocation (each name + "-exact")
COMPARISONS = (
    ("any-k-families-set-k3-5-8", "any-k-set-k3-5-8"),  # one policy for three scenarios - the one for each scenario
    ("any-k-set-k3-5-8", "any-k-set-k3"),  # the mix of K - K = 3 alone
    ("any-k-set-k3-5-8", "cloned-mlp-500"),  # the set actor - the MLP cloned at K = 3 (500 layouts)
    ("any-k-set-k3-5-8", "cloned-mlp-500-k5"),  # the set actor - the MLP cloned at K = 5 (500 layouts)
    ("any-k-families-set-k3-5-8", "cross-imitation-mlp"),  # - the MLP cloned on strict_rate alone
    ("any-k-families-set-k3-5-8", "cloned-mlp-500"),
    ("any-k-families-set-k3-5-8", "cloned-mlp-500-k5"),
)


def runs() -> dict[str, list[Path]]:
    """Each any-K run's name and its training seeds' directories (those with a policy file)."""
    found: dict[str, list[Path]] = {}
    for policy in sorted(RESULTS.glob("*/seed_*/policy.pt")):
        found.setdefault(policy.parent.parent.name, []).append(policy.parent)
    return found


def trained_k(seed_dir: Path) -> tuple[int, ...]:
    """The K a run was cloned at (its imitation.num_gts, or its env.num_gts alone)."""
    config = yaml.safe_load((seed_dir / "config.yaml").read_text())["config"]
    return tuple(config["imitation"]["num_gts"]) or (config["env"]["num_gts"],)


def scenario_label(scenario: ScenarioConfig) -> str:
    """The name of the benchmark family at K = 3 whose scenario this is, whatever its K (e.g. 'default')."""
    plain = scenario.replace(layout="fixed", num_gts=3, **dict.fromkeys(OBSERVATION_FIELDS, False))
    return next(name for name, fam in FAMILIES.items() if fam.scenario == plain)


def judge(names: list[str], ks: list[int], commit: str) -> Path:
    """``--judge``: the runs ``names`` at each K, beside the centroid and centroid-exact, on the held-out layouts
    of the run's scenario at that K; appended to extra_k.csv (a (method, seed, K) judged again is replaced)."""
    path = RESULTS / "extra_k.csv"
    rows = read_csv(path) if path.is_file() else []
    for run in names:
        for index, seed_dir in enumerate(runs()[run]):
            stored = read_policy(seed_dir / "policy.pt")
            for k in ks:
                scenario = stored["scenario"].replace(num_gts=k)
                family_name = f"{scenario_label(scenario)} K = {k}"
                env = layouts_env(scenario, HELD_OUT_SEEDS)
                plain = layouts_env(scenario.replace(**dict.fromkeys(OBSERVATION_FIELDS, False)), HELD_OUT_SEEDS)
                optima = eval_optima(env)
                policy = acting_policy(stored, env)
                methods = {(f"any-k-{run}", index): (policy, env),
                           (f"any-k-{run}-exact", index): (ExactAllocationPolicy(scenario, policy), env)}
                methods |= {(name, 0): (reference_policy(name, plain), plain)
                            for name in ("centroid", "centroid-exact")}
                for (method, seed), (acting, judged_env) in methods.items():
                    start = time.perf_counter()
                    _, rollout = evaluate(acting, judged_env, optima=optima)
                    decision_ms = 1e3 * (time.perf_counter() - start) / scenario.num_slots
                    values = per_episode(rollout, optima)
                    again = (method, seed, family_name)
                    rows = [r for r in rows if (r["method"], r["training_seed"], r["family"]) != again]
                    rows += [{"method": method, "training_seed": seed, "family": family_name, "num_gts": k,
                              "layout_seed": layout, "optimality": optimality, "optimum": optimum,
                              "decision_ms_batch10": decision_ms, "commit": commit}
                             for layout, optimality, optimum in zip(HELD_OUT_SEEDS, values["optimality"],
                                                                    values["optimum"])]
    write_csv(rows, path)
    return path


def table_rows() -> list[dict]:
    """The any-K runs' saved family scores (every saved score of a policy file under results/any_k/), the families'
    centroid and centroid-exact, the MLPs cloned on a family's own scenario and K, and the ``--judge`` rows: one
    row per (method, training seed, family, K, layout)."""
    rows = []
    for family_name, fam in FAMILIES.items():
        saved = []
        for path in sorted((SCORES_DIR / family_name).glob("*.csv")):
            scored = read_csv(path)
            if scored[0]["policy"].startswith("results/any_k/") or scored[0]["method"].removesuffix("-exact") == \
                    PER_FAMILY_CLONES.get(family_name):
                saved.append(scored)
        if not saved:
            continue
        for scored in saved:
            rows += [{"method": r["method"], "training_seed": 0, "family": family_name, "num_gts": fam.scenario.num_gts,
                      "layout_seed": r["layout"], "optimality": r["optimality"], "optimum": r["optimum"],
                      "training_min": r["training_min"], "commit": r["commit"]} for r in scored]
        key = answer_key(family_name)
        for method in ("centroid", "centroid-exact"):
            commit = key.get("heuristics_commit", {}).get(method, key["commit"])
            rows += [{"method": method, "training_seed": 0, "family": family_name, "num_gts": fam.scenario.num_gts,
                      "layout_seed": layout["seed"], "optimality": value / layout["return"],
                      "optimum": layout["return"], "training_min": 0.0, "commit": commit}
                     for layout, value in zip(key["layouts"], key["heuristics"][method])]
    extra = RESULTS / "extra_k.csv"
    if extra.is_file():
        rows += [{k: v for k, v in r.items() if k != "decision_ms_batch10"} for r in read_csv(extra)]
    return rows


def summary(rows: list[dict]) -> list[dict]:
    """Per (method, family): mean optimality with its 95 % t interval, worst layout, minus centroid-exact paired."""
    out = []
    for (method, family_name), group in group_rows(rows, ["method", "family"]).items():
        stats = mean_ci([100 * r["optimality"] for r in group])
        row = {"method": method, "family": family_name, "num_gts": group[0]["num_gts"], "layouts": stats["n"],
               "mean": stats["mean"], "ci_low": stats["ci_low"], "ci_high": stats["ci_high"],
               "worst": min(100 * r["optimality"] for r in group)}
        if method != "centroid-exact":
            diff = paired_difference([r for r in rows if r["family"] == family_name], "optimality",
                                     {"method": method}, {"method": "centroid-exact"}, pair_on=("layout_seed",))
            row |= {"minus_centroid_exact": 100 * diff["mean"], "minus_centroid_exact_low": 100 * diff["ci_low"],
                    "minus_centroid_exact_high": 100 * diff["ci_high"]}
        out.append(row)
    return out


def comparisons(rows: list[dict]) -> list[dict]:
    """``COMPARISONS``' paired differences (points of each layout's optimum) on every family where both were judged,
    alone and with the exact allocation (centroid-exact is set against both)."""
    out = []
    for first, second in COMPARISONS:
        for suffix in ("", "-exact"):
            a, b = first + suffix, second if second == "centroid-exact" else second + suffix
            for family_name, group in group_rows(rows, ["family"]).items():
                methods = {r["method"] for r in group}
                if a not in methods or b not in methods:
                    continue
                diff = paired_difference(group, "optimality", {"method": a}, {"method": b}, pair_on=("layout_seed",))
                out.append({"method": a, "against": b, "family": family_name[0], "num_gts": group[0]["num_gts"],
                            "layouts": diff["n"], "difference": 100 * diff["mean"], "ci_low": 100 * diff["ci_low"],
                            "ci_high": 100 * diff["ci_high"]})
    return out


def plot(table: list[dict], path: Path) -> None:
    """Mean optimality (95 % CI bars) against K per method, default-scenario families and judged K only, the
    trained K of each any-K run marked."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    default_like = [r for r in table if r["family"] in ("default", "crowded", "crowded10", "crowded20")
                    or r["family"].startswith("default K = ")]
    for method, group in group_rows(default_like, ["method"]).items():
        group = sorted(group, key=lambda r: r["num_gts"])
        ks = [r["num_gts"] for r in group]
        means = [r["mean"] for r in group]
        errors = [[r["mean"] - r["ci_low"] for r in group], [r["ci_high"] - r["mean"] for r in group]]
        ax.errorbar(ks, means, yerr=errors, marker="o", capsize=3, label=method[0])
    for seed_dirs in runs().values():
        for k in trained_k(seed_dirs[0]):
            ax.axvline(k, color="grey", alpha=0.15, lw=6)
    ax.set_xlabel("K (ground terminals); grey: a K some any-K run was trained at")
    ax.set_ylabel("% of each layout's optimum")
    ax.set_title("One policy for any K: the default scenario's held-out layouts 5000-5009")
    ax.legend(fontsize=7, loc="lower left")
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--judge", type=int, nargs="+", default=[], metavar="K", help="judge --runs at these K")
    parser.add_argument("--runs", nargs="+", default=[], help="--judge: the runs (results/any_k/<run>/) judged")
    parser.add_argument("--table", action="store_true", help="write layouts.csv, summary.csv and the plot")
    args = parser.parse_args()
    if not (args.judge or args.table):
        parser.error("give --judge K ... and/or --table")
    torch.set_num_threads(1)
    if args.judge:
        unknown = sorted(set(args.runs) - set(runs())) or ([] if args.runs else ["(none given)"])
        if unknown:
            parser.error(f"--runs {unknown} is invalid: the runs are {sorted(runs())}")
        print(judge(args.runs, args.judge, clean_commit("judging into results/any_k")))
    if args.table:
        rows = table_rows()
        write_csv(rows, RESULTS / "layouts.csv")
        table = summary(rows)
        write_csv(table, RESULTS / "summary.csv")
        write_csv(comparisons(rows), RESULTS / "comparisons.csv")
        plot(table, RESULTS / "optimality_vs_k.png")
        print(RESULTS / "summary.csv")


if __name__ == "__main__":
    main()
