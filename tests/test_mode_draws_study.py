"""scripts/mode_draws_study.py: one chain run reproduces the run's own evaluation, and N > 1 draws evaluate the
policy's mode over N runs, on every member of a population, with the rows of earlier runs kept."""

import csv
import importlib.util
import json
import sys

from conftest import ROOT
from test_learning_study import STUDY_OVERRIDES

from rsma_torchrl.trainers.loops import train


def test_one_draw_is_the_runs_own_evaluation_and_more_draws_are_the_policys_mode(tmp_path, recipe_config,
                                                                                monkeypatch):
    run_dir = tmp_path / "gdrs-tiny"
    train(recipe_config(*STUDY_OVERRIDES, "episodes=2", "population=2", "eval.every_episodes=2", "seed=3",
                        "env_seed=0", "checkpoint.every_episodes=2", "eval.optimality=true"), run_dir)  # layouts 0, 1
    spec = importlib.util.spec_from_file_location("mode_draws_study", ROOT / "scripts" / "mode_draws_study.py")
    study = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(study)
    out = tmp_path / "mode_draws.csv"
    with out.open("w", newline="") as f:  # a row of another run, kept
        writer = csv.DictWriter(f, study.FIELDS)
        writer.writeheader()
        for method, episodes in (("other", 2), ("gdrs-tiny", 1), ("gdrs-tiny", 2)):  # the last one is replaced
            writer.writerow({"method": method, "layout_seed": 0, "episodes": episodes, "draws": 1, "noise_seed": 0,
                             "return": 1.0, "optimality": 0.5})
    monkeypatch.setattr(sys, "argv", ["mode_draws_study.py", str(run_dir), "--draws", "1", "8", "--noise-seeds", "2",
                                      "--out", str(out), "--table", str(tmp_path / "none.csv")])
    study.main()
    rows = study.read_rows(out)
    assert [(r["method"], r["episodes"], r["layout_seed"], r["draws"], r["noise_seed"]) for r in rows] == [
        ("other", 2, 0, 1, 0), ("gdrs-tiny", 1, 0, 1, 0)] + [
        ("gdrs-tiny", 2, seed, draws, noise) for seed in (0, 1) for draws in (1, 8) for noise in (0, 1)]
    changed = []
    for seed in (0, 1):
        own = json.loads((run_dir / f"member_{seed}" / "eval.json").read_text())
        mine = {(r["draws"], r["noise_seed"]): r["optimality"] for r in rows if r["layout_seed"] == seed
                and r["method"] == "gdrs-tiny" and r["episodes"] == 2}
        assert abs(mine[1, 0] - own["optimality"]) < 1e-9
        changed.append(mine[8, 0] != mine[1, 0])
    assert any(changed), "8 draws evaluated the same actions as one"
