"""results/any_k/: its tables come out of the committed runs and scores, and every any-K policy acts at K it was
never trained at (the runs' own judgement: tests/test_set_actor.py trains one)."""

import importlib.util

from conftest import ROOT

from rsma_torchrl.experiments.aggregate import read_csv


def any_k_recipe():
    spec = importlib.util.spec_from_file_location("any_k_recipe", ROOT / "recipes" / "any_k.py")
    recipe = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(recipe)
    return recipe


def test_the_committed_any_k_tables_come_out_of_the_committed_results(tmp_path, monkeypatch):
    """recipes/any_k.py --table from the committed runs, saved scores and extra_k.csv (read through links, written
    to a temporary directory): layouts.csv, summary.csv and comparisons.csv byte for byte, centroid-exact on every
    family."""
    recipe = any_k_recipe()
    committed = ROOT / "results" / "any_k"
    for entry in committed.iterdir():
        if entry.is_dir() or entry.name == "extra_k.csv":
            (tmp_path / entry.name).symlink_to(entry)
    monkeypatch.setattr(recipe, "RESULTS", tmp_path)
    rows = recipe.table_rows()
    recipe.write_csv(rows, tmp_path / "layouts.csv")
    recipe.write_csv(recipe.summary(rows), tmp_path / "summary.csv")
    recipe.write_csv(recipe.comparisons(rows), tmp_path / "comparisons.csv")
    for name in ("layouts.csv", "summary.csv", "comparisons.csv"):
        assert (tmp_path / name).read_bytes() == (committed / name).read_bytes(), name
    summary = read_csv(committed / "summary.csv")
    families = {r["family"] for r in summary}
    assert all(any(r["family"] == f and r["method"] == "centroid-exact" for r in summary) for f in families)
    trained = {k for dirs in recipe.runs().values() for k in recipe.trained_k(dirs[0])}
    assert any(r["num_gts"] not in trained and r["method"].startswith("any-k") for r in summary)
