"""The learning study against the DP optimum: the ablation of each agent option, and the final table.

Every configuration trains a population through its recipe, member i on the fixed layout of seed i, with
DP-optimality in every evaluation. Each part writes, under results/learning/<part>/, one run directory per
configuration, a table (one row per member: method, layout_seed, return, optimality, the mean and range of
its last three evaluations) and the learning curves in % of the optimum, with the centroid heuristic of
the same layouts. A configuration trains in processes of a bounded number of episodes, each resuming the
last one's checkpoint (exact), and finished configurations are not run again, so a part can be completed
over several sessions (rerun the same command); configurations run one after the other. runs.csv and the
curves also show the runs in progress (their ``episodes`` so far), summary.csv only the finished ones.

    python scripts/learning_study.py ablation                       # short budget, 3 layouts
    python scripts/learning_study.py ablation --only gdrs-paper gdrs-bound3
    python scripts/learning_study.py final --only gdrs-tuned        # the paper's budget, 5 layouts
    python scripts/learning_study.py screen                         # GDRS candidates at 200 episodes
    python scripts/learning_study.py headline   # RESULTS.md's first table: results/learning/headline.{csv,md}
"""

from __future__ import annotations

import argparse
import csv
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import torch

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.experiments.stats import mean_ci, paired_difference
from rsma_torchrl.plotting import plot_optimality_curves
from rsma_torchrl.solvers import reference_policy
from rsma_torchrl.trainers.checkpoint import read_checkpoint
from rsma_torchrl.trainers.curves import curve
from rsma_torchrl.trainers.evaluation import eval_optima, evaluate

