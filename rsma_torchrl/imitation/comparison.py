"""One policy learned from the optimum against the cross-layout RL policies and the centroid heuristic, on the same
held-out layouts, paired by layout: ``results/demonstrations/``'s tables and figure.

An imitation run's directory (``recipes/imitate.py``) has ``eval.json`` with ``stages``: the held-out evaluation per
layout after cloning (``<name>-bc``) and after every DAgger round (the last: ``<name>-dagger``); where its policy.pt
is committed, that policy's motions with the exact allocation are ``<name>-dagger-exact``, beside the training-free
``centroid-exact``. The other methods' rows are read from the generalisation part's ``layouts.csv``
(``results/generalisation/<part>/``), whose held-out layouts are the same fixed layouts of seeds 0-19. The tables are
those of ``experiments.generalisation``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import torch
import yaml

from rsma_torchrl.analysis.stats import mean_ci, paired_difference
from rsma_torchrl.analysis.study import layout_dirs, layout_of
from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.experiments.aggregate import read_csv
from rsma_torchrl.experiments.generalisation import write_held_out_tables
from rsma_torchrl.imitation.demonstrations import layout_policies, layouts_env
from rsma_torchrl.objectives.policy_file import acting_policy, read_policy
from rsma_torchrl.solvers.policies import ExactAllocationPolicy
from rsma_torchrl.trainers.curves import curve
from rsma_torchrl.trainers.evaluation import evaluate, per_episode
from rsma_torchrl.trainers.run_result import RunResult

BUDGETS = (25, 50, 100, 500)  # episodes at which a warm start is compared with the same agent from scratch


def imitation_rows(name: str, seed_dirs: Sequence[Path]) -> list[dict]:
    """One row per (stage, training seed, held-out layout) of an imitation method's runs (one per training seed)."""
    rows = []
    for seed, run in enumerate(seed_dirs):
        result = RunResult.read(run / "eval.json")
        imitation = result.imitation
        stages = {"bc": imitation.stages[0], "dagger": imitation.kept}  # dagger: the stage the run kept
        for stage, held in stages.items():
            for i, layout in enumerate(result.held_out.seeds):
                rows.append({"method": f"{name}-{stage}", "seed": seed, "layout_seed": layout,
                             "return": held.values["return"][i], "eta": held.values["eta"][i],
                             "optimum": held.values["optimum"][i], "optimality": held.values["optimality"][i],
                             "episodes": 0, "gradient_steps": held.steps, "dp_solves": imitation.dp_solves,
                             "wall_s": result.wall_s})
    return rows


def exact_allocation_rows(name: str, seed_dirs: Sequence[Path]) -> list[dict]:
    """Each imitation run's kept policy (its policy.pt, where committed) with the exact allocation, method
    ``<name>-dagger-exact``: the policy's motions, each slot's offloading and powers solved exactly where they lead,
    on the run's held-out layouts against the same optima."""
    rows = []
    for seed, run in enumerate(seed_dirs):
        if not (run / "policy.pt").is_file():
            continue
        result, stored = RunResult.read(run / "eval.json"), read_policy(run / "policy.pt")
        env = layouts_env(stored["scenario"], result.held_out.seeds)
        optimum = torch.tensor(result.held_out["optimum"], dtype=torch.float64)
        _, rollout = evaluate(ExactAllocationPolicy(env.config, acting_policy(stored, env)), env, optima=optimum)
        held = per_episode(rollout, optimum)
        rows += [{"method": f"{name}-dagger-exact", "seed": seed, "layout_seed": layout, "return": held["return"][i],
                  "eta": held["eta"][i], "optimum": held["optimum"][i], "optimality": held["optimality"][i],
                  "episodes": 0, "gradient_steps": result.imitation.gradient_steps,
                  "dp_solves": result.imitation.dp_solves, "wall_s": result.wall_s}
                 for i, layout in enumerate(result.held_out.seeds)]
    return rows


def reference_rows(name: str, scenario: ScenarioConfig, seeds: Sequence[int], optima: Sequence[float]) -> list[dict]:
    """The training-free policy ``name`` ('centroid', ...) on the fixed layouts of ``seeds``, one row per layout in
    % of its optimum (``optima``, the imitation run's): the heuristic's rows of a scenario with no generalisation
    part (K = 5)."""
    env = layouts_env(scenario, seeds)
    optimum = torch.tensor(list(optima), dtype=torch.float64)
    _, rollout = evaluate(layout_policies(name, scenario, seeds), env, optima=optimum)
    held = per_episode(rollout, optimum)
    return [{"method": name, "seed": 0, "layout_seed": seed, "return": held["return"][i], "eta": held["eta"][i],
             "optimum": held["optimum"][i], "optimality": held["optimality"][i], "episodes": 0}
            for i, seed in enumerate(seeds)]


