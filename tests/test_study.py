"""The learning study through recipes/experiments.py: a row trained in resumed chunks ends as one
uninterrupted run, tabulated; the tables' parts against hand-made runs; the named rows keep their options."""

import csv
import json
import os
import subprocess
import sys

import pytest
import yaml
from conftest import ROOT, TINY
from omegaconf import OmegaConf

from rsma_torchrl.analysis import study
from rsma_torchrl.experiments.runner import train_in_chunks
from rsma_torchrl.trainers.curves import CurvesFile
from rsma_torchrl.trainers.loops import train

# the tiny scenario with 2 GTs on a small area: its DP optimum takes a fraction of a second; the study sets
# eval and checkpoints itself
STUDY_OVERRIDES = [o for o in TINY if not o.startswith(("eval.", "checkpoint."))] + [
    "env.num_gts=2", "env.area_x=100", "env.area_y=100", "eval.episodes=2", "eval.noise_seeds=0"]


@pytest.mark.long(43)
def test_chunked_training_resumes_to_the_uninterrupted_run_and_tabulates_it(tmp_path, recipe_config):
    out = tmp_path / "ablation"
    cmd = [sys.executable, str(ROOT / "recipes" / "experiments.py"), "figure=study", "profile=ablation",
           "row=dqnrs-paper", f"results_dir={out}", "episodes=4", "population=2", "eval.every_episodes=2",
           "checkpoint.every_episodes=2", "chunk_episodes=2", "mish=torch", *STUDY_OVERRIDES]
    env = {**os.environ, "OMP_NUM_THREADS": "1", "WANDB_SILENT": "true"}
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, env=env)
    assert done.returncode == 0, done.stderr[-3000:]
    processes = yaml.safe_load((out / "dqnrs-paper" / "member_0" / "config.yaml").read_text())["processes"]
    assert [p["start_episode"] for p in processes] == [0, 2]  # two chunks, the second resuming the first
    # the same row uninterrupted, as recipes/dqn.py runs it
    train(recipe_config(*STUDY_OVERRIDES, "episodes=4", "population=2", "seed=0", "eval.every_episodes=2",
                        "checkpoint.every_episodes=2", "eval.optimality=true", name="dqn"), tmp_path / "whole")
    for member in ("member_0", "member_1"):
        chunked, whole = (json.loads((d / member / "eval.json").read_text()) for d in (out / "dqnrs-paper",
                                                                                    tmp_path / "whole"))
        assert {k: v for k, v in chunked.items() if k != "wall_s"} == {k: v for k, v in whole.items() if k != "wall_s"}
    runs = list(csv.DictReader((out / "runs.csv").open()))
    assert [(row["method"], row["layout_seed"]) for row in runs] == [
        ("dqnrs-paper", "0"), ("dqnrs-paper", "1"), ("centroid", "0"), ("centroid", "1")]
    member_1 = json.loads((out / "dqnrs-paper" / "member_1" / "eval.json").read_text())
    assert float(runs[1]["optimality"]) == member_1["optimality"]
    assert all(0 < float(row["optimality"]) <= 1 + 1e-6 for row in runs[2:])  # the centroid, on the same scenario
    summary = list(csv.DictReader((out / "summary.csv").open()))
    assert {(row["method"], row["vs"]) for row in summary} == {("dqnrs-paper", "centroid")}
    assert (out / "curves.png").stat().st_size > 5_000  # a drawn figure (palette PNG)
    before = (out / "dqnrs-paper" / "member_0" / "eval.json").read_bytes()
    again = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, env=env)  # done: skipped, not retrained
    assert again.returncode == 0 and (out / "dqnrs-paper" / "member_0" / "eval.json").read_bytes() == before
    assert len(yaml.safe_load((out / "dqnrs-paper" / "member_0" / "config.yaml").read_text())["processes"]) == 2


def write_curves(run_dir, eval_points):
    """A curves.csv with the eval rows ``{metric: ((episode, value), ...)}``."""
    curves = CurvesFile(run_dir)
    for metric, points in eval_points.items():
        for episode, value in points:
            curves.log({f"eval/{metric}": value}, episode)
    curves.flush()