ROOT = Path(__file__).resolve().parents[1]
# the tuned GDRS before the moving average and the single critic joined agent=gdrs_tuned, which its rows were run with
EARLIER_TUNED = ["agent=gdrs_tuned", "actor.ema_decay=0", "loss.num_critics=2", "loss.critic_combine=min"]
# and as gdrs-tuned was trained and evaluated: one chain run per deterministic action (the named agent now
# evaluates the policy's mode over 16 runs; studies/mode_draws_study.py re-evaluates them so)
TUNED = [*EARLIER_TUNED, "eval.mode_draws=1"]
# and with the moving average only, as gdrs-tuned-ema and its variants were run
EARLIER_TUNED_EMA = ["agent=gdrs_tuned", "loss.num_critics=2", "loss.critic_combine=min"]
# and with one critic, before the two averaged critics replaced it
ONE_CRITIC_TUNED = ["agent=gdrs_tuned", "loss.num_critics=1", "loss.critic_combine=min"]
# name -> (recipe, overrides): the ablation changes one option of the paper's configuration per row
ABLATIONS = {
    "gdrs-paper": ("gdrs.py", []),  # the paper's GDRS: fresh chain noise in every loss evaluation
    "gdrs-paper-fixed-noise": ("gdrs.py", ["actor.loss_noise=fixed"]),  # the main job before 2026-12-21
    "gdrs-bound3": ("gdrs.py", ["actor.logit_bound=3"]),
    "gdrs-nstep3": ("gdrs.py", ["optim.n_steps=3"]),
    "gdrs-gamma0.99": ("gdrs.py", ["optim.gamma=0.99"]),
    "gdrs-alpha0.01": ("gdrs.py", ["loss.alpha=0.01"]),
    "gdrs-alpha0.2": ("gdrs.py", ["loss.alpha=0.2"]),
    "gdrs-lr1e-4": ("gdrs.py", ["optim.lr_actor=1e-4", "optim.lr_critic=1e-4"]),
    "gdrs-T5": ("gdrs.py", ["actor.denoising_steps=5"]),
    "gdrs-critics1": ("gdrs.py", ["loss.num_critics=1"]),
    "gdrs-learned-alpha": ("gdrs.py", ["loss.learn_alpha=true"]),
    "gdrs-nstep3-critics1": ("gdrs.py", ["optim.n_steps=3", "loss.num_critics=1"]),
    "gdrs-nstep3-learned-alpha": ("gdrs.py", ["optim.n_steps=3", "loss.learn_alpha=true"]),
    "gdrs-scale": ("gdrs.py", ["actor.logit_scale=0.04"]),
    "gdrs-nstep3-scale": ("gdrs.py", ["optim.n_steps=3", "actor.logit_scale=0.04"]),
    "gdrs-T5-scale": ("gdrs.py", ["actor.denoising_steps=5", "actor.logit_scale=0.04"]),
    "gdrs-T5-lr5e-5": ("gdrs.py", ["actor.denoising_steps=5", "optim.lr_actor=5e-5"]),
    "gdrs-T5-fixed-scale0.1": ("gdrs.py", ["actor.denoising_steps=5", "actor.logit_scale=0.1",
                                           "actor.learn_logit_scale=false"]),
    "gdrs-T5-raw-eps": ("gdrs.py", ["actor.denoising_steps=5", "actor.eps_tanh=false"]),
    "gdrs-T5-fixed-scale0.1-raw-eps": ("gdrs.py", ["actor.denoising_steps=5", "actor.logit_scale=0.1",
                                                   "actor.learn_logit_scale=false", "actor.eps_tanh=false"]),
    "gdrs-fresh-noise": ("gdrs.py", ["actor.loss_noise=fresh"]),
    "gdrs-T5-fresh-noise": ("gdrs.py", ["actor.denoising_steps=5", "actor.loss_noise=fresh"]),
    "gdrs-T5-fresh-learned-alpha": ("gdrs.py", ["actor.denoising_steps=5", "actor.loss_noise=fresh",
                                                "loss.learn_alpha=true"]),
    "gdrs-T5-fresh-saturation-penalty": ("gdrs.py", ["actor.denoising_steps=5", "actor.loss_noise=fresh",
                                                     "actor.saturation_penalty=1"]),
    "gdrs-fresh-saturation-penalty": ("gdrs.py", ["actor.loss_noise=fresh", "actor.saturation_penalty=1"]),
    "gdrs-tuned-learned-alpha": ("gdrs.py", [*TUNED, "loss.learn_alpha=true"]),
    "gdrs-tuned-lr1e-4": ("gdrs.py", [*TUNED, "optim.lr_actor=1e-4"]),
    "gdrs-tuned": ("gdrs.py", TUNED),
    "gdrs-tuned-scale": ("gdrs.py", [*EARLIER_TUNED, "actor.logit_scale=0.04"]),  # evaluated by the mode
    "gdrs-tuned-ema": ("gdrs.py", EARLIER_TUNED_EMA),  # the mode of the averaged actor
    # the averaged tuned GDRS after 20 / 50 episodes of uniform random actions (no updates in them)
    "gdrs-tuned-ema-random20": ("gdrs.py", [*EARLIER_TUNED_EMA, "collector.init_random_steps=2000"]),
    "gdrs-tuned-ema-random50": ("gdrs.py", [*EARLIER_TUNED_EMA, "collector.init_random_steps=5000"]),
    "gdrs-tuned-ema-critics1": ("gdrs.py", ONE_CRITIC_TUNED),  # agent=gdrs_tuned with one critic, as it was
    "sac-mlp-paper": ("gdrs.py", ["actor=mlp"]),
    "sac-mlp-bound3": ("gdrs.py", ["actor=mlp", "actor.logit_bound=3"]),
    "sac-mlp-nstep3": ("gdrs.py", ["actor=mlp", "optim.n_steps=3"]),
    "sac-mlp-critics1": ("gdrs.py", ["actor=mlp", "loss.num_critics=1"]),
    "sac-mlp-ema": ("gdrs.py", ["actor=mlp", "actor.ema_decay=0.999"]),  # the averaged MLP actor
    # the MLP actor with the moving average and one critic, as agent=gdrs_tuned had them then
    "sac-mlp-ema-critics1": ("gdrs.py", ["actor=mlp", "actor.ema_decay=0.999", "loss.num_critics=1"]),
    # with a critic of the joint action: a value per pair of options of a flight branch and any other branch
    "gdrs-tuned-pairs-flight": ("gdrs.py", [*ONE_CRITIC_TUNED, "loss.critic_pairs=flight"]),
    "sac-mlp-ema-critics1-pairs-flight": ("gdrs.py", ["actor=mlp", "actor.ema_decay=0.999", "loss.num_critics=1",
                                                      "loss.critic_pairs=flight"]),
    # one critic on the training seeds of its -seed5 row, with half the critic's learning rate
    "gdrs-tuned-critic-lr2.5e-4-seed5": ("gdrs.py", [*ONE_CRITIC_TUNED, "optim.lr_critic=2.5e-4", "seed=5",
                                                     "env_seed=0"]),
    # two critics averaged (loss.critic_combine=mean) instead of one: agent=gdrs_tuned as it is now
    "gdrs-tuned-critics2-mean": ("gdrs.py", ["agent=gdrs_tuned", "loss.num_critics=2", "loss.critic_combine=mean"]),
    # four critics averaged (its -seed10 row: the training seeds where two missed layout 2)
    "gdrs-tuned-critics4-mean": ("gdrs.py", ["agent=gdrs_tuned", "loss.num_critics=4", "loss.critic_combine=mean"]),
    # the MLP actor with the options of agent=gdrs_tuned that do not act on the chain: equal tuning
    "sac-mlp-ema-critics2-mean": ("gdrs.py", ["actor=mlp", "actor.ema_decay=0.999", "loss.num_critics=2",
                                              "loss.critic_combine=mean"]),
    "dqnrs-paper": ("dqn.py", []),
    "dqnrs-nstep3": ("dqn.py", ["optim.n_steps=3"]),
    "dqnrs-double": ("dqn.py", ["loss.double_dqn=true"]),
    "dqnrs-tuned": ("dqn.py", ["agent=dqnrs_tuned"]),
    "ppors-paper": ("ppo.py", []),
    "ppors-batch250": ("ppo.py", ["loss.steps_per_batch=250"]),
    "ppors-ent0": ("ppo.py", ["loss.entropy_coeff=0"]),
    "ppors-tuned": ("ppo.py", ["agent=ppors_tuned"]),
}
# the diffusion rows run while actor.loss_noise=fixed was the default keep it (named rows never change meaning)
FRESH_BY_NAME = ("agent=gdrs_tuned", "actor=mlp", "actor.loss_noise=fresh", "actor.loss_noise=fixed")
def pinned_fixed(name: str, recipe: str, overrides: list[str]) -> bool:
    return recipe == "gdrs.py" and name != "gdrs-paper" and not any(o.startswith(FRESH_BY_NAME) for o in overrides)


