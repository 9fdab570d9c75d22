"""eval.json is one typed result: every committed file parses (older formats through the upgrade), a result
round-trips, and a malformed one is refused naming the file."""

import json

import pytest
from conftest import ROOT

from rsma_torchrl.trainers.run_result import RESULT_FORMAT, LayoutValues, RunResult


def test_every_committed_eval_json_parses_as_a_run_result():
    paths = sorted((ROOT / "results").rglob("eval.json"))
    assert len(paths) > 400
    kinds = set()
    for path in paths:
        result = RunResult.read(path)
        raw = json.loads(path.read_text())
        assert result.agent == raw["agent"] and result.wall_s == raw["wall_s"], path
        if "return" in raw:
            assert result["return"] == raw["return"], path
        if result.held_out is not None and result.held_out.layouts != "drawn":
            assert all(len(v) == len(result.held_out.seeds) for v in result.held_out.values.values()), path
        kinds.add("imitation" if result.imitation else "training" if result.episodes is not None else "evaluation")
    assert kinds == {"imitation", "training", "evaluation"}


def test_an_imitation_result_of_format_0_moves_its_seeds_into_held_out_and_finds_its_kept_stage():
    stage = {"round": 0, "steps": 10, "return": [1.0, 2.0], "optimality": [0.5, 0.9]}
    old = {"agent": "imitation-mlp", "optimality": 0.7, "optimality_worst": 0.5, "held_out_seeds": [7, 8],
           "held_out": {"stage": "dagger", **stage, "round": 1}, "dp_solves": 3, "dp_solve_s": 1.5,
           "gradient_steps": 20, "samples": 40, "wall_s": 9.0,
           "stages": [{"stage": "clone", **stage}, {"stage": "dagger", **stage, "round": 1}]}
    result = RunResult.from_dict(old)
    assert result.held_out.seeds == (7, 8) and result.imitation.kept_stage == 1
    assert result.imitation.kept.stage == "dagger" and result.held_out["optimality"] == (0.5, 0.9)
    assert result.metrics == {"optimality": 0.7, "optimality_worst": 0.5}
    again = result.to_dict()
    assert again["format"] == RESULT_FORMAT and "held_out_seeds" not in again
    assert RunResult.from_dict(again) == result


def test_a_training_result_round_trips_through_its_file(tmp_path):
    held = LayoutValues((0, 1), {"return": (3.0, 4.0), "optimality": (0.9, 1.0)}, layouts="fixed")
    result = RunResult("gdrs", 12.5, {"return": 3.5, "optimality": 0.95}, episodes=4, frames=80, updates=80,
                       population=2, held_out=held)
    result.write(tmp_path / "eval.json")
    assert RunResult.read(tmp_path / "eval.json") == result
    assert list(tmp_path.iterdir()) == [tmp_path / "eval.json"]  # no temporary file left


@pytest.mark.parametrize("text, message", [
    ('{"agent": "x", "wall_s": 1.0, "return": "high"}', r"fields \['return'\] are invalid: a metric must be a number"),
    ('{"agent": "x", "wall_s": 1.0, "format": 9}', "format=9 is invalid: this version reads eval.json formats 0 to"),
    ('{"wall_s": 1.0}', "is not a run result"),
    ('{"agent": "x", "wall_s": 1.0, "held_out": {"seeds": [1, 2], "return": [1.0]}}',
     "held_out.return is invalid: 1 values for 2 layouts"),
])
def test_a_malformed_result_is_refused_naming_the_file(tmp_path, text, message):
    (tmp_path / "eval.json").write_text(text)
    with pytest.raises(ValueError, match=message) as error:
        RunResult.read(tmp_path / "eval.json")
    assert str(tmp_path / "eval.json") in str(error.value)
