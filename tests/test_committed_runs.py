"""Every committed learning run records its configuration and commit, and its row's name still resolves to it:
a named agent or default that changed meaning would fail here (make a new name instead)."""

import copy
import re
from pathlib import Path

import pytest
import yaml
from conftest import ROOT
from omegaconf import OmegaConf

import rsma_torchrl.experiments  # noqa: F401  (the env group and the ${abspath:} resolver that figure=study uses)
from rsma_torchrl.trainers.checkpoint import upgrade_config

RESULTS = ROOT / "results" / "learning"
# what a run sets for itself beside its row (budget, schedule, seeds, speed options), not part of a row's meaning
RUN_FIELDS = ("episodes", "population", "seed", "env_seed", "mish", "threads", "resume", "exp_name", "logger",
              "checkpoint", ("eval", "every_episodes"), ("eval", "optimality"))
# what the experiments pipeline adds beside the training config
PIPELINE_FIELDS = ("method", "figure", "profile", "results_dir", "threads", "chunk_episodes")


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
    """``figure=study row=<row>`` composes each committed row's training config as its run recorded it (seeds
    included, where a row names other training seeds); only the budget and schedule fields are the run's own."""
    for record in sorted({record for _, record in recorded_runs()}):
        row = (record.parent.parent if record.parent.name.startswith("member_") else record.parent).name
        assert (ROOT / "recipes" / "conf" / "row" / f"{row}.yaml").is_file(), f"{record}: row {row!r} has no config"
        recorded = yaml.safe_load(record.read_text())["config"]
        composed = OmegaConf.to_container(recipe_config("figure=study", "profile=final", f"row={row}",
                                                        name="experiments"), resolve=True)
        composed = {k: v for k, v in composed.items() if k not in PIPELINE_FIELDS}
        recorded = upgrade_config(recorded)
        assert without_run_fields(composed) == without_run_fields(recorded), row
        named_seed = re.search(r"-seed(\d+)$", row)
        if named_seed:
            assert composed["seed"] == int(named_seed.group(1)) == recorded["seed"], row