ABLATIONS |= {name: (recipe, [*overrides, "actor.loss_noise=fixed"]) for name, (recipe, overrides) in ABLATIONS.items()
              if pinned_fixed(name, recipe, overrides)}
# these rows again on the same layouts with other training seeds (weights, exploration, replay sampling):
# <name>-seed<s>, member i with seed s + i on the env of seed i
SEEDED = ("gdrs-tuned-ema-critics1", "sac-mlp-ema-critics1", "gdrs-tuned-critics2-mean", "gdrs-tuned-critics4-mean")
TRAINING_SEEDS = (5, 10)
ABLATIONS |= {f"{name}-seed{seed}": (ABLATIONS[name][0], [*ABLATIONS[name][1], f"seed={seed}", "env_seed=0"])
              for name in SEEDED for seed in TRAINING_SEEDS}
# the ablation's committed rows (results/learning/ablation/); the other ABLATIONS are run by name (--only)
ABLATION = ("gdrs-paper-fixed-noise", "gdrs-bound3", "gdrs-nstep3", "gdrs-alpha0.2", "gdrs-critics1",
            "gdrs-learned-alpha", "gdrs-nstep3-critics1", "gdrs-nstep3-learned-alpha", "sac-mlp-paper",
            "sac-mlp-nstep3", "sac-mlp-critics1", "dqnrs-paper", "dqnrs-nstep3", "dqnrs-double", "ppors-paper",
            "ppors-batch250", "ppors-ent0")
# gdrs-nstep3, gdrs-nstep3-scale and sac-mlp-nstep3 are the earlier tuned configurations (3-step targets);
# gdrs-tuned is agent=gdrs_tuned, the screens' best (T = 5, fresh loss noise, the saturation penalty)
FINAL = ("gdrs-paper", "gdrs-paper-fixed-noise", "gdrs-tuned", "gdrs-nstep3", "gdrs-nstep3-scale", "gdrs-T5",
         "gdrs-learned-alpha", "gdrs-T5-fixed-scale0.1", "gdrs-fresh-saturation-penalty", "sac-mlp-paper",
         "sac-mlp-nstep3", "dqnrs-paper", "dqnrs-tuned", "ppors-paper", "ppors-tuned")