def test_a_single_layout_run_is_tabulated_and_results_without_a_checkpoint_are_not_overwritten(tmp_path,
                                                                                              recipe_config):
    run_dir = tmp_path / "dqnrs-paper"  # what population=1 writes: the run directory itself
    write_curves(run_dir, {"optimality": ((2, 0.5), (4, 0.75))})
    (run_dir / "eval.json").write_text(json.dumps({"agent": "dqnrs", "return": 3.0, "optimality": 0.75, "optimum": 4.0,
                                                   "episodes": 4, "updates": 8, "wall_s": 1.0}))
    (row,) = study.member_evaluations(tmp_path, ("dqnrs-paper",))
    assert (row["layout_seed"], row["optimality"], row["optimality_last3_mean"]) == (0, 0.75, 0.625)
    job = {"chunk_episodes": None, "method": {"name": "dqnrs-paper"}}
    cfg = OmegaConf.create({**OmegaConf.to_container(recipe_config("episodes=8", name="dqn")), **job})
    with pytest.raises(FileExistsError, match="no checkpoint to continue them from"):
        train_in_chunks(cfg, run_dir)


def test_a_run_of_an_averaged_actor_is_tabulated_with_its_trained_weights_beside_it(tmp_path):
    write_curves(tmp_path / "gdrs-tuned-ema", {"optimality": ((2, 0.5), (4, 0.75)),
                                               "online_optimality": ((2, 0.4), (4, 0.6))})
    (tmp_path / "gdrs-tuned-ema" / "eval.json").write_text(json.dumps({
        "agent": "gdrs", "return": 3.0, "optimality": 0.75, "online_return": 2.4, "online_optimality": 0.6,
        "optimum": 4.0, "episodes": 4, "updates": 8, "wall_s": 1.0}))
    averaged, online = study.member_evaluations(tmp_path, ("gdrs-tuned-ema",))
    assert (averaged["method"], averaged["optimality"], averaged["optimality_last3_mean"]) == (
        "gdrs-tuned-ema", 0.75, 0.625)
    assert (online["method"], online["return"], online["optimality"], online["optimality_last3_range"]) == (
        "gdrs-tuned-ema-online", 2.4, 0.6, pytest.approx(0.2))


def test_the_summary_leaves_out_comparisons_with_unfinished_configurations():
    rows = [{"method": method, "layout_seed": seed, "optimality": value, "optimality_last3_range": 0.0}
            for method, values in (("gdrs-tuned", (0.9, 0.8)), ("centroid", (0.95, 0.97))) for seed, value in
            enumerate(values)]
    (row,) = study.summary_rows(rows, {"gdrs-tuned": "gdrs-paper"})  # no gdrs-paper rows: only the centroid
    assert (row["method"], row["vs"]) == ("gdrs-tuned", "centroid")
    assert abs(row["diff_mean"] - (-0.11)) < 1e-12


def test_the_seeds_of_a_configuration_are_averaged_per_layout_against_the_centroid():
    values = {"gdrs-tuned": (0.99, 0.90), "gdrs-tuned-seed5": (0.97, 0.94), "gdrs-tuned-seed10": (0.98, 0.98),
              "gdrs-tuned-ema": (0.5, 0.5), "gdrs-tuned-ema-seed5": (0.7, 0.9), "centroid": (0.985, 0.95)}
    rows = [{"method": method, "layout_seed": seed, "optimality": value}
            for method, per_layout in values.items() for seed, value in enumerate(per_layout)]
    table = {(r["method"], r["layout_seed"]): r for r in study.seed_rows(rows)}
    assert set(table) == {("gdrs-tuned-seeds", 0), ("gdrs-tuned-seeds", 1), ("gdrs-tuned-ema-seeds", 0),
                          ("gdrs-tuned-ema-seeds", 1)}  # gdrs-tuned-ema's seed is not one of gdrs-tuned's
    first = table["gdrs-tuned-seeds", 0]
    assert (first["seeds"], first["optimality_min"], first["optimality_max"]) == (3, 0.97, 0.99)
    assert first["optimality_mean"] == pytest.approx(0.98) and first["minus_centroid"] == pytest.approx(-0.005)
    assert table["gdrs-tuned-seeds", 1]["minus_centroid"] == pytest.approx(-0.01)
    assert table["gdrs-tuned-ema-seeds", 1]["optimality_mean"] == pytest.approx(0.7)