def write_scenario_comparison(out_dir: Path, imitation: Mapping[str, Sequence[Path]], title: str) -> dict[str, Path]:
    """``write_comparison``'s tables for imitation runs of a scenario with no cross-layout RL part (the K = 5 runs of
    ``results/demonstrations/k5/``), beside the centroid on the same held-out layouts and optima."""
    rows = [row for name, runs in imitation.items() for row in imitation_rows(name, runs)]
    first = next(iter(imitation.values()))[0]
    result, config = RunResult.read(first / "eval.json"), yaml.safe_load((first / "config.yaml").read_text())
    scenario = ScenarioConfig.from_dict(config["config"]["env"])
    if any(row["layout_seed"] not in result.held_out.seeds for row in rows):
        raise ValueError(f"the imitation runs {sorted(imitation)} of {out_dir} are not judged on the same layouts")
    rows += [row for name, runs in imitation.items() for row in exact_allocation_rows(name, runs)]
    for reference in ("centroid", "centroid-exact"):
        rows += reference_rows(reference, scenario, result.held_out.seeds, result.held_out["optimum"])
    out_dir.mkdir(parents=True, exist_ok=True)
    return write_held_out_tables(rows, out_dir, title)


def write_comparison(out_dir: Path, imitation: Mapping[str, Sequence[Path]], generalisation: Path,
                     methods: Sequence[str], title: str) -> dict[str, Path]:
    """``out_dir``'s layouts.csv, summary.csv, comparisons.csv, summary.md and held_out.png: the imitation methods
    (name -> its runs, one per training seed) beside ``methods`` of the generalisation part ``generalisation``."""
    rows = [row for name, runs in imitation.items() for row in imitation_rows(name, runs)]
    rows += [row for name, runs in imitation.items() for row in exact_allocation_rows(name, runs)]
    rows += [row for row in read_csv(generalisation / "layouts.csv") if row["method"] in methods]
    run = next(iter(imitation.values()))[0]
    first = RunResult.read(run / "eval.json").held_out
    scenario = ScenarioConfig.from_dict(yaml.safe_load((run / "config.yaml").read_text())["config"]["env"])
    rows += reference_rows("centroid-exact", scenario, first.seeds, first["optimum"])
    shared = {row["layout_seed"] for row in rows if row["method"] == "centroid"}
    if any(row["layout_seed"] not in shared for row in rows):
        raise ValueError(f"the held-out layouts of {sorted(imitation)} are not those of {generalisation}'s centroid")
    out_dir.mkdir(parents=True, exist_ok=True)
    return write_held_out_tables(rows, out_dir, title)


def warm_start_rows(part: Path, rows: Sequence[str], budgets: Sequence[int] = BUDGETS) -> list[dict]:
    """Per study row of ``part`` (results/learning/final), layout and budget: the row's first deterministic
    evaluation at or after that many episodes (PPO evaluates after whole batches of 10 episodes: at 30 for 25),
    in % of the layout's optimum: the evaluated policy's, or for a run with ``eval.keep_best`` the policy it keeps
    then (``policy``: last or kept); budgets a run has not reached are left out."""
    out = []
    for name in rows:
        for member in layout_dirs(part / name):
            kept = curve(member, "eval", "kept_optimality")
            points = kept or curve(member, "eval", "optimality")
            for budget in budgets:
                reached = [(episode, value) for episode, value in points if episode >= budget]
                if reached and reached[0][0] < budget + 10:
                    out.append({"method": name, "layout_seed": layout_of(member), "budget": budget,
                                "episode": reached[0][0], "policy": "kept" if kept else "last",
                                "optimality": reached[0][1]})
    return out


def warm_start_summary(rows: list[dict]) -> list[dict]:
    """Per (method, budget): the mean over the layouts with its 95 % t interval, the worst layout, the layouts."""
    out = []
    keys = dict.fromkeys((r["method"], r["budget"]) for r in rows)
    for method, budget in keys:
        values = [r["optimality"] for r in rows if r["method"] == method and r["budget"] == budget]
        stats = mean_ci(values)
        out.append({"method": method, "budget": budget, "layouts": stats["n"], "mean": stats["mean"],
                    "ci_low": stats["ci_low"], "ci_high": stats["ci_high"], "worst": min(values)})
    return out


def warm_start_comparisons(rows: list[dict], pairs: Sequence[tuple[str, str]]) -> list[dict]:
    """Per (method, reference) of ``pairs`` and budget both reached: method minus reference, paired by layout, with
    its 95 % t interval (a warm start against the same agent from scratch)."""
    out = []
    budgets = dict.fromkeys(r["budget"] for r in rows)
    for method, reference in pairs:
        for budget in budgets:
            at = [r for r in rows if r["budget"] == budget]
            try:
                stats = paired_difference(at, "optimality", {"method": method}, {"method": reference},
                                          pair_on=("layout_seed",))
            except ValueError:  # a budget one of them has not reached
                continue
            out.append({"method": method, "reference": reference, "budget": budget, "layouts": stats["n"],
                        "difference": stats["mean"], "ci_low": stats["ci_low"], "ci_high": stats["ci_high"]})
    return out
