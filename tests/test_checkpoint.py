"""Checkpoints: exact resume, refused config changes, safe loading, only the written replay rows."""

import dataclasses
import io
import json
import math
import os
from pathlib import Path

import pytest
import torch
from conftest import TINY, run_recipe
from omegaconf import OmegaConf

from rsma_torchrl.trainers.builders import validate_training_config
from rsma_torchrl.trainers.checkpoint import (
    ALLOW_UNVERIFIED_ENV,
    CheckpointError,
    check_resume_config,
    read_checkpoint,
    save_checkpoint,
    upgrade_config,
)
from rsma_torchrl.trainers.curves import curve, read_curves
from rsma_torchrl.trainers.loops import train
from rsma_torchrl.trainers.provenance import read_run_config
from rsma_torchrl.trainers.run import TrainingRun

AGENTS = {
    # random decoding, random layouts and a fractional update ratio: every RNG and carry-over is exercised
    "gdrs": ["env.decoding=random", "env.layout=random", "optim.updates_per_transition=0.5",
             "collector.init_random_steps=3"],
    "gdrs-mlp-2envs": ["actor=mlp", "num_envs=2"],
    "dqnrs": ["loss=dqn", "loss.double_dqn=true", "loss.eps_steps=30"],
    # 3-step batches of 5-slot episodes: the checkpoint falls inside an episode
    "ppors": ["loss=ppo", "actor=mlp", "loss.steps_per_batch=3", "loss.epochs=2", "loss.minibatch_size=2"],
    "gdrs-population": ["population=2", "env.decoding=random", "optim.updates_per_transition=0.5"],
    "ppors-population": ["population=3", "loss=ppo", "actor=mlp", "loss.steps_per_batch=3", "loss.minibatch_size=2"],
    # the checkpoint falls while the n-step transform holds the last 3 steps back
    "gdrs-n-step-bounded": ["population=2", "optim.n_steps=3", "actor.logit_bound=3"],
    # the moving average of the actor's weights, evaluated by the policy's mode, with its online figures
    "gdrs-ema-population": ["population=2", "eval.ema_decay=0.9", "eval.mode_draws=2"],
}


def scalars(run_dir: Path) -> dict[str, list[dict]]:
    """The rows of every curves.csv of the run (or of each member of a population), by family, except speed
    (wall-clock throughput, different in any two runs)."""
    tables = {}
    for path in sorted(run_dir.rglob("curves.csv")):
        for row in read_curves(path):
            if row["family"] != "speed":
                values = {k: v for k, v in row.items() if not (isinstance(v, float) and math.isnan(v))}
                tables.setdefault(f"{path.parent.relative_to(run_dir)}/{row['family']}", []).append(values)
    return tables


def assert_resume_is_exact(tmp_path, recipe_config, overrides, first_episodes, episodes):
    """``first_episodes`` then a resume to ``episodes`` log the bytes of ``episodes`` uninterrupted."""
    full = train(recipe_config(*overrides, f"episodes={episodes}"), tmp_path / "full")
    first_half = train(recipe_config(*overrides, f"episodes={first_episodes}"), tmp_path / "first")
    resumed = train(recipe_config(*overrides, f"episodes={episodes}", f"resume={tmp_path / 'first' / 'checkpoint.pt'}"),
                    tmp_path / "second")
    whole, first, second = (scalars(tmp_path / name) for name in ("full", "first", "second"))
    assert set(whole) == set(first) | set(second) and any(name.endswith("/update") for name in whole)
    for name, content in whole.items():
        assert first.get(name, []) + second.get(name, []) == content, name
    assert dataclasses.replace(full, wall_s=0) == dataclasses.replace(resumed, wall_s=0)
    assert resumed.wall_s > first_half.wall_s > 0  # the wall time counts every process of the run


@pytest.mark.parametrize("agent", AGENTS)
def test_resume_equals_the_uninterrupted_run_byte_for_byte(tmp_path, recipe_config, agent):
    assert_resume_is_exact(tmp_path, recipe_config, [*TINY, *AGENTS[agent]], 4, 8)


