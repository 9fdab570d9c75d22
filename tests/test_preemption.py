"""A training run stopped by a signal: checkpoint at that point, lock released, a distinct exit code, and a resume
equal to the uninterrupted run (the exact-resume standard)."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest
from conftest import ROOT, TINY

from rsma_torchrl.trainers.checkpoint import read_checkpoint
from rsma_torchrl.trainers.run_lock import LOCK_FILE
from rsma_torchrl.trainers.stop_signals import INTERRUPTED_EXIT, StopSignals, TrainingInterrupted

EXIT_BOUND_S = 30  # one collector batch of a tiny run, its checkpoint and the interpreter's exit (about 1.5 s here)
RUNS = {
    "sac": ["episodes=12", "optim.updates_per_transition=10"],
    "population": ["episodes=12", "optim.updates_per_transition=10", "population=2"],
    "ppo": ["episodes=24", "loss=ppo", "actor=mlp", "loss.steps_per_batch=10", "loss.minibatch_size=5"],
}


def recipe(run_dir, *overrides, resume=None):
    env = {**os.environ, "WANDB_SILENT": "true", "PYTHONUNBUFFERED": "1", "OMP_NUM_THREADS": "1"}
    options = [o for o in TINY if not (o.startswith("++actor.") and "loss=ppo" in overrides)]
    cmd = [sys.executable, str(ROOT / "recipes" / "gdrs.py"), f"hydra.run.dir={run_dir}", *options, *overrides,
           *([f"resume={resume}"] if resume else [])]
    return subprocess.Popen(cmd, cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def final_eval(run_dir):
    path = run_dir / "eval.json" if (run_dir / "eval.json").exists() else run_dir / "member_1" / "eval.json"
    return {k: v for k, v in json.loads(path.read_text()).items() if k != "wall_s"}


@pytest.mark.long(40)
@pytest.mark.parametrize("run", RUNS)
def test_sigterm_checkpoints_at_the_signal_releases_the_lock_and_resumes_to_the_uninterrupted_run(tmp_path, run):
    whole = recipe(tmp_path / "whole", *RUNS[run])
    assert whole.wait(timeout=300) == 0, whole.stderr.read()[-3000:]
    stopped = recipe(tmp_path / "stopped", *RUNS[run])
    checkpoint = tmp_path / "stopped" / "checkpoint.pt"
    while not checkpoint.exists():  # the first periodic checkpoint (episode 2): the signal comes after it
        assert stopped.poll() is None, stopped.stderr.read()[-3000:]
        time.sleep(0.02)
    time.sleep(0.3)
    sent = time.time()
    stopped.send_signal(signal.SIGTERM)
    code = stopped.wait(timeout=EXIT_BOUND_S)
    stderr = stopped.stderr.read()
    assert code == INTERRUPTED_EXIT, stderr[-3000:]
    assert time.time() - sent < EXIT_BOUND_S
    assert not (tmp_path / "stopped" / LOCK_FILE).exists() and not (tmp_path / "stopped" / "eval.json").exists()
    saved = read_checkpoint(checkpoint)
    assert checkpoint.stat().st_mtime >= sent - 1e-3  # written at the signal, not the periodic one
    assert f"SIGTERM: training stopped after episode {saved['counters']['episodes']}; checkpoint" in stderr
    assert f"resume={checkpoint}" in stderr
    resumed = recipe(tmp_path / "stopped", *RUNS[run], resume=checkpoint)
    assert resumed.wait(timeout=300) == 0, resumed.stderr.read()[-3000:]
    assert final_eval(tmp_path / "stopped") == final_eval(tmp_path / "whole")


def test_a_second_signal_abandons_and_the_handlers_are_restored():
    before = {sig: signal.getsignal(sig) for sig in (signal.SIGTERM, signal.SIGINT)}  # SIG_IGN under nohup ... &
    with StopSignals() as stop:
        os.kill(os.getpid(), signal.SIGTERM)
        assert stop.received == "SIGTERM"
        with pytest.raises(KeyboardInterrupt, match="SIGINT after SIGTERM: run abandoned"):
            os.kill(os.getpid(), signal.SIGINT)
    assert all(signal.getsignal(sig) is handler for sig, handler in before.items())


def test_a_python_handler_of_submitits_signal_is_chained_after_the_checkpoint(monkeypatch):
    """Under submitit, SIGUSR2 (preemption, timeout) belongs to its handler, which requeues the job: the run takes
    the signal, and once its checkpoint is written calls that handler, then stops."""
    monkeypatch.delenv("SUBMITIT_PREEMPT_SIGNAL", raising=False)
    calls = []
    previous = signal.signal(signal.SIGUSR2, lambda signum, frame: calls.append(signum))
    try:
        with StopSignals() as stop:
            os.kill(os.getpid(), signal.SIGUSR2)
            assert stop.received == "SIGUSR2" and calls == []
            with pytest.raises(TrainingInterrupted) as stopped:
                stop.stop("run/checkpoint.pt", 7)
        assert calls == [signal.SIGUSR2] and stopped.value.code == INTERRUPTED_EXIT
        assert "SIGUSR2: training stopped after episode 7" in str(stopped.value)
    finally:
        signal.signal(signal.SIGUSR2, previous)


def test_submitits_signal_is_left_alone_without_a_python_handler():
    assert signal.getsignal(signal.SIGUSR2) == signal.SIG_DFL
    with StopSignals():
        assert signal.getsignal(signal.SIGUSR2) == signal.SIG_DFL