# GDRS candidates at 40 % of the paper's budget on the final table's 5 layouts (where sac-mlp-paper already
# stands at 97 %), T = 5 for the cost, compared, paired, with the final table's runs of SCREEN_REFERENCES
# read at the same episode (their evaluations up to it are those of a run that long: resume is exact)
# (gdrs-T5-raw-eps and gdrs-T5-fixed-scale0.1-raw-eps, of ABLATIONS, stopped at 25 episodes, frozen from the
# second: --only them --episodes 25, then --only with no name to rebuild the tables at 200)
SCREEN = ("gdrs-T5-scale", "gdrs-T5-lr5e-5", "gdrs-T5-fixed-scale0.1")
SCREEN_REFERENCES = ("gdrs-paper-fixed-noise", "gdrs-T5", "gdrs-tuned", "sac-mlp-paper")
PARTS = {  # part -> (configurations, episodes, layouts, episodes between evaluations, episodes per process)
    "ablation": (ABLATION, 60, 3, 10, 60),
    "final": (FINAL, 500, 5, 25, 100),
    "screen": (SCREEN, 200, 5, 25, 100),
}
# (row, the row it is compared with, paired) beside its paper configuration and the centroid: the diffusion
# actor against the MLP actor at equal tuning, the n-step GDRS with the learned logit gain against it without,
# the final table's one-option GDRS rows (T = 5, learned temperature) against the paper's MLP-actor SAC, and
# the tuned GDRS (the screens' best, continued to 500 from its episode-200 checkpoint) against it and gdrs-T5,
# and its options at T = 20 against it and the MLP actor
PAIRS = (("gdrs-paper", "sac-mlp-paper"), ("gdrs-paper", "ppors-paper"), ("gdrs-paper", "gdrs-paper-fixed-noise"),
         ("gdrs-paper-fixed-noise", "sac-mlp-paper"), ("gdrs-paper-fixed-noise", "ppors-paper"),
         ("gdrs-bound3", "sac-mlp-bound3"), ("gdrs-nstep3", "sac-mlp-nstep3"),
         ("gdrs-critics1", "sac-mlp-critics1"), ("gdrs-nstep3-scale", "sac-mlp-nstep3"),
         ("gdrs-nstep3-scale", "gdrs-nstep3"), ("gdrs-T5", "sac-mlp-paper"), ("gdrs-learned-alpha", "sac-mlp-paper"),
         ("gdrs-T5-fixed-scale0.1", "sac-mlp-paper"), ("gdrs-T5-fixed-scale0.1", "gdrs-T5"),
         ("gdrs-tuned", "sac-mlp-paper"), ("gdrs-tuned", "gdrs-T5"), ("gdrs-fresh-saturation-penalty", "sac-mlp-paper"),
         ("gdrs-fresh-saturation-penalty", "gdrs-tuned"))
# each other training seed against the row's first, and the two actors on the same training seed
PAIRS += tuple((f"{name}-seed{seed}", name) for name in SEEDED for seed in TRAINING_SEEDS)
PAIRS += tuple((f"{SEEDED[0]}-seed{seed}", f"{SEEDED[1]}-seed{seed}") for seed in TRAINING_SEEDS)
# the pairwise critics against the per-branch ones of the same configuration, and the two actors with them
PAIRS += (("gdrs-tuned-pairs-flight", SEEDED[0]), ("sac-mlp-ema-critics1-pairs-flight", SEEDED[1]),
          ("gdrs-tuned-pairs-flight", "sac-mlp-ema-critics1-pairs-flight"))
# two critics averaged against one, and against the MLP actor, on the same training seeds; half the critic's rate
PAIRS += tuple((f"{SEEDED[2]}{suffix}", f"{other}{suffix}") for suffix in ("", *(f"-seed{s}" for s in TRAINING_SEEDS))
               for other in SEEDED[:2])
PAIRS += (("gdrs-tuned-critic-lr2.5e-4-seed5", f"{SEEDED[0]}-seed5"),
          ("sac-mlp-ema-critics2-mean", SEEDED[1]), (SEEDED[2], "sac-mlp-ema-critics2-mean"),
          ("gdrs-tuned-critics4-mean-seed10", f"{SEEDED[2]}-seed10"), ("gdrs-tuned-critics4-mean-seed10",
                                                                       f"{SEEDED[0]}-seed10"),
          ("gdrs-tuned-critics4-mean", SEEDED[2]))
SUMMARY_FIELDS = ("method", "n", "optimality_mean", "optimality_min", "last3_range_max", "vs", "diff_mean",
                  "diff_ci_low", "diff_ci_high")
SEED_FIELDS = ("method", "layout_seed", "seeds", "optimality_mean", "optimality_min", "optimality_max",
               "minus_centroid")
FIELDS = ("method", "layout_seed", "return", "optimality", "optimality_last3_mean", "optimality_last3_range",
          "optimum", "episodes", "updates", "wall_s")


def layout_dirs(run_dir: Path) -> list[Path]:
    """Where a configuration's runs write, layout i at index i: member_<i>/ of a population, or the run
    directory itself for a single layout (``--layouts 1``)."""
    members = sorted(run_dir.glob("member_*"), key=lambda d: int(d.name.split("_")[1]))
    return members or ([run_dir] if run_dir.is_dir() else [])


def episodes_done(run_dir: Path) -> int:
    """Episodes the configuration's population has trained: the counters of its last checkpoint (layout 0's,
    for a population its weights-only copy, small to read), 0 before the first."""
    path = run_dir / "member_0" / "checkpoint.pt"
    path = path if path.is_file() else run_dir / "checkpoint.pt"
    return read_checkpoint(path)["counters"]["episodes"] if path.is_file() else 0


