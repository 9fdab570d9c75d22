"""The named benchmark suite: answer keys that match their families' definitions, a scorer that reproduces them, and
held-out layouts no committed run trained on."""

import dataclasses
import math
from pathlib import Path

import pytest
import yaml
from conftest import ROOT
from test_committed_runs import FAMILY_RESULTS, recorded_runs

from rsma_torchrl import benchmark
from rsma_torchrl.benchmark import (
    ANSWER_KEYS_DIR,
    FAMILIES,
    HELD_OUT_SEEDS,
    SCORE_KINDS,
    answer_key,
    family,
    gym_id,
    score,
)
from rsma_torchrl.envs.config import OBSERVATION_FIELDS, ScenarioConfig
from rsma_torchrl.envs.physics.slot import GroundTerminals
from rsma_torchrl.solvers import REFERENCE_POLICIES, reference_policy
from rsma_torchrl.solvers.optimum import dp_optimum
from rsma_torchrl.trainers.checkpoint import upgrade_config
from rsma_torchrl.trainers.hydra_config import scenario

SOLVED = [name for name in FAMILIES if (ANSWER_KEYS_DIR / f"{name}.json").is_file()]


def test_every_family_has_an_answer_key_solved_for_its_definition():
    assert SOLVED == list(FAMILIES)
    for name in SOLVED:
        key = answer_key(name)
        assert key["layout_seeds"] == list(family(name).layout_seeds) and len(key["layouts"]) == len(HELD_OUT_SEEDS)
        assert all(layout["exact"] for layout in key["layouts"]) and key["commit"]


def test_a_changed_family_definition_is_caught(monkeypatch):
    changed = dataclasses.replace(FAMILIES["default"], scenario=FAMILIES["default"].scenario.replace(r_min=0.3))
    monkeypatch.setitem(benchmark.FAMILIES, "default", changed)
    with pytest.raises(ValueError, match="another definition of family 'default'.*give a changed one a new name"):
        answer_key("default")
    other = dataclasses.replace(changed, scenario=FAMILIES["scarce"].scenario, layout_seeds=HELD_OUT_SEEDS[:3])
    monkeypatch.setitem(benchmark.FAMILIES, "default", other)
    with pytest.raises(ValueError, match="another definition"):
        answer_key("default")


@pytest.mark.parametrize("name", ["default", "scarce"])
def test_scoring_the_centroid_reproduces_the_committed_key(name):
    rows = score(lambda env: reference_policy("centroid", env), name)
    key = answer_key(name)
    for row, committed, layout in zip(rows, key["heuristics"]["centroid"], key["layouts"]):
        assert math.isclose(row["return"], committed, rel_tol=1e-5)
        assert math.isclose(row["optimality"], committed / layout["return"], rel_tol=1e-5)


@pytest.mark.parametrize("name", ["default", "crowded"])
def test_a_layouts_optimum_solved_again_equals_the_key(name):
    """The committed optima (K = 3 and 5, solved by the enumeration before the frontier search) solved again."""
    fam, key = family(name), answer_key(name)
    terminals = GroundTerminals(*(value[0] for value in fam.env(fam.layout_seeds[0]).terminals))
    assert math.isclose(dp_optimum(fam.scenario, terminals)["return"], key["layouts"][0]["return"], rel_tol=1e-5)


def test_a_seed_outside_the_family_is_refused():
    with pytest.raises(ValueError, match="seed=0 is invalid for family 'default'"):
        family("default").env(0)
    with pytest.raises(ValueError, match="family='nope' is invalid"):
        family("nope")


def test_the_held_out_layouts_are_disjoint_from_every_committed_runs_layouts():
    used = set()
    generalisation = sorted((ROOT / "results").glob("generalisation/**/config.yaml"))
    records = [record for _, record in recorded_runs()] + generalisation
    for record in map(Path, records):
        config = yaml.safe_load(record.read_text())["config"]
        first = config.get("env_seed") if config.get("env_seed") is not None else config["seed"]
        used |= set(range(first, first + config.get("population", 1)))
        if config["env"].get("layout") == "random":
            first = config["eval"]["layout_seed"]
            used |= set(range(first, first + config["eval"]["episodes"]))
    assert used and not used & set(HELD_OUT_SEEDS)


