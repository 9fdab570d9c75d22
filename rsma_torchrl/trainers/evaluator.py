"""A training run's evaluation: its eval envs, the DP optima of their placements, and the last evaluation's results
(each member's metrics, its first episode's path, and its per-layout results on held-out layouts)."""

from __future__ import annotations

import copy
from collections.abc import Callable
from typing import Any

import torch

from rsma_torchrl.objectives.agent import Agent
from rsma_torchrl.objectives.policies import diffusion_chain
from rsma_torchrl.trainers.builders import make_eval_env
from rsma_torchrl.trainers.evaluation import eval_optima, evaluate_members, per_episode, trajectory
from rsma_torchrl.trainers.training_config import TrainingConfig


class Evaluator:
    """Deterministic episodes of the agent's evaluation policy on the run's eval envs (``builders.make_eval_env``);
    with ``eval.optimality``, each member's return also as a fraction of the DP optimum of its placements (solved
    at the first evaluation, cached on disk)."""

    def __init__(self, config: TrainingConfig, agent: Agent) -> None:
        self.config, self.agent, self.population = config, agent, agent.population
        self.env = make_eval_env(config, self.population)
        self.optima: torch.Tensor | None = None
        self.metrics: list[dict[str, float]] = []  # each member's
        self.trajectories: list[dict[str, list]] = []  # each member's first eval episode (trajectory.json)
        self.per_episode: list[dict[str, list[float]]] = []  # env.layout=random: each member's per held-out layout
        self.kept: list[dict[str, Any] | None] = [None] * self.population  # eval.keep_best: each member's best

    def evaluate(self) -> list[dict[str, float]]:
        """Evaluate every member; each one's metrics."""
        if self.config.eval.optimality and self.optima is None:
            self.optima = eval_optima(self.env)
        results = evaluate_members(self.agent.eval_policy, self.env, self.population, optima=self.optima)
        self.metrics = [metrics for metrics, _, _ in results]
        self.trajectories = [trajectory(rollout, self.env) for _, rollout, _ in results]
        if self.config.env.random_layouts:  # each eval copy is its own held-out layout: report each
            self.per_episode = [per_episode(rollout, optima) for _, rollout, optima in results]
        self._evaluate_noise_seeds()
        self._evaluate_online_weights()
        return self.metrics

    def _evaluate_noise_seeds(self) -> None:
        """With ``eval.noise_seeds`` = n > 0 and a diffusion actor, evaluate n more times with the chain's noise
        seeded ``actor.eval_seed + 1 .. + n`` and report the mean and spread over all n + 1 noise seeds
        (``return_noise_mean``, ``return_noise_std``, ``optimality_noise_mean``): the policy, not one draw."""
        evaluation = self.agent.evaluation
        if not self.config.eval.noise_seeds or diffusion_chain(evaluation.policy) is None:
            return
        per_seed = [self.metrics]
        for offset in range(1, self.config.eval.noise_seeds + 1):
            policy = evaluation.with_noise_seed(evaluation.noise_seed + offset)
            results = evaluate_members(policy, self.env, self.population, optima=self.optima)
            per_seed.append([metrics for metrics, _, _ in results])
        for member, metrics in enumerate(self.metrics):
            returns = torch.tensor([seed[member]["return"] for seed in per_seed], dtype=torch.float64)
            metrics["return_noise_mean"], metrics["return_noise_std"] = float(returns.mean()), float(returns.std())
            if "optimality" in metrics:
                metrics["optimality_noise_mean"] = sum(seed[member]["optimality"] for seed in per_seed) / len(per_seed)

    def _evaluate_online_weights(self) -> None:
        """With an averaged actor (``eval.ema_decay``), the evaluation measures the average; evaluate the
        trained weights too, as ``online_return`` / ``online_optimality``, so a run shows what averaging gives."""
        if self.agent.online_eval_policy is None:
            return
        results = evaluate_members(self.agent.online_eval_policy, self.env, self.population, optima=self.optima)
        for metrics, (online, _, _) in zip(self.metrics, results):
            metrics.update({f"online_{key}": online[key] for key in ("return", "optimality") if key in online})

    def keep_best(self, member_weights: Callable[[], list[dict[str, Any]]], episodes: int) -> None:
        """``eval.keep_best``: a member whose last evaluation returned more than its kept policy keeps this one (its
        weights, ``member_weights()[member]``, with the return, optimality and episode); every member's metrics gain
        its kept policy's as ``kept_return``, ``kept_optimality`` and ``kept_episode``."""
        weights = None
        for member, metrics in enumerate(self.metrics):
            kept = self.kept[member]
            if kept is None or metrics["return"] > kept["return"]:
                weights = weights if weights is not None else member_weights()
                kept = {"return": metrics["return"], "optimality": metrics.get("optimality"), "episode": episodes,
                        "weights": copy.deepcopy(weights[member])}
                self.kept[member] = kept
            metrics.update({f"kept_{key}": kept[key] for key in ("return", "optimality", "episode")
                            if kept[key] is not None})

    def held_out(self, member: int) -> dict[str, Any] | None:
        """Member ``member``'s per-layout results with the held-out seeds (eval.json's ``held_out``), or None."""
        if not self.per_episode:
            return None
        return {"layouts": self.config.eval.layouts, "seeds": self.config.held_out_seeds, **self.per_episode[member]}

    def entries(self) -> dict[str, Any]:
        """Its part of a checkpoint: the last evaluation and the eval envs' runtime state."""
        return {"last_evaluation": {"metrics": self.metrics, "trajectories": self.trajectories,
                                    "per_episode": self.per_episode, "kept": self.kept},
                "eval_env": self.env.runtime_state()}

    def load_last(self, saved: dict[str, Any]) -> None:
        """The last evaluation of a checkpoint (``entries``)."""
        last = saved.get("last_evaluation", {"metrics": [], "trajectories": []})
        self.metrics, self.trajectories = last["metrics"], last["trajectories"]
        self.per_episode = last.get("per_episode", [])
        self.kept = last.get("kept", [None] * self.population)

    def load_envs(self, saved: dict[str, Any]) -> None:
        """The eval envs' runtime state of a checkpoint, where it evaluated on the same envs (else they start
        fresh: the resumed run asked for other evaluation envs)."""
        if all(saved["config"]["eval"][key] == getattr(self.config.eval, key)
               for key in ("episodes", "layout_seed", "layouts")):
            self.env.load_runtime_state(saved["eval_env"])