def run(name: str, out: Path, episodes: int, population: int, every: int, chunk: int, extra: list[str]) -> None:
    """Train one configuration to ``episodes`` in processes of at most ``chunk`` episodes each, every one
    resuming the last's checkpoint (exact, so the result equals one uninterrupted run); a process stopped
    midway loses at most ``every`` episodes. Done when layout 0's eval.json is at ``episodes``. Results
    without a checkpoint (checkpoints are not committed) cannot be continued, and are not overwritten."""
    recipe, overrides = ABLATIONS[name]
    run_dir = out / name
    result = run_dir / ("member_0" if population > 1 else "") / "eval.json"
    while not (result.is_file() and json.loads(result.read_text())["episodes"] >= episodes):
        done = episodes_done(run_dir)
        if not done and run_dir.is_dir() and any(run_dir.rglob("*.csv")):
            raise SystemExit(f"{run_dir} holds results but no checkpoint to continue them from (checkpoints are "
                             f"not committed): delete the directory to train {name} from the start")
        resume = [f"resume={run_dir / 'checkpoint.pt'}"] if done else []
        cmd = [sys.executable, str(ROOT / "recipes" / recipe), f"hydra.run.dir={run_dir}",
               f"episodes={min(done + chunk, episodes)}", f"population={population}", "seed=0",
               f"eval.every_episodes={every}", f"checkpoint.every_episodes={every}", "logger.mode=disabled",
               "eval.optimality=true", *overrides, *extra, *resume]
        print(" ".join(cmd[1:]), flush=True)
        subprocess.run(cmd, cwd=ROOT, check=True, env={**os.environ, "WANDB_SILENT": "true"})


def eval_curve(member_dir: Path, metric: str = "optimality") -> list[tuple[int, float]]:
    """The member's deterministic evaluations: (episode, metric), from its curves.csv."""
    return curve(member_dir, "eval", metric)


def member_rows(out: Path, names: tuple[str, ...]) -> list[dict]:
    """One row per member with an eval.json: its final evaluation and the last three evaluations up to it (a
    run in progress has evaluated past the eval.json of its last finished process). A run that evaluates a
    moving average of its actor (``actor.ema_decay``) also gets the row ``<name>-online``: its trained weights."""
    rows = []
    for name in names:
        for seed, member_dir in enumerate(layout_dirs(out / name)):
            if not (member_dir / "eval.json").is_file():
                continue
            result = json.loads((member_dir / "eval.json").read_text())
            prefixes = ("", "online_") if "online_optimality" in result else ("",)
            for prefix in prefixes:
                last = [value for episode, value in eval_curve(member_dir, f"{prefix}optimality")
                        if episode <= result["episodes"]][-3:]
                rows.append({"method": name + ("-online" if prefix else ""), "layout_seed": seed,
                             "return": result[f"{prefix}return"], "optimality": result[f"{prefix}optimality"],
                             "optimality_last3_mean": sum(last) / len(last),
                             "optimality_last3_range": max(last) - min(last), "optimum": result["optimum"],
                             "episodes": result["episodes"], "updates": result["updates"],
                             "wall_s": result["wall_s"]})
    return rows


def family_paper(name: str) -> str:
    """The paper configuration of a row's agent (gdrs-nstep3 -> gdrs-paper); for a GDRS row with the fixed
    loss noise, the paper's GDRS with it (gdrs-bound3 -> gdrs-paper-fixed-noise)."""
    family = next(family for family in ("sac-mlp", "gdrs", "dqnrs", "ppors") if name.startswith(family))
    base = name.split("@")[0].removesuffix("-online")
    if family == "gdrs" and "actor.loss_noise=fixed" in ABLATIONS.get(base, ("", []))[1] and base != \
            "gdrs-paper-fixed-noise":
        return "gdrs-paper-fixed-noise"
    return f"{family}-paper"


def rows_at_episode(out: Path, names: tuple[str, ...], episode: int) -> list[dict]:
    """One row per member of each configuration under ``out`` that has evaluated at ``episode``, as method
    '<name>@<episode>': that evaluation and the last three up to it, the rows the configuration would have
    had trained to ``episode`` only."""
    rows = []
    for name in names:
        for seed, member_dir in enumerate(layout_dirs(out / name)):
            curve = [point for point in eval_curve(member_dir) if point[0] <= episode]
            if not curve or curve[-1][0] != episode:
                continue
            last = [value for _, value in curve[-3:]]
            returns = dict(eval_curve(member_dir, "return"))
            rows.append({"method": f"{name}@{episode}", "layout_seed": seed, "return": returns[episode],
                         "optimality": curve[-1][1], "optimality_last3_mean": sum(last) / len(last),
                         "optimality_last3_range": max(last) - min(last),
                         "optimum": dict(eval_curve(member_dir, "optimum"))[episode], "episodes": episode})
    return rows


