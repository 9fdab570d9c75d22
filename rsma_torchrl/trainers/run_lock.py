"""One writer per run directory: a lock file naming its owner, taken before a run writes anything."""

from __future__ import annotations

import json
import os
import socket
import time
import warnings
from pathlib import Path

LOCK_FILE = ".lock"


class RunDirectoryBusyError(RuntimeError):
    """Another live process holds the run directory."""


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process: alive
        return True
    return True


class RunDirectoryLock:
    """``<directory>/.lock``, created exclusively with the owner's pid, host and start time. A second run into
    the directory is refused naming the holder; a lock left by a process that is no longer running on this
    host is taken over with a warning (a lock from another host is never, as its pid means nothing here)."""

    def __init__(self, directory: str | Path) -> None:
        self.path = Path(directory) / LOCK_FILE
        self.owned = False

    def acquire(self) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        owner = {"pid": os.getpid(), "host": socket.gethostname(), "started": time.strftime("%Y-%m-%d %H:%M:%S")}
        for _ in range(2):
            try:
                descriptor = os.open(self.path, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644)
            except FileExistsError:
                holder = self._holder()
                if holder.get("pid") == owner["pid"] and holder.get("host") == owner["host"]:
                    self.owned = True  # this process already holds it (a second run object in one process)
                    return
                if holder.get("host") == owner["host"] and isinstance(holder.get("pid"), int) \
                        and not _alive(holder["pid"]):
                    warnings.warn(f"{self.path}: taking over the lock of process {holder['pid']}, which is no "
                                  "longer running", stacklevel=2)
                    self.path.unlink(missing_ok=True)
                    continue
                raise RunDirectoryBusyError(
                    f"run directory {str(self.path.parent)!r} is in use by process {holder.get('pid', '?')} on "
                    f"{holder.get('host', '?')} (since {holder.get('started', '?')}): two runs must not write one "
                    f"directory. Choose another hydra.run.dir, or wait for that run; if it is gone, delete "
                    f"{str(self.path)!r}") from None
            with os.fdopen(descriptor, "w") as f:
                json.dump(owner, f)
            self.owned = True
            return
        raise RunDirectoryBusyError(f"run directory {str(self.path.parent)!r}: could not take its lock")

    def _holder(self) -> dict:
        try:
            return json.loads(self.path.read_text())
        except (OSError, ValueError):
            return {}

    def release(self) -> None:
        if self.owned:
            self.path.unlink(missing_ok=True)
            self.owned = False


RUN_FILES = ("checkpoint.pt", "curves.csv", "config.yaml", "eval.json")  # what a training run writes


def check_unused(directories: list[Path], resume: str | None) -> None:
    """Refuse a run into directories that hold another run's files, unless it resumes a checkpoint of the first
    directory (its own run, continued): a fresh run there would mix or overwrite the earlier one's files."""
    own = resume is not None and Path(directories[0]).resolve() in Path(resume).resolve().parents
    if own:
        return
    for directory in directories:
        found = [name for name in RUN_FILES if (Path(directory) / name).exists()]
        if found:
            raise RunDirectoryBusyError(
                f"run directory {str(directory)!r} already holds a run ({', '.join(found)}): a new run would overwrite "
                f"it. Continue that run with resume={str(Path(directories[0]) / 'checkpoint.pt')!r}, or choose "
                "another hydra.run.dir")


def remove_leftover_temporaries(directories: list[Path]) -> None:
    """Delete the temporary files (``<file>.<pid>.tmp``) that a killed writer left in directories this process
    now holds, with a warning naming them: the file they were to replace is intact, they are never read."""
    for directory in directories:
        leftovers = sorted(p for name in RUN_FILES for p in Path(directory).glob(f"{name}.*.tmp"))
        if leftovers:
            warnings.warn(f"removing {[p.name for p in leftovers]} from {str(directory)!r}: temporary files of a "
                          "write that did not finish (a killed process); the files they were to replace are intact",
                          stacklevel=2)
            for path in leftovers:
                path.unlink(missing_ok=True)
