"""Shared test fixtures: recipe configs composed in-process."""

import os
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
import torch
from hydra import compose, initialize_config_dir

from rsma_torchrl.cpus import available_cpus

ROOT = Path(__file__).resolve().parents[1]
# DP optima solved by the tests are cached here, never in the user's ~/.cache (recipe subprocesses inherit it)
os.environ.setdefault("RSMA_TORCHRL_CACHE", tempfile.mkdtemp(prefix="rsma-torchrl-cache-"))
# pytest-xdist runs one worker per core (pyproject's addopts): each worker's torch then takes one thread, as the
# recipe subprocesses do, so the workers do not slow each other down by oversubscribing the cores.
if os.environ.get("PYTEST_XDIST_WORKER"):
    torch.set_num_threads(1)
# A few 5-slot episodes with a 3-step chain: every recipe path in about a second.
TINY_CHAIN = "++actor.denoising_steps=3"
TINY = ["env.num_slots=5", "eval.every_episodes=2", "eval.episodes=2", "checkpoint.every_episodes=2",
        "replay.batch_size=8", TINY_CHAIN, "logger.log_interval=3", "logger.mode=disabled",
        "eval.optimality=false", "eval.noise_seeds=0"]


def run_recipe(recipe: str, run_dir: Path, *overrides: str) -> subprocess.CompletedProcess:
    """``python recipes/<recipe> hydra.run.dir=<run_dir> <overrides>`` as a user runs it, single-threaded."""
    env = {**os.environ, "WANDB_SILENT": "true", "PYTHONUNBUFFERED": "1", "OMP_NUM_THREADS": "1"}
    cmd = [sys.executable, str(ROOT / "recipes" / recipe), f"hydra.run.dir={run_dir}", *overrides]
    return subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_auto_num_workers(config):
    """``-n auto`` (pyproject's addopts) starts one worker per CPU of ``available_cpus``: xdist alone counts the
    affinity mask, which in a container with a CPU quota (a pod limited to 2 CPUs on a 64-core host) would
    start one worker per host core."""
    return available_cpus()


def pytest_collection_modifyitems(items):
    """The tests marked ``long(seconds)`` run first, the longest first: xdist (pyproject's addopts) hands the
    tests out one at a time to whichever worker is free, so the workers share the long tests and finish
    together, instead of one running them all or the longest one alone at the end."""
    def expected_seconds(item: pytest.Item) -> float:
        marker = item.get_closest_marker("long")
        return marker.args[0] if marker else 0

    items.sort(key=expected_seconds, reverse=True)


@pytest.fixture
def recipe_config():
    """Compose recipes/conf/<name>.yaml with overrides, as the recipe's command line would; with ``actor=mlp``,
    which has no chain (nor has actor=set), TINY's chain option is left out (the typed actor config refuses it)."""

    def make(*overrides: str, name: str = "gdrs"):
        if "actor=mlp" in overrides or "actor=set" in overrides:
            overrides = tuple(o for o in overrides if o != TINY_CHAIN)
        with initialize_config_dir(config_dir=str(ROOT / "recipes" / "conf"), version_base=None):
            return compose(config_name=name, overrides=list(overrides))

    return make