def summary_rows(rows: list[dict], pairs: tuple[tuple[str, str], ...] = PAIRS) -> list[dict]:
    """Per configuration: the mean and minimum optimality over its layouts, the largest range of a layout's
    last three evaluations, and the paired difference (same layout) against its agent's paper configuration,
    the centroid heuristic, and (for the actor pairs) the MLP actor at the same tuning, as a 95 % t interval;
    a comparison with a configuration that has no rows (not finished) is left out."""
    methods = list(dict.fromkeys(r["method"] for r in rows))
    comparisons = [(m, family_paper(m)) for m in methods
                   if m != "centroid" and m != family_paper(m) and family_paper(m) in methods]
    comparisons += [(m, "centroid") for m in methods if m != "centroid"]
    comparisons += [pair for pair in pairs if pair[0] in methods and pair[1] in methods]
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
    """Per configuration with rows ``<name>-seed<s>`` (other training seeds, same layouts) and per layout: the
    optimality's mean, minimum and maximum over the configuration's seeds, and the mean minus the centroid's."""
    centroid = {r["layout_seed"]: r["optimality"] for r in rows if r["method"] == "centroid"}
    methods = list(dict.fromkeys(r["method"] for r in rows))
    out = []
    for name in methods:
        family = [name] + [m for m in methods if re.fullmatch(re.escape(name) + r"-seed\d+", m)]
        if len(family) == 1:
            continue
        for layout in sorted({r["layout_seed"] for r in rows if r["method"] == name}):
            values = [r["optimality"] for r in rows if r["method"] in family and r["layout_seed"] == layout]
            mean = sum(values) / len(values)
            out.append({"method": f"{name}-seeds", "layout_seed": layout, "seeds": len(values),
                        "optimality_mean": mean, "optimality_min": min(values), "optimality_max": max(values),
                        "minus_centroid": mean - centroid[layout]})
    return out


def study_scenario(out: Path) -> ScenarioConfig:
    """The scenario every run of the part trained on (from their checkpoints; the default before any ran)."""
    configs = {json.dumps(read_checkpoint(path)["config"]["env"], sort_keys=True)
               for path in (layout_dirs(d)[0] / "checkpoint.pt" for d in out.iterdir() if layout_dirs(d))
               if path.is_file()}
    if len(configs) > 1:
        raise ValueError(f"--out={out} is invalid: its runs trained on {len(configs)} different scenarios, one allowed")
    return ScenarioConfig.from_dict(json.loads(configs.pop())) if configs else ScenarioConfig()


def centroid_rows(layouts: int, cfg: ScenarioConfig) -> list[dict]:
    """The centroid heuristic's deterministic episode on each layout, as a fraction of that layout's optimum."""
    rows = []
    for seed in range(layouts):
        env = RsmaMecEnv(cfg, batch_size=1, seed=seed)
        metrics, _ = evaluate(reference_policy("centroid", env), env, optima=eval_optima(env))
        rows.append({"method": "centroid", "layout_seed": seed, "return": metrics["return"],
                     "optimality": metrics["optimality"], "optimality_last3_mean": metrics["optimality"],
                     "optimality_last3_range": 0.0, "optimum": metrics["optimum"], "episodes": 0, "updates": 0,
                     "wall_s": 0.0})
    return rows


# RESULTS.md's first table: (row, the part it ran in, what it is), every agent at the paper's budget on layouts 0-4
HEADLINE = (
    ("gdrs-paper", "final", "GDRS as the paper samples it (`python recipes/gdrs.py`)"),
    ("gdrs-paper-fixed-noise", "final", "GDRS with one fixed noise draw in the loss (the main job before 2026-12-21)"),
    ("gdrs-tuned-critics2-mean", "explore", "tuned GDRS (`agent=gdrs_tuned`)"),
    ("sac-mlp-paper", "final", "discrete SAC with an MLP actor (`actor=mlp`)"),
    ("ppors-paper", "final", "PPORS (`loss=ppo`)"),
    ("ppors-tuned", "final", "PPORS tuned (`agent=ppors_tuned`)"),
    ("dqnrs-paper", "final", "DQNRS (`loss=dqn`)"),
    ("dqnrs-tuned", "final", "DQNRS tuned (`agent=dqnrs_tuned`)"),
)
HEADLINE_FIELDS = ("method", "what", *(f"layout_{i}" for i in range(5)), "mean", "ci_low", "ci_high",
                   "minus_gdrs_paper", "minus_gdrs_paper_low", "minus_gdrs_paper_high", "minus_centroid",
                   "minus_centroid_low", "minus_centroid_high", "wall_min")


