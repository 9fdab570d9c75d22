"""The regime map through the experiments pipeline: every axis grid composes, and a tiny axis run writes the tidy
table, its summary and the figure."""

import os
import subprocess
import sys

import pytest
from conftest import ROOT
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.experiments.aggregate import read_csv

CONF = ROOT / "recipes" / "conf"
AXES = sorted(p.stem for p in (CONF / "grid" / "regime_map").glob("*.yaml"))


@pytest.mark.parametrize("axis", AXES)
def test_every_axis_grid_composes_to_valid_scenarios_and_records_every_parameter(axis):
    with initialize_config_dir(config_dir=str(CONF), version_base=None):
        cfg = compose("experiments", overrides=["figure=regime_map", "profile=map", f"grid=regime_map/{axis}"],
                      return_hydra_config=True)
    assert str(cfg.hydra.sweeper.params.method).split(",") == ["dp", "centroid", "hover", "greedy"]
    assert cfg.population >= 10  # layouts per point
    assert cfg.axis == "corners" or cfg.axis in cfg.hydra.sweeper.params
    for key in cfg.figure.params:
        assert OmegaConf.select(cfg, key) is not None, key
    ScenarioConfig(**{k: tuple(v) if isinstance(v, list) else v
                      for k, v in OmegaConf.to_container(cfg.env, resolve=True).items() if k != "gt_positions"})


@pytest.mark.long(30)
def test_an_axis_run_writes_the_map_with_the_optimum_at_one(tmp_path):
    cmd = [sys.executable, str(ROOT / "recipes" / "experiments.py"), "figure=regime_map", "profile=map",
           "grid=regime_map/f_gt", "method=dp,centroid", "env.f_gt=1.0,50.0", "population=2", "env.num_slots=8",
           "env.num_gts=2", "env.area_x=200.0", "env.area_y=200.0", f"hydra.sweep.dir={tmp_path / 'map' / 'f_gt'}",
           f"results_dir={tmp_path / 'results'}", "threads=1"]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600,
                          env={**os.environ, "OMP_NUM_THREADS": "1"})
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    rows = read_csv(tmp_path / "results" / "regime_map.csv")
    assert len(rows) == 2 * 2 * 2 and {r["axis"] for r in rows} == {"env.f_gt"}
    assert {(r["value"], r["method"], r["layout"]) for r in rows} == {
        (v, m, s) for v in (1.0, 50.0) for m in ("dp", "centroid") for s in (0, 1)}
    assert all(r["optimality"] == pytest.approx(1.0, abs=1e-6) for r in rows if r["method"] == "dp")
    assert all(0 < r["optimality"] <= 1 + 1e-6 and len(r["commit"]) == 40 for r in rows)
    summary = read_csv(tmp_path / "results" / "regime_map_summary.csv")
    assert [(r["value"], r["method"]) for r in summary] == [(1.0, "dp"), (1.0, "centroid"), (50.0, "dp"),
                                                             (50.0, "centroid")]
    assert all(r["optimality_min"] <= r["optimality_mean"] for r in summary)
    assert (tmp_path / "results" / "regime_map.png").stat().st_size > 1000


def test_the_written_map_is_merged_a_point_run_again_replacing_its_rows(tmp_path):
    from rsma_torchrl.experiments.regime_map import merged_rows

    def row(axis, value, method, layout, optimality):
        return {"axis": axis, "value": value, "method": method, "layout": layout, "optimality": optimality}

    written = [row("env.num_gts", 5, "dp", 0, 1.0), row("env.num_gts", 5, "greedy", 0, 0.9),
               row("env.f_gt", 1.0, "greedy", 0, 0.8)]
    new = [row("env.num_gts", 5, "greedy", 0, 0.95), row("env.num_gts", 20, "dp", 0, 1.0)]
    merged = merged_rows(new, written)
    assert [(r["axis"], r["value"], r["method"], r["optimality"]) for r in merged] == [
        ("env.num_gts", 5, "greedy", 0.95), ("env.num_gts", 20, "dp", 1.0), ("env.num_gts", 5, "dp", 1.0),
        ("env.f_gt", 1.0, "greedy", 0.8)]


def test_an_empty_run_root_rewrites_the_committed_map_byte_identical(tmp_path):
    import shutil

    from rsma_torchrl.experiments.regime_map import write_regime_map

    (tmp_path / "root").mkdir()
    shutil.copy(ROOT / "results" / "benchmark" / "regime_map.csv", tmp_path / "regime_map.csv")
    params = list(OmegaConf.load(CONF / "figure" / "regime_map.yaml").figure.params)
    write_regime_map(tmp_path / "root", tmp_path, params)
    for name in ("regime_map.csv", "regime_map_summary.csv"):
        assert (tmp_path / name).read_bytes() == (ROOT / "results" / "benchmark" / name).read_bytes(), name