def test_a_resume_keeps_the_evaluation_schedule_of_batches_of_several_episodes(tmp_path, recipe_config):
    """PPO batches of 2 episodes, evaluations every 3: the uninterrupted run evaluates at 4, 6, 10 and 12
    (each multiple's first batch end), and so does 6 + a resume to 12, whose end at 6 is one of them."""
    overrides = [*TINY, "loss=ppo", "actor=mlp", "loss.steps_per_batch=10", "loss.minibatch_size=5", "loss.epochs=1",
                 "eval.every_episodes=3", "checkpoint.every_episodes=3"]
    assert_resume_is_exact(tmp_path, recipe_config, overrides, 6, 12)
    evaluated = [step for step, _ in curve(tmp_path / "full", "eval", "return")]
    assert evaluated == [4, 6, 10, 12]


def test_a_resume_into_the_directory_of_a_stopped_run_drops_what_it_logged_after_its_checkpoint(tmp_path,
                                                                                               recipe_config):
    """A process stopped after its checkpoint at 2 episodes had logged episodes 3 and 4 (here: the same run
    continued to 4); resumed into its own directory from that checkpoint, its files are those of one run."""
    overrides = [*TINY, "population=2", "loss=dqn"]
    train(recipe_config(*overrides, "episodes=6"), tmp_path / "full")
    stopped = tmp_path / "stopped"
    train(recipe_config(*overrides, "episodes=2"), stopped)
    kept = stopped / "kept" / "at_2.pt"  # a checkpoint of the run, kept in its directory
    kept.parent.mkdir()
    (stopped / "checkpoint.pt").rename(kept)
    train(recipe_config(*overrides, "episodes=4", f"resume={kept}"), stopped)
    train(recipe_config(*overrides, "episodes=6", f"resume={kept}"), stopped)
    assert scalars(stopped) == scalars(tmp_path / "full") and any(name.endswith("/train") for name in scalars(stopped))


class Stopped(Exception):
    """The process stopped at the end of training, before its final evaluation (a kill)."""


def stop_before_finishing(run):
    raise Stopped


@pytest.mark.parametrize("stopped_at", ["before the final evaluation", "after the final checkpoint"])
def test_a_resume_at_the_budget_writes_the_results_of_the_uninterrupted_run(tmp_path, recipe_config, monkeypatch,
                                                                            stopped_at):
    """A process stopped between its last training step and its eval.json (evaluations every 3 episodes,
    checkpoints every 2, budget 4), resumed with the same budget, trains nothing and leaves the files of the
    run that was not stopped: the final evaluation made (first case) or taken from the checkpoint (second)."""
    overrides = [*TINY, "population=2", "eval.every_episodes=3", "episodes=4"]
    full = train(recipe_config(*overrides), tmp_path / "full")
    stopped = tmp_path / "stopped"
    if stopped_at == "before the final evaluation":
        with monkeypatch.context() as patch:
            patch.setattr(TrainingRun, "finish", stop_before_finishing)
            with pytest.raises(Stopped):
                train(recipe_config(*overrides), stopped)
        assert read_checkpoint(stopped / "checkpoint.pt")["last_eval"] == 3  # the evaluation at 4 not made
    else:
        train(recipe_config(*overrides), stopped)
        for member in ("member_0", "member_1"):
            (stopped / member / "eval.json").unlink()
            (stopped / member / "trajectory.json").unlink()
    resumed = train(recipe_config(*overrides, f"resume={stopped / 'checkpoint.pt'}"), stopped)
    assert dataclasses.replace(resumed, wall_s=0) == dataclasses.replace(full, wall_s=0)
    assert scalars(stopped) == scalars(tmp_path / "full")
    for member in ("member_0", "member_1"):
        for name in ("eval.json", "trajectory.json"):
            mine, theirs = (json.loads((d / member / name).read_text()) for d in (stopped, tmp_path / "full"))
            for content in (mine, theirs):
                content.pop("wall_s", None)  # eval.json's; trajectory.json has none
            assert mine == theirs, (member, name)


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    """A 4-episode GDRS checkpoint, made by the recipe."""
    run_dir = tmp_path_factory.mktemp("first")
    assert run_recipe("gdrs.py", run_dir, *TINY, "episodes=4").returncode == 0
    return run_dir / "checkpoint.pt"


