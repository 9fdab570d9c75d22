"""Every committed learning run records its configuration and commit, and its row's name still resolves to it:
a named agent or default that changed meaning would fail here (make a new name instead)."""

import copy
import importlib.util
import re
from pathlib import Path

import pytest
import yaml
from conftest import ROOT
from omegaconf import OmegaConf

RESULTS = ROOT / "results" / "learning"
# what a run sets for itself beside its row (budget, schedule, seeds, speed options), not part of a row's meaning
RUN_FIELDS = ("episodes", "population", "seed", "env_seed", "mish", "resume", "exp_name", "logger", "checkpoint",
              ("eval", "every_episodes"), ("eval", "optimality"))


def load_study():
    spec = importlib.util.spec_from_file_location("learning_study", ROOT / "scripts" / "learning_study.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def without_run_fields(config: dict) -> dict:
    config = copy.deepcopy(config)
    for field in RUN_FIELDS:
        if isinstance(field, tuple):
            config[field[0]].pop(field[1], None)
        else:
            config.pop(field, None)
    return config


def recorded_runs() -> list[tuple[Path, Path]]:
    """(member directory with an eval.json, the config.yaml that records it: its own, else its row's)."""
    runs = []
    for result in sorted(RESULTS.glob("*/*/**/eval.json")):
        member = result.parent
        row = member if member.parent.parent == RESULTS else member.parent
        runs.append((member, member / "config.yaml" if (member / "config.yaml").is_file() else row / "config.yaml"))
    return runs


def test_every_committed_run_records_a_config_and_a_commit():
    runs = recorded_runs()
    assert len(runs) > 250
    for member, record in runs:
        assert record.is_file(), f"{member} has no config.yaml (nor its row)"
        processes = yaml.safe_load(record.read_text())["processes"]
        assert processes and all(re.fullmatch("[0-9a-f]{40}", p["commit"]) for p in processes), record


@pytest.mark.long(40)
def test_every_committed_row_resolves_to_the_configuration_it_ran_with(recipe_config):
    study = load_study()
    for record in sorted({record for _, record in recorded_runs()}):
        row = (record.parent.parent if record.parent.name.startswith("member_") else record.parent).name
        assert row in study.ABLATIONS, f"{record}: row {row!r} is not defined in scripts/learning_study.py"
        recipe, overrides = study.ABLATIONS[row]
        recorded = yaml.safe_load(record.read_text())["config"]
        composed = recipe_config(*overrides, name=recipe.removesuffix(".py"))
        assert without_run_fields(OmegaConf.to_container(composed, resolve=True)) == without_run_fields(recorded), row
