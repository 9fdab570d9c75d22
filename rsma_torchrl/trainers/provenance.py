"""What a run ran: ``config.yaml`` in its directory, the resolved config and, per process, the commit."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import torch
import torchrl
import yaml

CONFIG_FILE = "config.yaml"
REPOSITORY = Path(__file__).resolve().parents[2]


def git_state(repository: Path = REPOSITORY) -> dict[str, Any]:
    """The checkout's commit and whether tracked files differ from it; commit None outside a git checkout."""
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=repository, capture_output=True, text=True,
                                check=True, timeout=30).stdout.strip()
        status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=repository,
                                capture_output=True, text=True, check=True, timeout=30).stdout
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None}
    return {"commit": commit, "dirty": bool(status.strip())}


def clean_commit(action: str, repository: Path = REPOSITORY) -> str:
    """The checkout's commit, refused while tracked files differ from it: what ``action`` writes names that commit."""
    state = git_state(repository)
    if state["dirty"]:
        raise SystemExit(f"error: the checkout has uncommitted changes: commit before {action}, so that its commit "
                         "says what made it")
    return state["commit"]


def process_record(episode: int) -> dict[str, Any]:
    """One training process: the episode it started at, its command line, commit and library versions."""
    return {"start_episode": int(episode), **git_state(), "command": [Path(sys.argv[0]).name, *sys.argv[1:]],
            "torch": str(torch.__version__), "torchrl": str(torchrl.__version__)}


def write_run_config(directory: Path, config: dict[str, Any], episode: int) -> None:
    """Write ``<directory>/config.yaml``: the run's resolved config and the list of processes that trained it
    (a resume appends one; a run from episode 0 starts the list anew)."""
    path = directory / CONFIG_FILE
    processes = []
    if episode > 0 and path.is_file():
        processes = (yaml.safe_load(path.read_text()) or {}).get("processes", [])
    record = {"config": config, "processes": [*processes, process_record(episode)]}
    directory.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    tmp.write_text(yaml.safe_dump(record, sort_keys=False))
    tmp.replace(path)


def read_run_config(directory: Path) -> dict[str, Any]:
    """The resolved config a run directory's config.yaml records."""
    path = Path(directory) / CONFIG_FILE
    if not path.is_file():
        raise FileNotFoundError(f"{path} does not exist: the run records no configuration")
    return yaml.safe_load(path.read_text())["config"]