@pytest.mark.parametrize(
    "override, fields",
    [
        ("env.num_gts=4", "env.num_gts: checkpoint 3, this run 4"),
        ("actor.denoising_steps=5", "actor.denoising_steps: checkpoint 3, this run 5"),
        ("env.num_slots=10", "env.num_slots: checkpoint 5, this run 10"),
        ("env.access=noma", "env.access: checkpoint 'rsma', this run 'noma'"),
        ("optim.lr_actor=0.001", "optim.lr_actor: checkpoint 0.0005, this run 0.001"),
        ("seed=1", "seed: checkpoint 0, this run 1"),
        ("env_seed=3", "env_seed: checkpoint None, this run 3"),
        ("loss.critic_pairs=all", "loss.critic_pairs: checkpoint 'none', this run 'all'"),
        ("loss.critic_combine=mean", "loss.critic_combine: checkpoint 'min', this run 'mean'"),
        ("episodes=3", "episodes=3 is invalid with resume: the checkpoint has already trained 4 episodes; "
                       "give episodes >= 4"),
        ("loss=dqn", "holds agent 'gdrs-diffusion', this run builds 'dqnrs'"),
    ],
)
def test_resume_with_a_changed_scenario_or_agent_is_refused(tmp_path, recipe_config, checkpoint, override, fields):
    overrides = [*TINY, "episodes=8", override, f"resume={checkpoint}"]
    with pytest.raises(CheckpointError, match="resume=|episodes=") as err:
        train(recipe_config(*overrides), tmp_path)
    assert fields in str(err.value)


def test_resume_may_change_budget_evaluation_logging_and_checkpointing(tmp_path, recipe_config, checkpoint):
    result = train(recipe_config(*TINY, "episodes=6", "eval.every_episodes=1", "eval.episodes=3",
                                 "logger.log_interval=1", "checkpoint.every_episodes=1", "exp_name=continued",
                                 f"resume={checkpoint}"), tmp_path)
    assert result.episodes == 6 and read_run_config(tmp_path)["exp_name"] == "continued"


def test_a_checkpoint_from_before_an_added_field_resumes_as_its_old_behaviour(tmp_path, recipe_config, checkpoint):
    state = read_checkpoint(checkpoint)
    assert state["config"]["actor"].pop("learn_logit_scale") is True
    assert state["config"].pop("env_seed") is None
    assert state["config"]["loss"].pop("critic_pairs") == "none"
    assert state["config"]["loss"].pop("critic_combine") == "min"
    validate_training_config(OmegaConf.create(upgrade_config(state["config"])))  # as read_checkpoint gives it
    older = tmp_path / "older.pt"
    save_checkpoint(older, state)
    assert train(recipe_config(*TINY, "episodes=5", f"resume={older}"), tmp_path / "run").episodes == 5
    current = {**state["config"], "actor": {**state["config"]["actor"], "learn_logit_scale": False}}
    with pytest.raises(CheckpointError, match="actor.learn_logit_scale: checkpoint True, this run False"):
        check_resume_config(state["config"], current, 4)


def test_checkpoint_holds_only_written_rows_and_is_reproducible(tmp_path, recipe_config, checkpoint):
    state = read_checkpoint(checkpoint)
    rows = state["buffer"]["num_rows"]
    assert rows == state["counters"]["frames"] == 20
    assert all(v.shape[0] == rows for v in state["buffer"]["rows"].values() if isinstance(v, torch.Tensor))
    weights = sum(p.numel() * p.element_size() for p in state["agent_state"]["loss"].values())
    assert checkpoint.stat().st_size < 4 * weights  # weights, Adam moments, the 20 rows and small state
    assert run_recipe("gdrs.py", tmp_path, *TINY, "episodes=4").returncode == 0
    assert serialized_without_wall_time(tmp_path / "checkpoint.pt") == serialized_without_wall_time(checkpoint)
    assert not list(tmp_path.glob("*.tmp"))


