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
from rsma_torchrl.benchmark import HELD_OUT_SEEDS
from rsma_torchrl.trainers.checkpoint import upgrade_config

RESULTS = ROOT / "results" / "learning"
FAMILY_RESULTS = ROOT / "results" / "benchmark" / "learning"  # <family>/<row>/: per-layout rows on a family's layouts
# what a run sets for itself beside its row (budget, schedule, seeds, speed options), not part of a row's meaning
RUN_FIELDS = ("episodes", "population", "seed", "env_seed", "mish", "threads", "resume", "exp_name", "logger",
              "checkpoint", ("eval", "every_episodes"), ("eval", "optimality"))
# what the experiments pipeline adds beside the training config
PIPELINE_FIELDS = ("method", "figure", "profile", "results_dir", "threads", "chunk_episodes", "family")


def without_run_fields(config: dict) -> dict:
    config = copy.deepcopy(config)
    for field in RUN_FIELDS:
        if isinstance(field, tuple):
            config[field[0]].pop(field[1], None)
        else:
            config.pop(field, None)
    return config


def recorded_runs(results: Path = RESULTS) -> list[tuple[Path, Path]]:
    """(member directory with an eval.json, the config.yaml that records it: its own, else its row's), of the study's
    parts (``results/learning/<part>/``) or the benchmark families' (``FAMILY_RESULTS``)."""
    runs = []
    for result in sorted(results.glob("*/*/**/eval.json")):
        member = result.parent
        row = member if member.parent.parent == results else member.parent
        runs.append((member, member / "config.yaml" if (member / "config.yaml").is_file() else row / "config.yaml"))
    return runs


def row_of(record: Path) -> str:
    return (record.parent.parent if record.parent.name.startswith("member_") else record.parent).name


def test_every_committed_run_records_a_config_and_a_commit():
    runs = recorded_runs() + recorded_runs(FAMILY_RESULTS)
    assert len(runs) > 250
    for member, record in runs:
        assert record.is_file(), f"{member} has no config.yaml (nor its row)"
        processes = yaml.safe_load(record.read_text())["processes"]
        assert processes and all(re.fullmatch("[0-9a-f]{40}", p["commit"]) for p in processes), record


@pytest.mark.long(40)
def test_every_committed_row_resolves_to_the_configuration_it_ran_with(recipe_config):
    """``figure=study row=<row>`` composes each committed row's training config as its run recorded it (seeds
    included, where a row names other training seeds); only the budget and schedule fields are the run's own."""
    studies = [(record, ()) for record in sorted({record for _, record in recorded_runs()})]
    families = [(record, (f"family={record.relative_to(FAMILY_RESULTS).parts[0]}",))
                for record in sorted({record for _, record in recorded_runs(FAMILY_RESULTS)})]
    for record, family in studies + families:
        row = row_of(record)
        assert (ROOT / "recipes" / "conf" / "row" / f"{row}.yaml").is_file(), f"{record}: row {row!r} has no config"
        recorded = yaml.safe_load(record.read_text())["config"]
        composed = OmegaConf.to_container(recipe_config("figure=study", "profile=final", f"row={row}", *family,
                                                        name="experiments"), resolve=True)
        composed = {k: v for k, v in composed.items() if k not in PIPELINE_FIELDS}
        recorded = {k: v for k, v in upgrade_config(recorded).items() if k not in PIPELINE_FIELDS}
        assert without_run_fields(composed) == without_run_fields(recorded), row
        member = int(record.parent.name.split("_")[1]) if record.parent.name.startswith("member_") else 0
        if family:  # a family's rows train on its held-out layouts, from the first (a member's config: its own)
            assert composed["env_seed"] + member == recorded["env_seed"] == HELD_OUT_SEEDS[member], record
        named_seed = re.search(r"-seed(\d+)$", row)
        if named_seed:  # member i of a population records its own seed, the row's + i
            assert composed["seed"] == int(named_seed.group(1)) == recorded["seed"] - member, row
