"""Table membership is data: the study rows' YAML says which committed tables each is in, no row name is written
in the package's or the recipes' Python, and the headline comes out as committed."""

import re

import pytest
import yaml
from conftest import ROOT

from rsma_torchrl.analysis.row_tables import RowTables

ROWS = ROOT / "recipes" / "conf" / "row"


def test_no_row_name_appears_in_the_python_of_the_package_or_the_recipes():
    names = sorted((p.stem for p in ROWS.glob("*.yaml")), key=len, reverse=True)
    pattern = re.compile(r"(?<![\w.-])(" + "|".join(map(re.escape, names)) + r")(?![\w-]|\.\d)")
    found = [f"{path.relative_to(ROOT)}:{i}: {m.group(1)}"
             for folder in ("rsma_torchrl", "recipes") for path in sorted((ROOT / folder).rglob("*.py"))
             for i, line in enumerate(path.read_text().splitlines(), 1) for m in pattern.finditer(line)]
    assert not found, "\n".join(found)


def test_every_table_entry_names_rows_that_exist():
    tables = RowTables.read(ROWS)
    names = {p.stem for p in ROWS.glob("*.yaml")}
    assert len(tables.table("headline")) >= 8 and len(tables.table("ranking")) >= 8
    for entry in tables.entries:
        assert entry.row in names
        for key in ("over", "compare_with"):
            assert entry.get(key, entry.row) in names, entry
    assert [e.row for e in tables.table("headline") if e.get("baseline")] == ["gdrs-paper"]
    fixed_noise = {"actor": {"name": "diffusion", "loss_noise": "fixed"}}
    assert tables.paper_of("gdrs-nstep3", fixed_noise) == "gdrs-paper-fixed-noise"
    assert tables.paper_of("gdrs-nstep3", {"actor": {"name": "diffusion", "loss_noise": "fresh"}}) == "gdrs-paper"
    assert tables.paper_of("sac-mlp-nstep3", fixed_noise) == "sac-mlp-paper"


def _rows_dir(tmp_path, *entries):
    for row, tables in entries:
        (tmp_path / f"{row}.yaml").write_text(yaml.safe_dump({"method": {"name": row, "tables": tables}}))
    return tmp_path


@pytest.mark.parametrize("entries, message", [
    ((("a", [{"table": "headlines", "order": 1}]),), "table='headlines' is invalid: must be one of"),
    ((("a", [{"table": "ranking", "order": "1"}]),), "order='1' of table 'ranking' is invalid: must be an integer"),
    ((("a", [{"table": "warm_start", "order": 1}]), ("b", [{"table": "warm_start", "order": 1}])),
     "order=1 of table 'warm_start' is invalid: rows 'a' and 'b' both take it"),
])
def test_a_bad_table_entry_is_refused_naming_it(tmp_path, entries, message):
    with pytest.raises(ValueError, match=message):
        RowTables.read(_rows_dir(tmp_path, *entries))


def test_a_row_joins_a_table_by_its_yaml_alone(tmp_path):
    rows = _rows_dir(tmp_path, *((row, [{"table": "warm_start", "order": order}]) for row, order in
                                 (("b", 2), ("a", 5), ("c", 3))))
    assert [e.row for e in RowTables.read(rows).table("warm_start")] == ["b", "c", "a"]


@pytest.mark.long(40)
def test_the_headline_comes_out_as_committed():
    from rsma_torchrl.analysis.study import Headline, headline, headline_markdown, headline_rows, ranking

    table = Headline.of(RowTables.read(ROWS), yaml.safe_load((ROOT / "recipes" / "conf" / "tables.yaml").read_text())[
        "headline"])
    rows = headline_rows(ROOT / "results" / "learning", table)
    text = headline_markdown(headline(rows, table), ranking(rows, table.claims), table.baseline, table.baseline_label)
    assert text == (ROOT / "results" / "learning" / "headline.md").read_text()


def test_the_parts_references_are_the_rows_that_say_so():
    tables = RowTables.read(ROWS)
    assert tables.references_of("explore") == tables.references_of("screen") == [
        "gdrs-paper-fixed-noise", "gdrs-T5", "gdrs-tuned", "sac-mlp-paper"]
    assert tables.references_of("final") == []


@pytest.mark.long(40)
def test_the_final_part_comes_out_as_committed(tmp_path):
    """The study's final part rebuilt from its committed runs (recipes/aggregate.py --study final, into a copy):
    the same runs.csv and summary.csv, byte for byte."""
    import shutil

    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from rsma_torchrl.analysis.study import write_part

    shutil.copytree(ROOT / "results" / "learning" / "final", tmp_path / "final")
    with initialize_config_dir(config_dir=str(ROOT / "recipes" / "conf"), version_base=None):
        cfg = compose("experiments", overrides=["figure=study", "profile=final"])
    figure = OmegaConf.to_container(cfg.figure, resolve=True)
    write_part(tmp_path / "final", RowTables.read(ROWS), cfg.episodes, cfg.population, figure["pairs"],
               figure["references"])
    for name in ("runs.csv", "summary.csv"):
        assert (tmp_path / "final" / name).read_bytes() == (ROOT / "results" / "learning" / "final" / name).read_bytes()