@pytest.mark.parametrize("agent, left_out", [([], {"logits"}), (["loss=dqn"], {"action_value", "chosen_action_value"})])
def test_the_replay_rows_leave_out_the_policys_outputs_and_older_rows_with_them_resume(tmp_path, recipe_config,
                                                                                       agent, left_out):
    """No loss reads the logits or action values from the buffer (each recomputes them): rows without them
    train the same, and a checkpoint whose rows still hold them resumes as the run without them."""
    first = train(recipe_config(*TINY, *agent, "episodes=4"), tmp_path / "first")
    state = read_checkpoint(tmp_path / "first" / "checkpoint.pt")
    rows = state["buffer"]["rows"]
    assert "observation" in rows and ("next", "reward") not in rows and "reward" in rows["next"]
    assert not left_out & set(rows) and first.updates > 0
    for key in left_out:  # as a checkpoint written before the rows left them out
        rows[key] = torch.full((*state["buffer"]["batch_shape"], 64), float("nan"))
    save_checkpoint(tmp_path / "older.pt", state)
    starts = {"from_new": tmp_path / "first" / "checkpoint.pt", "from_old": tmp_path / "older.pt"}
    resumed = [train(recipe_config(*TINY, *agent, "episodes=8", f"resume={path}"), tmp_path / name)
               for name, path in starts.items()]
    assert resumed[0]["return"] == resumed[1]["return"] and resumed[0].updates == resumed[1].updates
    assert not left_out & set(read_checkpoint(tmp_path / "from_old" / "checkpoint.pt")["buffer"]["rows"])


def as_format_3(state: dict) -> dict:
    """A format-4 checkpoint as format 3 wrote it: the weight average inside the loss's state dict
    (``policy_average.*``), its decay in the actor's config."""
    agent_state = dict(state["agent_state"])
    average = agent_state.pop("policy_average")
    agent_state["loss"] = {**agent_state["loss"], **{f"policy_average.{k}": v for k, v in average.items()}}
    config = {**state["config"], "actor": dict(state["config"]["actor"]), "eval": dict(state["config"]["eval"])}
    config["actor"]["ema_decay"] = config["eval"].pop("ema_decay")
    return {**state, "format": 3, "agent_state": agent_state, "config": config}


def test_a_format_3_checkpoint_of_an_averaged_run_upgrades_in_one_step_and_resumes_as_the_original(tmp_path,
                                                                                                   recipe_config,
                                                                                                   monkeypatch):
    """Format 3 kept the actor's weight average in the loss's state dict and its decay as actor.ema_decay; the
    format 3 -> 4 step moves both to the evaluation's, and the resumed run equals the one from format 4."""
    options = [*TINY, "eval.ema_decay=0.9", "eval.mode_draws=2", "actor.loss_noise=fixed"]
    train(recipe_config(*options, "episodes=4"), tmp_path / "first")
    state = read_checkpoint(tmp_path / "first" / "checkpoint.pt")
    assert state["format"] == 4 and set(state["agent_state"]["policy_average"]) >= {"n_averaged"}
    torch.save(as_format_3(state), tmp_path / "format3.pt")  # format 3 had no digest: loaded only with the opt-in
    monkeypatch.setenv(ALLOW_UNVERIFIED_ENV, "1")
    with pytest.warns(UserWarning, match="no digest"):
        upgraded = read_checkpoint(tmp_path / "format3.pt")
    assert upgraded["format"] == 4 and "ema_decay" not in upgraded["config"]["actor"]
    assert upgraded["config"]["eval"]["ema_decay"] == 0.9
    assert set(upgraded["agent_state"]["loss"]) == set(state["agent_state"]["loss"])
    for key, value in state["agent_state"]["policy_average"].items():
        assert torch.equal(upgraded["agent_state"]["policy_average"][key], value), key
    starts = {"from_4": tmp_path / "first" / "checkpoint.pt", "from_3": tmp_path / "format3.pt"}
    resumed = [train(recipe_config(*options, "episodes=6", f"resume={path}"), tmp_path / name)
               for name, path in starts.items()]
    assert resumed[0]["return"] == resumed[1]["return"] and resumed[0]["online_return"] == resumed[1]["online_return"]
    with pytest.raises(CheckpointError, match="eval.ema_decay: checkpoint 0.9, this run 0.5"):
        train(recipe_config(*TINY, "eval.ema_decay=0.5", "eval.mode_draws=2", "actor.loss_noise=fixed",
                            "episodes=6", f"resume={tmp_path / 'format3.pt'}"), tmp_path / "changed")
    state["format"] = 2
    torch.save(state, tmp_path / "format2.pt")
    with pytest.warns(UserWarning), pytest.raises(CheckpointError, match="has format 2; this version reads formats"):
        read_checkpoint(tmp_path / "format2.pt")