# Fig. 3's ranking at the paper's budget, paired by layout: (claim, row a, row b), the claim being a > b
RANKING = (("GDRS > PPORS", "gdrs-paper", "ppors-paper"), ("GDRS > DQNRS", "gdrs-paper", "dqnrs-paper"),
           ("PPORS > DQNRS", "ppors-paper", "dqnrs-paper"), ("GDRS > the MLP-actor SAC", "gdrs-paper", "sac-mlp-paper"),
           ("GDRS (fixed loss noise) > PPORS", "gdrs-paper-fixed-noise", "ppors-paper"),
           ("GDRS (fixed loss noise) > DQNRS", "gdrs-paper-fixed-noise", "dqnrs-paper"),
           ("tuned GDRS > the MLP-actor SAC", "gdrs-tuned-critics2-mean", "sac-mlp-paper"),
           ("tuned GDRS > PPORS", "gdrs-tuned-critics2-mean", "ppors-paper"))


def headline_rows(root: Path) -> list[dict]:
    """The members of the finished HEADLINE rows and the centroid heuristic's episodes on layouts 0-4."""
    rows = [r for name, part, _ in HEADLINE for r in member_rows(root / part, (name,)) if r["episodes"] == 500]
    return rows + centroid_rows(5, ScenarioConfig())


def ranking(rows: list[dict]) -> list[dict]:
    """Each RANKING claim whose two rows are finished: a - b in points with its 95 % t interval, paired by layout,
    and the verdict: holds (interval above 0), fails (below 0) or not shown (the interval holds 0)."""
    methods = {r["method"] for r in rows}
    out = []
    for claim, a, b in RANKING:
        if a in methods and b in methods:
            diff = paired_difference(rows, "optimality", {"method": a}, {"method": b}, pair_on=("layout_seed",))
            verdict = "holds" if diff["ci_low"] > 0 else "fails" if diff["ci_high"] < 0 else "not shown either way"
            out.append({"claim": claim, "a": a, "b": b, "diff": 100 * diff["mean"], "low": 100 * diff["ci_low"],
                        "high": 100 * diff["ci_high"], "verdict": verdict})
    return out


def headline(rows: list[dict]) -> list[dict]:
    """Each finished HEADLINE row of ``rows`` and the centroid heuristic in % of the optimum per layout, the mean
    with its 95 % t interval, the paired differences against the paper's GDRS and the centroid (points), and the
    wall time of its job (minutes; a row trained as several jobs: the longest)."""
    what = {name: label for name, _, label in HEADLINE} | {"centroid": "centroid heuristic (no training)"}
    table = []
    for method in [name for name in (*what,) if any(r["method"] == name for r in rows)]:
        own = sorted((r for r in rows if r["method"] == method), key=lambda r: r["layout_seed"])
        stats = mean_ci([100 * r["optimality"] for r in own])
        entry = {"method": method, "what": what[method],
                 **{f"layout_{r['layout_seed']}": 100 * r["optimality"] for r in own},
                 "mean": stats["mean"], "ci_low": stats["ci_low"], "ci_high": stats["ci_high"],
                 "wall_min": max(r["wall_s"] for r in own) / 60 if method != "centroid" else 0.0}
        for other, key in (("gdrs-paper", "minus_gdrs_paper"), ("centroid", "minus_centroid")):
            if other != method and any(r["method"] == other for r in rows):
                diff = paired_difference(rows, "optimality", {"method": method}, {"method": other},
                                         pair_on=("layout_seed",))
                entry |= {key: 100 * diff["mean"], f"{key}_low": 100 * diff["ci_low"],
                          f"{key}_high": 100 * diff["ci_high"]}
        table.append(entry)
    return table


