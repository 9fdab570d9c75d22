"""The command line as people expect it: every recipe refuses an invalid option in one line, ``error: ...``, exit 2
(the traceback only under HYDRA_FULL_ERROR=1), and recipes/evaluate.py runs a policy file as it runs a checkpoint."""

import json
import os
import subprocess
import sys

import pytest
from conftest import ROOT, run_recipe

from rsma_torchrl.trainers.run_result import RunResult

POLICY = ROOT / "results" / "demonstrations" / "imitation-mlp-500" / "seed_0" / "policy.pt"
# (recipe, one invalid option, the start of its one line)
REFUSALS = [
    ("gdrs.py", "threads=0", "error: threads=0 is invalid: must be an integer >= 1"),
    ("ppo.py", "env.num_gts=0", "error: ScenarioConfig.num_gts=0 is invalid"),
    ("dqn.py", "loss.tau=2.0", "error: loss.tau=2.0 is invalid"),
    ("experiments.py", "figure=study profile=final row=gdrs-paper threads=0", "error: threads=0 is invalid"),
    ("imitate.py", "mish=relu", "error: mish='relu' is invalid: must be one of"),
    ("demonstrations.py", "dataset_id=nonamespace", "error: dataset_id='nonamespace' is invalid: must be "
                                                    "namespace/name-v<version>"),
    ("evaluate.py", "policy=centroid exact_allocation=3", "error: exact_allocation=3 is invalid: must be true or"),
    ("reference.py", "env.r_min=-1.0", "error: ScenarioConfig.r_min=-1.0 is invalid"),
    ("diagnose.py", "", "error: run=None is invalid"),
]


# runs each recipe as ``python recipes/<name> ...`` would, one after another in one interpreter (one import of torch
# for all nine, not nine): its exit code and what it printed on stderr
EACH_RECIPE = """
import contextlib, io, json, runpy, sys
from hydra.core.global_hydra import GlobalHydra
results = []
for recipe, arguments in json.loads(sys.argv[1]):
    sys.argv, stderr, code = [recipe, *arguments], io.StringIO(), None
    with contextlib.redirect_stderr(stderr):
        try:
            runpy.run_path(recipe, run_name="__main__")
        except SystemExit as exit:
            code = exit.code
    GlobalHydra.instance().clear()
    results.append([code, stderr.getvalue()])
print(json.dumps(results))
"""


@pytest.mark.long(30)
def test_every_recipe_refuses_an_invalid_option_in_one_line(tmp_path):
    env = {**os.environ, "OMP_NUM_THREADS": "1", "MINARI_DATASETS_PATH": str(tmp_path / "minari"),
           "RSMA_TORCHRL_CACHE": str(tmp_path / "cache")}
    env.pop("HYDRA_FULL_ERROR", None)
    where = [f"hydra.run.dir={tmp_path / 'run'}", f"hydra.sweep.dir={tmp_path / 'sweep'}"]
    runs = [[str(ROOT / "recipes" / recipe), [*where, *option.split()]] for recipe, option, _ in REFUSALS]
    proc = subprocess.run([sys.executable, "-c", EACH_RECIPE, json.dumps(runs)], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-3000:]
    for (recipe, _, line), (code, stderr) in zip(REFUSALS, json.loads(proc.stdout.strip().splitlines()[-1])):
        assert code == 2, (recipe, stderr[-2000:])
        assert stderr.strip().startswith(line) and len(stderr.strip().splitlines()) == 1, (recipe, stderr)
        assert "Traceback" not in stderr, recipe
    assert not (tmp_path / "minari").exists() and not (tmp_path / "cache").exists()  # refused before any solve


def test_the_traceback_comes_back_under_hydra_full_error(tmp_path):
    env = {**os.environ, "OMP_NUM_THREADS": "1", "HYDRA_FULL_ERROR": "1"}
    cmd = [sys.executable, str(ROOT / "recipes" / "gdrs.py"), f"hydra.run.dir={tmp_path}", "threads=0"]
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode != 0 and "Traceback" in proc.stderr and "threads=0 is invalid" in proc.stderr


@pytest.mark.long(40)
def test_evaluate_runs_a_policy_file_as_its_imitation_run_judged_it(tmp_path):
    """The committed cloned policy on its first two held-out layouts: the optimality its eval.json records; with
    the exact allocation, its motions at least as good on each layout as the DP's own allocation would allow."""
    proc = run_recipe("evaluate.py", tmp_path / "alone", f"checkpoint={POLICY}", "layouts=fixed", "layout_seed=0",
                      "episodes=2")
    assert proc.returncode == 0, proc.stderr[-2000:]
    report = json.loads((tmp_path / "alone" / "metrics.json").read_text())
    held_out = RunResult.read(POLICY.parent / "eval.json").held_out
    assert report["policy"] == "imitation-mlp-500/seed_0"
    assert report["episodes"]["optimality"] == pytest.approx(list(held_out["optimality"][:2]), rel=1e-5)
    proc = run_recipe("evaluate.py", tmp_path / "exact", f"checkpoint={POLICY}", "layouts=fixed", "layout_seed=0",
                      "episodes=2", "exact_allocation=true")
    assert proc.returncode == 0, proc.stderr[-2000:]
    exact = json.loads((tmp_path / "exact" / "metrics.json").read_text())
    assert exact["policy"] == "imitation-mlp-500/seed_0 + exact allocation"
    assert all(0.9 < value <= 1 + 1e-6 for value in exact["episodes"]["optimality"])
