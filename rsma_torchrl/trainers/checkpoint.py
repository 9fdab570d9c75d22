"""Checkpoints: weights, optimisers, loss state, replay buffer, RNG states, config and counters."""

from __future__ import annotations

import random
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torchrl.data import ReplayBuffer

from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.objectives.agent import Agent


def save_checkpoint(path: str | Path, agent: Agent, counters: dict[str, int], config: dict[str, Any],
                    env: RsmaMecEnv, buffer: ReplayBuffer | None = None) -> None:
    """Write everything ``load_checkpoint`` needs to continue the run, atomically."""
    path = Path(path)
    state = {
        "agent": agent.name,
        "loss": agent.loss.state_dict(),
        "optimizers": {name: opt.state_dict() for name, opt in agent.optimizers.items()},
        "exploration": agent.exploration.state_dict() if agent.exploration is not None else None,
        "buffer": buffer.state_dict() if buffer is not None else None,
        "counters": dict(counters),
        "config": config,
        "rng": {"torch": torch.get_rng_state(), "numpy": np.random.get_state(), "python": random.getstate(),
                "env": env._generator.get_state()},
    }
    tmp = path.with_suffix(".tmp")
    torch.save(state, tmp)
    tmp.replace(path)


def read_checkpoint(path: str | Path) -> dict[str, Any]:
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"resume={str(path)!r} is invalid: no checkpoint file there")
    return torch.load(path, weights_only=False)


def load_checkpoint(state: dict[str, Any], agent: Agent, env: RsmaMecEnv,
                    buffer: ReplayBuffer | None = None) -> dict[str, int]:
    """Restore ``agent``, ``buffer``, RNGs from ``read_checkpoint``'s dict; returns the counters."""
    if state["agent"] != agent.name:
        raise ValueError(f"checkpoint holds agent {state['agent']!r}, this run builds {agent.name!r}")
    agent.loss.load_state_dict(state["loss"])
    for name, opt in agent.optimizers.items():
        opt.load_state_dict(state["optimizers"][name])
    if agent.exploration is not None and state["exploration"] is not None:
        agent.exploration.load_state_dict(state["exploration"])
    if buffer is not None and state["buffer"] is not None:
        buffer.load_state_dict(state["buffer"])
    rng = state["rng"]
    torch.set_rng_state(rng["torch"])
    np.random.set_state(rng["numpy"])
    random.setstate(rng["python"])
    env._generator.set_state(rng["env"])
    return dict(state["counters"])