def serialized_without_wall_time(path: Path) -> bytes:
    """The checkpoint's content saved again without its wall time (the one field two identical runs differ in)."""
    state = read_checkpoint(path)
    assert state.pop("wall_s") > 0
    buffer = io.BytesIO()
    torch.save(state, buffer)
    return buffer.getvalue()


class RunsAShellCommand:
    """Unpickling this runs ``touch MARKER``: what a crafted checkpoint would do under weights_only=False."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return os.system, (f"touch {self.marker}",)


@pytest.mark.long(26)
def test_a_crafted_checkpoint_does_not_execute(tmp_path, monkeypatch):
    """Refused for its missing digest already; opted in to unverified files, the unpickler still refuses it."""
    marker, path = tmp_path / "pwned", tmp_path / "evil.pt"
    torch.save({"format": 2, "agent": RunsAShellCommand(marker)}, path)
    with pytest.raises(CheckpointError, match="has no digest header"):
        read_checkpoint(path)
    monkeypatch.setenv(ALLOW_UNVERIFIED_ENV, "1")
    with pytest.raises(CheckpointError, match="evil.pt"):
        read_checkpoint(path)
    for recipe, option in (("gdrs.py", "resume"), ("evaluate.py", "checkpoint")):
        proc = run_recipe(recipe, tmp_path / recipe, f"{option}={path}")
        assert proc.returncode != 0 and "CheckpointError" in proc.stderr and str(path) in proc.stderr
    assert not marker.exists()


def test_garbage_truncated_and_foreign_files_name_the_path(tmp_path, checkpoint):
    garbage, truncated, foreign = tmp_path / "garbage.pt", tmp_path / "truncated.pt", tmp_path / "foreign.pt"
    garbage.write_bytes(os.urandom(4096))
    truncated.write_bytes(checkpoint.read_bytes()[: checkpoint.stat().st_size // 2])
    torch.save({"weights": torch.zeros(3)}, foreign)
    for path, message in ((garbage, "has no digest header"), (truncated, "is corrupt"), (foreign, "no digest header"),
                          (tmp_path / "missing.pt", "no checkpoint file")):
        with pytest.raises(CheckpointError, match=message) as err:
            read_checkpoint(path)
        assert str(path) in str(err.value)
    for path, message in ((garbage, "not a readable"), (foreign, "lacks")):  # unverified, as opted in
        with pytest.warns(UserWarning, match="no digest"), pytest.raises(CheckpointError, match=message) as err:
            read_checkpoint(path, allow_unverified=True)
        assert str(path) in str(err.value)


def test_evaluate_reads_a_safe_checkpoint(tmp_path, checkpoint):
    proc = run_recipe("evaluate.py", tmp_path, f"checkpoint={checkpoint}", "episodes=2", "optimality=false")
    assert proc.returncode == 0
    assert json.loads((tmp_path / "metrics.json").read_text())["policy"] == "gdrs-diffusion"