@pytest.mark.parametrize("name", sorted(FAMILIES))
def test_each_familys_config_group_is_its_definition(name, recipe_config):
    """``family=<name>`` (recipes/conf/family/) trains on the family's scenario and its held-out layouts from the
    first, so the per-layout runs of results/benchmark/learning/ are scored on what the answer key solved."""
    cfg = recipe_config("figure=study", "profile=final", "row=sac-mlp-paper", f"family={name}", name="experiments")
    assert scenario(cfg) == FAMILIES[name].scenario
    assert list(range(cfg.env_seed, cfg.env_seed + cfg.population)) == list(HELD_OUT_SEEDS[:cfg.population])
    assert cfg.family.name == name and cfg.results_dir == f"results/benchmark/learning/{name}"


def test_the_familys_per_layout_runs_train_on_its_layouts():
    """The one use of the held-out layouts in training: a family's per-layout rows (trained and scored on each layout,
    as the study's are on layouts 0-4); none of them draws random layouts."""
    for member, record in recorded_runs(FAMILY_RESULTS):
        config = yaml.safe_load(record.read_text())["config"]
        index = int(member.name.split("_")[1]) if member.name.startswith("member_") else 0
        layout = config["env_seed"] + (0 if record.parent == member else index)  # a member's own config: its seed
        assert layout == HELD_OUT_SEEDS[index], member
        assert config["env"].get("layout", "fixed") == "fixed" and layout in HELD_OUT_SEEDS, member
        name = member.relative_to(FAMILY_RESULTS).parts[0]
        assert ScenarioConfig.from_dict(upgrade_config(config)["env"]) == FAMILIES[name].scenario, member


