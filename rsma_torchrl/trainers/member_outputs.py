"""Where each member of a run writes, as the single run it is: its directory, its config, its results and its own
weights in the layout of a single run's (``recipes/evaluate.py`` and the diagnosis read them)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import torch

from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.modules.population import member_state_dict
from rsma_torchrl.objectives.agent import Agent
from rsma_torchrl.trainers.builders import make_agent
from rsma_torchrl.trainers.checkpoint import rng_state, save_checkpoint
from rsma_torchrl.trainers.evaluator import Evaluator
from rsma_torchrl.trainers.run_result import COUNTERS, LayoutValues, RunResult
from rsma_torchrl.trainers.training_config import TrainingConfig


def member_dirs(run_dir: Path, population: int) -> list[Path]:
    """Where each member of a run writes: the run directory itself, or ``member_<i>/`` in it for a population."""
    return [run_dir] if population == 1 else [run_dir / f"member_{i}" for i in range(population)]


class MemberOutputs:
    """Member i of a population (P > 1) is the single run seeded ``seed + i``: it writes that run's outputs to
    ``member_<i>/``; a single run writes to the run directory."""

    def __init__(self, run_dir: Path, config: TrainingConfig, agent: Agent, env: RsmaMecEnv) -> None:
        self.agent, self.population = agent, agent.population
        self.dirs = member_dirs(run_dir, self.population)
        self.configs = [config.member(i).to_dict() for i in range(self.population)]
        if self.population > 1:
            with torch.random.fork_rng():  # the template's initial weights must not draw from the run's RNG
                self.template = make_agent(config.member(0), RsmaMecEnv(env.config, device=env.device)).weights()

    def weights(self) -> list[dict[str, Any]]:
        """Each member's weights (``Agent.weights``) in the layout of a single run's."""
        weights = self.agent.weights()
        if self.population == 1:
            return [weights]
        return [{part: member_state_dict(state, self.template[part], member, self.population)
                 for part, state in weights.items()} for member in range(self.population)]

    def write_results(self, counters: dict[str, int], wall_s: float, evaluator: Evaluator) -> list[RunResult]:
        """Write each member's eval.json (the counters, the run's wall time and its last evaluation) and
        trajectory.json (its first eval episode's path); each member's result."""
        results = []
        for member, directory in enumerate(self.dirs):
            held_out = evaluator.held_out(member)
            result = RunResult(self.agent.name, wall_s, evaluator.metrics[member],
                               **{k: counters[k] for k in COUNTERS},
                               population=self.population if self.population > 1 else None,
                               held_out=LayoutValues.from_dict(held_out) if held_out is not None else None)
            result.write(directory / "eval.json")
            (directory / "trajectory.json").write_text(json.dumps(evaluator.trajectories[member]))
            results.append(result)
        return results

    def save_weights(self, relative: str, counters: dict[str, int], weights: list[dict[str, Any]] | None = None,
                     **extra: Any) -> None:
        """Each member's weights (its current ones, or ``weights[member]``) with its config at
        ``<member dir>/<relative>``; an ``extra`` entry that is a list holds one value per member."""
        for member, (directory, config, state) in enumerate(zip(self.dirs, self.configs, weights or self.weights())):
            path = directory / relative
            path.parent.mkdir(parents=True, exist_ok=True)
            save_checkpoint(path, {
                "agent": self.agent.name, "agent_state": state, "counters": dict(counters),
                "config": config, "rng": rng_state(), "member": member,
                **{key: value[member] if isinstance(value, list) else value for key, value in extra.items()},
            })
