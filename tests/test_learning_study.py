"""The learning study: a configuration trained in resumed chunks ends as one uninterrupted run, tabulated."""

import csv
import json
import os
import subprocess
import sys

from conftest import ROOT, TINY

from rsma_torchrl.trainers.loops import train

# the tiny scenario with 2 GTs on a small area: its DP optimum takes a fraction of a second; the study sets
# eval and checkpoints itself
STUDY_OVERRIDES = [o for o in TINY if not o.startswith(("eval.", "checkpoint."))] + [
    "env.num_gts=2", "env.area_x=100", "env.area_y=100", "eval.episodes=2", "eval.noise_seeds=0"]


def test_chunked_training_resumes_to_the_uninterrupted_run_and_tabulates_it(tmp_path, recipe_config):
    out = tmp_path / "study"
    cmd = [sys.executable, str(ROOT / "scripts" / "learning_study.py"), "ablation", "--only", "dqnrs-paper",
           "--out", str(out), "--episodes", "4", "--layouts", "2", "--every", "2", "--chunk", "2", *STUDY_OVERRIDES]
    done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True,
                          env={**os.environ, "OMP_NUM_THREADS": "1", "WANDB_SILENT": "true"})
    assert done.returncode == 0, done.stderr[-3000:]
    assert done.stdout.count("recipes/dqn.py") == 2 and done.stdout.count("resume=") == 1  # two chunks
    # the study's command line, uninterrupted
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
    assert (out / "curves.png").stat().st_size > 10_000
