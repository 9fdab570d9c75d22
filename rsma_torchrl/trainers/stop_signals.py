"""Stopping a training run cleanly on a signal: SIGTERM (Slurm's preemption, ``kill``), SIGINT (Ctrl-C) and, where
a Python handler already holds it, submitit's preemption signal (SIGUSR2, or ``$SUBMITIT_PREEMPT_SIGNAL``).

The first signal only asks the loop to stop: the collector batch in progress finishes its updates, the run writes
its checkpoint at that point (exactly resumable, as a periodic one), releases its directory and raises
TrainingInterrupted, which exits the process with INTERRUPTED_EXIT. A second signal abandons the run at once
(KeyboardInterrupt; the last checkpoint stays, the lock is released). A handler that held the signal before the
run (submitit's, which requeues the job) is called after the checkpoint is written.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
from collections.abc import Callable
from types import FrameType
from typing import Any

INTERRUPTED_EXIT = 75  # EX_TEMPFAIL ("try again"): the run stopped on a signal and resumes from its checkpoint
ALWAYS = (signal.SIGTERM, signal.SIGINT)


class TrainingInterrupted(SystemExit):
    """A run stopped by a signal after writing its checkpoint; uncaught, the process exits with INTERRUPTED_EXIT."""

    def __init__(self, signal_name: str, checkpoint: str, episodes: int) -> None:
        super().__init__(INTERRUPTED_EXIT)
        self.signal_name, self.checkpoint, self.episodes = signal_name, checkpoint, episodes

    def __str__(self) -> str:
        return (f"{self.signal_name}: training stopped after episode {self.episodes}; checkpoint {self.checkpoint!r} "
                f"written, continue with resume={self.checkpoint}")


def submitit_signal() -> signal.Signals | None:
    """submitit's preemption / timeout signal (``$SUBMITIT_PREEMPT_SIGNAL``, default USR2), None where unknown."""
    return getattr(signal, "SIG" + os.environ.get("SUBMITIT_PREEMPT_SIGNAL", "USR2"), None)


class StopSignals:
    """A context that catches the stop signals of a run; ``received`` names the first one, None before it."""

    def __init__(self) -> None:
        self.received: str | None = None
        self._signal: int | None = None
        self._previous: dict[int, Any] = {}

    def __enter__(self) -> StopSignals:
        if threading.current_thread() is not threading.main_thread():  # only the main thread may set handlers
            return self
        chained = submitit_signal()
        caught = [*ALWAYS, *([chained] if chained is not None and callable(signal.getsignal(chained)) else [])]
        self._previous = {int(s): signal.signal(s, self._handle) for s in caught}
        return self

    def __exit__(self, *exc: object) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)
        self._previous = {}

    def _handle(self, signum: int, frame: FrameType | None) -> None:
        name = signal.Signals(signum).name
        if self.received is not None:
            raise KeyboardInterrupt(f"{name} after {self.received}: run abandoned without a new checkpoint")
        self.received, self._signal = name, signum
        print(f"{name} received: stopping after the current collector batch, then writing a checkpoint "
              "(send it again to abandon the run at once)", file=sys.stderr, flush=True)

    def previous_handler(self) -> Callable[[int, FrameType | None], Any] | None:
        """The Python handler that held the received signal before the run (submitit's), to call once the
        checkpoint is written; None for the defaults."""
        handler = self._previous.get(self._signal) if self._signal is not None else None
        return handler if callable(handler) and handler is not signal.default_int_handler else None

    def stop(self, checkpoint: str, episodes: int) -> None:
        """After the run's checkpoint: the previous handler of the signal (it may exit), then TrainingInterrupted."""
        interrupted = TrainingInterrupted(self.received or "signal", checkpoint, episodes)
        print(interrupted, file=sys.stderr, flush=True)
        handler = self.previous_handler()
        if handler is not None:
            handler(self._signal, None)
        raise interrupted
