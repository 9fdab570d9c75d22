"""curves.csv: one file per run, a row per (family, step), exact enough to rebuild every table."""

import math

import pytest

from rsma_torchrl.trainers.curves import CurvesFile, curve, read_curves


def test_rows_round_trip_with_empty_cells_for_metrics_a_family_does_not_log(tmp_path):
    curves = CurvesFile(tmp_path)
    curves.log({"eval/return": 412.345678912, "eval/optimality": 0.9}, 25)
    curves.log({"train/return": 100.0, "train/eta": 1.5}, 1)
    curves.log({"update/loss_actor": -2.5}, 100)
    curves.flush()
    rows = read_curves(tmp_path / "curves.csv")
    assert [(r["family"], r["step"]) for r in rows] == [("train", 1), ("eval", 25), ("update", 100)]
    assert math.isnan(rows[0]["optimality"]) and rows[0]["eta"] == 1.5
    assert rows[1]["return"] == pytest.approx(412.345678912, rel=1e-7)  # 7 significant digits
    assert curve(tmp_path, "eval", "optimality") == [(25, 0.9)] and curve(tmp_path, "train", "optimality") == []


def test_a_resumed_file_keeps_its_rows_up_to_the_checkpoint_only(tmp_path):
    curves = CurvesFile(tmp_path)
    for episode in (1, 2, 3):
        curves.log({"train/return": float(episode)}, episode)
    curves.log({"update/loss_qvalue": 1.0}, 150)
    curves.flush()
    resumed = CurvesFile(tmp_path, keep_existing=True)
    resumed.drop_after({"train": 2, "eval": 2, "update": 100, "speed": 100})
    resumed.flush()
    assert curve(tmp_path, "train", "return") == [(1, 1.0), (2, 2.0)] and curve(tmp_path, "update", "loss_qvalue") == []
    assert CurvesFile(tmp_path).rows == {}  # a fresh run does not take an earlier run's rows


def test_the_archived_gzip_reads_as_the_plain_file_and_is_byte_reproducible(tmp_path):
    curves = CurvesFile(tmp_path)
    curves.log({"eval/return": 1.25}, 2)
    curves.flush(tmp_path / "curves.csv.gz")
    first = (tmp_path / "curves.csv.gz").read_bytes()
    curves.flush(tmp_path / "curves.csv.gz")
    assert (tmp_path / "curves.csv.gz").read_bytes() == first
    assert curve(tmp_path, "eval", "return") == [(2, 1.25)]


@pytest.mark.parametrize("name", ["return", "bogus/return", "eval/"])
def test_a_scalar_without_a_known_family_is_refused(tmp_path, name):
    with pytest.raises(ValueError, match="must be '<family>/<metric>'"):
        CurvesFile(tmp_path).log({name: 1.0}, 1)