def test_the_familys_cross_layout_policies_never_saw_a_held_out_layout():
    """results/benchmark/cross_layout/<family>/<run>/seed_<i>/: one policy for every layout of the family's scenario
    (recipes/imitate.py), its demonstration layouts disjoint from the held-out ones it is judged on, and read into
    the learners' table (recipes/benchmark.py --learners) against the answer key's optima."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("benchmark_recipe", ROOT / "recipes" / "benchmark.py")
    recipe = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(recipe)
    runs = sorted((ROOT / "results" / "benchmark" / "cross_layout").glob("*/*/seed_*/config.yaml"))
    assert runs
    for record in runs:
        config = yaml.safe_load(record.read_text())["config"]
        name, imitation = record.parents[2].name, config["imitation"]
        trained = range(imitation["first_seed"], imitation["first_seed"] + imitation["layouts"])
        held_out = range(imitation["held_out_seed"], imitation["held_out_seed"] + imitation["held_out"])
        assert not set(trained) & set(HELD_OUT_SEEDS) and set(held_out) <= set(HELD_OUT_SEEDS), record
        observed = ScenarioConfig.from_dict(config["env"]).replace(observe_tasks=False, layout="fixed")
        assert observed == FAMILIES[name].scenario, record
        layouts = {layout["seed"]: layout for layout in answer_key(name)["layouts"]}
        rows = recipe.cross_layout_rows(name, layouts, list(held_out))
        assert {row["layout"] for row in rows} == set(held_out)
        assert all(0 < row["optimality"] <= 1 + 1e-6 for row in rows)


def test_add_heuristics_scores_what_a_key_lacks_and_rewrites_nothing(tmp_path, monkeypatch):
    """recipes/benchmark.py --add-heuristics: a key without centroid-exact gets it (the committed scores again, to
    1e-5) with the commit that scored it; the heuristics it had are left as they were."""
    import importlib.util
    import json

    spec = importlib.util.spec_from_file_location("benchmark_recipe", ROOT / "recipes" / "benchmark.py")
    recipe = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(recipe)
    committed = answer_key("default")
    lacking = json.loads(json.dumps(committed))
    del lacking["heuristics"]["centroid-exact"], lacking["heuristics_commit"]
    lacking["heuristics"]["centroid"] = [0.0] * len(HELD_OUT_SEEDS)  # a score already there is never rescored
    (tmp_path / "default.json").write_text(json.dumps(lacking))
    monkeypatch.setattr(recipe, "ANSWER_KEYS_DIR", tmp_path)
    monkeypatch.setattr(benchmark, "ANSWER_KEYS_DIR", tmp_path)
    key = json.loads(recipe.add_heuristics("default", "abc123").read_text())
    assert key["heuristics"]["centroid"] == [0.0] * len(HELD_OUT_SEEDS) and key["heuristics_commit"] == {
        "centroid-exact": "abc123"}
    for new, old in zip(key["heuristics"]["centroid-exact"], committed["heuristics"]["centroid-exact"]):
        assert math.isclose(new, old, rel_tol=1e-5)


def test_every_saved_score_is_of_a_policy_that_never_saw_the_familys_held_out_layouts():
    """results/benchmark/scores/<family>/<method>.csv: one row per held-out layout of the family; a cloned
    policy's imitation run learned on layouts (demonstrations, validation) none of which is held out, on the
    family's scenario; an RL policy trained on the family's gym id, which refuses the held-out layouts
    (tests/test_benchmark_gym.py)."""
    from rsma_torchrl.experiments.aggregate import read_csv

    saved = sorted((ROOT / "results" / "benchmark" / "scores").glob("*/*.csv"))
    assert saved
    for path in saved:
        rows = read_csv(path)
        name = path.parent.name
        assert [r["layout"] for r in rows] == list(FAMILIES[name].layout_seeds), path
        assert len({r["policy"] for r in rows}) == 1 and len({r["commit"] for r in rows}) == 1, path
        assert len({r["kind"] for r in rows}) == 1 and rows[0]["kind"] in SCORE_KINDS, path
        if rows[0]["kind"] == "training-free":
            assert rows[0]["policy"].removesuffix(" + exact allocation") in REFERENCE_POLICIES, path
            continue
        if rows[0]["kind"] == "one policy (RL)":
            assert f"on {gym_id(name)}," in rows[0]["policy"], path
            continue
        policy = ROOT / rows[0]["policy"].removesuffix(" + exact allocation")
        record = yaml.safe_load((policy.parent / "config.yaml").read_text())["config"]
        imitation = record["imitation"]
        learned = set(range(imitation["first_seed"], imitation["first_seed"] + imitation["layouts"]))
        learned |= set(range(imitation.get("validation_seed", 0),
                             imitation.get("validation_seed", 0) + imitation.get("validation", 0)))
        assert not learned & set(HELD_OUT_SEEDS), path
        # what it was cloned on: env's scenario, or each of imitation.families' (a mix of scenarios), unobserved
        learned_on = [FAMILIES[f].scenario for f in imitation.get("families", ())] or [
            ScenarioConfig.from_dict(record["env"]).replace(layout="fixed")]
        learned_on = [s.replace(**dict.fromkeys(OBSERVATION_FIELDS, False)) for s in learned_on]
        if record["actor"]["name"] == "set":  # one set actor for any K: cloned on a mix of K, of a family's rest
            learned_on = [s.replace(num_gts=FAMILIES[name].scenario.num_gts) for s in learned_on]
        assert FAMILIES[name].scenario in learned_on, path


def test_the_committed_leaderboard_comes_out_of_the_committed_results(tmp_path, monkeypatch):
    """recipes/benchmark.py --leaderboard from the committed keys, learners and scores (read through links, written
    to a temporary directory): the committed leaderboard.csv and .md, byte for byte; every family with a key is on
    it, centroid-exact among its rows."""
    import importlib.util

    from rsma_torchrl.experiments.aggregate import read_csv

    spec = importlib.util.spec_from_file_location("benchmark_recipe", ROOT / "recipes" / "benchmark.py")
    recipe = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(recipe)
    committed = ROOT / "results" / "benchmark"
    for name in ("learning", "cross_layout", "scores"):
        (tmp_path / name).symlink_to(committed / name)
    monkeypatch.setattr(recipe, "RESULTS", tmp_path)
    monkeypatch.setattr(recipe, "SCORES_DIR", tmp_path / "scores")
    recipe.leaderboard()
    for name in ("leaderboard.csv", "leaderboard.md"):
        assert (tmp_path / name).read_bytes() == (committed / name).read_bytes(), name
    rows = read_csv(committed / "leaderboard.csv")
    solved = {name for name in FAMILIES if (ANSWER_KEYS_DIR / f"{name}.json").is_file()}
    assert {r["family"] for r in rows} == solved
    assert all(any(r["family"] == name and r["method"] == "centroid-exact" for r in rows) for name in solved)