def test_a_reference_run_is_read_at_the_screens_episode_and_compared_paired(tmp_path):
    curves = {"member_0": ((2, 0.5), (4, 0.7), (6, 0.8), (8, 0.9)), "member_1": ((6, 0.6),), "member_2": ((2, 0.4),)}
    for member, points in curves.items():
        write_curves(tmp_path / "final" / "gdrs-T5" / member,
                     {metric: tuple((e, float(value_of(v))) for e, v in points)
                      for metric, value_of in (("optimality", float), ("return", lambda v: 200 * v),
                                               ("optimum", lambda v: 200))})
    rows = study.rows_at_episode(tmp_path / "final", ("gdrs-T5",), 6)  # member_2 never evaluated at 6
    assert [(r["method"], r["layout_seed"], r["optimality"], r["return"], r["optimum"]) for r in rows] == [
        ("gdrs-T5@6", 0, 0.8, 160.0, 200.0), ("gdrs-T5@6", 1, 0.6, 120.0, 200.0)]
    assert abs(rows[0]["optimality_last3_mean"] - 2.0 / 3) < 1e-12
    assert abs(rows[0]["optimality_last3_range"] - 0.3) < 1e-12
    others = [{"method": method, "layout_seed": seed, "optimality": value, "optimality_last3_range": 0.0}
              for method, values in (("gdrs-T5-scale", (0.85, 0.75)), ("centroid", (0.95, 0.97)))
              for seed, value in enumerate(values)]
    summary = study.summary_rows(others + rows, {}, pairs=(("gdrs-T5-scale", "gdrs-T5@6"),))
    (paired,) = [r for r in summary if r["vs"] == "gdrs-T5@6"]
    assert (paired["method"], paired["n"]) == ("gdrs-T5-scale", 2) and abs(paired["diff_mean"] - 0.1) < 1e-12


@pytest.mark.parametrize("row, options", [
    ("gdrs-tuned", ["eval.mode_draws=1"]),
    ("gdrs-tuned-ema", ["eval.ema_decay=0.999", "eval.mode_draws=16"]),
    ("gdrs-tuned-ema-critics1", ["eval.ema_decay=0.999", "loss.num_critics=1", "eval.mode_draws=16"]),
    ("gdrs-tuned-pairs-flight", ["eval.ema_decay=0.999", "loss.num_critics=1", "loss.critic_pairs=flight",
                                 "eval.mode_draws=16"]),
    ("gdrs-tuned-critics2-mean", ["eval.ema_decay=0.999", "loss.critic_combine=mean", "eval.mode_draws=16"]),
])
def test_the_tuned_rows_keep_the_options_they_were_trained_with(recipe_config, row, options):
    """agent=gdrs_tuned gained the moving average, then one critic, then two averaged critics after the
    study's earlier rows that name it were run; each row still resolves to the configuration it was trained
    with."""
    def training_keys(cfg):
        return {key: cfg[key] for key in cfg if key not in ("agent", "method", "figure", "profile", "results_dir",
                                                            "threads", "chunk_episodes", "mish", "population",
                                                            "episodes", "eval", "checkpoint", "logger")}

    earlier = ["actor.denoising_steps=5", "actor.loss_noise=fresh", "actor.saturation_penalty=1"]
    composed = recipe_config("figure=study", "profile=final", f"row={row}", name="experiments")
    expected = recipe_config(*earlier, *options)
    assert training_keys(composed) == training_keys(expected)
    assert composed.eval.mode_draws == expected.eval.mode_draws
    assert composed.eval.ema_decay == expected.eval.ema_decay
