"""eval.keep_best: each member keeps its best-evaluated policy (kept.pt), which earns the return its record says, and
a resume keeps the same one."""

import json

import pytest
import torch
from conftest import TINY
from test_checkpoint import assert_resume_is_exact

from rsma_torchrl.trainers.builders import make_agent, make_eval_env
from rsma_torchrl.trainers.checkpoint import read_checkpoint
from rsma_torchrl.trainers.curves import curve
from rsma_torchrl.trainers.evaluation import evaluate
from rsma_torchrl.trainers.loops import train
from rsma_torchrl.trainers.training_config import TrainingConfig

KEEP_BEST = [*TINY, "actor=mlp", "population=2", "eval.keep_best=true", "eval.every_episodes=1",
             "eval.episodes=1", "env.area_x=100", "env.area_y=100"]


def test_each_member_keeps_its_best_evaluated_policy_and_it_earns_its_recorded_return(tmp_path, recipe_config):
    train(recipe_config(*KEEP_BEST, "episodes=6"), tmp_path)
    for member in range(2):
        directory = tmp_path / f"member_{member}"
        returns = curve(directory, "eval", "return")
        best_episode, best_return = max(returns, key=lambda point: (point[1], -point[0]))
        result = json.loads((directory / "eval.json").read_text())
        assert (result["kept_episode"], result["kept_return"]) == (best_episode, pytest.approx(best_return))
        assert curve(directory, "eval", "kept_return")[-1][1] == pytest.approx(best_return)
        kept = read_checkpoint(directory / "kept.pt")
        assert kept["kept_episode"] == best_episode
        config = TrainingConfig.of(kept["config"])
        env = make_eval_env(config)
        agent = make_agent(config, env)
        agent.load_weights(kept["agent_state"])
        assert evaluate(agent.eval_policy, env)[0]["return"] == pytest.approx(best_return, rel=1e-6)
    assert len({value for member in range(2) for _, value in curve(tmp_path / f"member_{member}", "eval",
                                                                     "return")}) > 2  # the returns did move


def test_the_studys_rows_read_a_keeping_runs_kept_policy(tmp_path, recipe_config):
    from rsma_torchrl.analysis.study import member_evaluations

    run = tmp_path / "row"
    train(recipe_config(*KEEP_BEST, "episodes=4", "eval.optimality=true"), run)
    rows = member_evaluations(tmp_path, ["row"])
    for member in range(2):
        result = json.loads((run / f"member_{member}" / "eval.json").read_text())
        (last,) = [r for r in rows if r["method"] == "row" and r["layout_seed"] == member]
        (kept,) = [r for r in rows if r["method"] == "row-kept-policy" and r["layout_seed"] == member]
        assert (last["optimality"], kept["optimality"]) == (result["optimality"], result["kept_optimality"])
        assert kept["return"] == result["kept_return"] >= last["return"]


def test_a_resumed_run_keeps_the_policy_the_uninterrupted_run_keeps(tmp_path, recipe_config):
    assert_resume_is_exact(tmp_path, recipe_config, [*KEEP_BEST, "allocation=exact"], 3, 6)
    for member in range(2):
        full, resumed = (read_checkpoint(tmp_path / run / f"member_{member}" / "kept.pt") for run in ("full", "second"))
        assert full["kept_episode"] == resumed["kept_episode"]
        for key, value in full["agent_state"]["loss"].items():
            assert torch.equal(value, resumed["agent_state"]["loss"][key]), key


def test_keep_best_is_refused_where_the_evaluation_is_on_held_out_layouts(recipe_config):
    with pytest.raises(ValueError, match="eval.keep_best=True is invalid: must be false with env.layout=random"):
        TrainingConfig.of(recipe_config("eval.keep_best=true", "env.layout=random"))