def headline_markdown(table: list[dict]) -> str:
    """The headline table as RESULTS.md shows it."""
    def diff(row, key):
        return f"{row[key]:+.1f} [{row[key + '_low']:+.1f}, {row[key + '_high']:+.1f}]" if key in row else ""

    lines = ["| agent | L0 | L1 | L2 | L3 | L4 | mean [95 % CI] | minus the paper's GDRS | minus centroid | wall |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for row in table:
        layouts = " | ".join(f"{row[f'layout_{i}']:.1f}" for i in range(5))
        wall = f"{row['wall_min']:.0f} min" if row["wall_min"] else ""
        lines.append(f"| {row['what']} | {layouts} | **{row['mean']:.1f}** [{row['ci_low']:.1f}, {row['ci_high']:.1f}] "
                     f"| {diff(row, 'minus_gdrs_paper')} | {diff(row, 'minus_centroid')} | {wall} |")
    return "\n".join(lines) + "\n"


def write_headline(root: Path) -> None:
    rows = headline_rows(root)
    table = headline(rows)
    with (root / "headline.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=HEADLINE_FIELDS, restval="")
        writer.writeheader()
        writer.writerows(table)
    claims = ["| claim | a - b, points, paired by layout [95 % CI] | verdict |", "|---|---|---|"]
    claims += [f"| {c['claim']} | {c['diff']:+.1f} [{c['low']:+.1f}, {c['high']:+.1f}] | {c['verdict']} |"
               for c in ranking(rows)]
    text = headline_markdown(table) + "\n" + "\n".join(claims) + "\n"
    (root / "headline.md").write_text(text)
    print(text)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("part", choices=[*PARTS, "headline"])
    parser.add_argument("--only", nargs="*", choices=list(ABLATIONS))
    parser.add_argument("--out", type=Path, help="default: results/learning/<part>")
    for option in ("episodes", "layouts", "every", "chunk"):
        parser.add_argument(f"--{option}", type=int, help="default: the part's (PARTS)")
    parser.add_argument("overrides", nargs="*", help="extra recipe overrides for every run")
    args = parser.parse_intermixed_args()
    if args.part == "headline":
        torch.set_num_threads(1)
        return write_headline(ROOT / "results" / "learning")
    names, *budget = PARTS[args.part]
    given = (args.episodes, args.layouts, args.every, args.chunk)
    episodes, layouts, every, chunk = (default if value is None else value for value, default in zip(given, budget))
    out = args.out or ROOT / "results" / "learning" / args.part
    for name in args.only if args.only is not None else names:
        run(name, out, episodes, layouts, every, chunk, args.overrides)
    torch.set_num_threads(1)
    reference_names = SCREEN_REFERENCES if args.part == "screen" else ()
    references = rows_at_episode(out.parent / "final", reference_names, episodes)
    pairs = PAIRS + tuple((name, f"{ref}@{episodes}") for name in ABLATIONS if (out / name).is_dir()
                  for ref in reference_names)
    rows = member_rows(out, tuple(ABLATIONS)) + references + centroid_rows(layouts, study_scenario(out))
    methods = {row["method"] for row in rows}
    pairs += tuple((name, f"{name}-online") for name in ABLATIONS if f"{name}-online" in methods)
    with (out / "runs.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=FIELDS, restval="")
        writer.writeheader()
        writer.writerows(rows)
    finished = [r for r in rows if r["method"] == "centroid" or r["episodes"] == episodes]
    with (out / "summary.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=SUMMARY_FIELDS)
        writer.writeheader()
        writer.writerows(summary_rows(finished, pairs))
    seeds = seed_rows(finished)
    if seeds:  # only parts with rows on other training seeds
        with (out / "seeds.csv").open("w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=SEED_FIELDS)
            writer.writeheader()
            writer.writerows(seeds)
    curves = {name: [eval_curve(d) for d in layout_dirs(out / name) if (d / "eval.json").is_file()]
              for name in ABLATIONS if (out / name).is_dir()}
    curves |= {f"{name}-online": [eval_curve(d, "online_optimality") for d in layout_dirs(out / name)
                                  if (d / "eval.json").is_file()]
               for name in ABLATIONS if f"{name}-online" in methods}
    for ref in reference_names:
        curves[f"{ref}@{episodes}"] = [[point for point in eval_curve(d) if point[0] <= episodes]
                                       for d in layout_dirs(out.parent / "final" / ref)]
    centroid = sum(r["optimality"] for r in rows if r["method"] == "centroid") / layouts
    plot_optimality_curves({k: v for k, v in curves.items() if v}, centroid, out / "curves.png",
                           panel_of=lambda name: family_paper(name).removesuffix("-paper"),
                           title=f"{args.part}: deterministic evaluations, {layouts} layouts",
                           secondary=lambda name: name.endswith("-online") or "@" in name)
    for row in rows:
        print(f"{row['method']:16s} layout {row['layout_seed']}  optimality {row['optimality']:.3f}  "
              f"last3 {row['optimality_last3_mean']:.3f} (range {row['optimality_last3_range']:.3f})")


if __name__ == "__main__":
    main()
