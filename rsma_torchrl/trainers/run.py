"""The bookkeeping every recipe shares: counters, logs, progress bar, periodic evaluation, checkpoints."""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any

import torch
from omegaconf import DictConfig, OmegaConf
from tensordict import TensorDict, TensorDictBase
from torchrl.collectors import Collector
from torchrl.data import ReplayBuffer
from torchrl.envs.transforms import MultiStepTransform
from tqdm import tqdm

from rsma_torchrl._torchrl_compat import multistep_window, set_multistep_window
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.modules.population import member_state_dict
from rsma_torchrl.objectives.agent import Agent
from rsma_torchrl.objectives.policies import diffusion_chain
from rsma_torchrl.trainers.builders import held_out_seeds, make_agent, make_eval_env
from rsma_torchrl.trainers.checkpoint import (
    CheckpointError,
    buffer_state,
    check_resume_config,
    collector_state,
    load_buffer_state,
    load_collector_state,
    read_checkpoint,
    rng_state,
    save_checkpoint,
    set_rng_state,
)
from rsma_torchrl.trainers.episodes import EpisodeTracker
from rsma_torchrl.trainers.evaluation import eval_optima, evaluate_members, per_episode, trajectory
from rsma_torchrl.trainers.loggers import RunLogger
from rsma_torchrl.trainers.provenance import write_run_config
from rsma_torchrl.trainers.run_lock import RunDirectoryLock, check_unused, remove_leftover_temporaries
from rsma_torchrl.trainers.stop_signals import StopSignals


def member_dirs(run_dir: Path, population: int) -> list[Path]:
    """Where each member of a run writes: the run directory itself, or ``member_<i>/`` in it for a population."""
    return [run_dir] if population == 1 else [run_dir / f"member_{i}" for i in range(population)]


class TrainingRun:
    """One recipe run: restores a checkpoint (``resume``), logs episodes, updates and speeds, evaluates and
    checkpoints at every multiple of ``eval.every_episodes`` / ``checkpoint.every_episodes``, and writes
    eval.json and trajectory.json (the final evaluation's first episode); eval.json's ``wall_s`` spans every
    resumed process.

    A resume is exact: the checkpoint holds everything the run's future depends on (weights, optimisers,
    replay rows, the steps an n-step transform holds back, RNG states, the env's and the collector's
    runtime state, partial log sums, the loop's pending fractional updates, the last evaluation), so N
    episodes + a resume to 2N give the numbers of 2N uninterrupted, and a resume to N the results of N.
    Call ``attach`` once the collector exists: it restores the state that the collector's construction
    would otherwise overwrite or draw from.

    A population (``population`` = P > 1) is P runs in one: the counters count per member (frames,
    episodes; every member takes each update), and member i writes the outputs of a single run seeded
    ``seed + i`` (config.yaml, curves.csv, eval.json, trajectory.json, and a checkpoint of its own weights for
    ``recipes/evaluate.py``) to ``member_<i>/``; the population's checkpoint.pt, to resume from, stays in
    the run directory.
    """

    def __init__(self, cfg: DictConfig, run_dir: Path, agent: Agent, env: RsmaMecEnv,
                 buffer: ReplayBuffer | None = None, n_step: MultiStepTransform | None = None) -> None:
        self.cfg, self.run_dir, self.agent, self.env, self.buffer = cfg, run_dir, agent, env, buffer
        self.n_step = n_step
        self.population = agent.population
        self.config = OmegaConf.to_container(cfg, resolve=True)
        self.counters = {"frames": 0, "updates": 0, "episodes": 0}
        self.loop_state: dict[str, float] = {"pending_updates": 0.0}
        self.tracker = EpisodeTracker(cfg.num_envs * self.population)
        self.member_episodes = [0] * self.population
        self.eval_env = make_eval_env(cfg, self.population)
        self.eval_optima = None
        self.update_sums: list[dict[str, float]] = [{} for _ in range(self.population)]
        self.update_count = 0
        self.last_eval = self.last_checkpoint = 0
        self.wall_before = 0.0  # training wall time of the processes this run resumed from
        self.saved: dict[str, Any] | None = None
        # the last evaluation: each member's metrics and the path of its first eval episode (trajectory.json)
        self.metrics: list[dict[str, float]] = []
        self.trajectories: list[dict[str, list]] = []
        # with env.layout=random: each member's per-copy (held-out layout) results (evaluation.per_episode)
        self.per_episode: list[dict[str, list[float]]] = []
        if cfg.resume:
            self._restore(read_checkpoint(cfg.resume))
        self.name = cfg.exp_name or agent.name
        self.member_dirs = member_dirs(run_dir, self.population)
        self.member_configs = [self._member_config(i) for i in range(self.population)]
        if self.population > 1:
            with torch.random.fork_rng():  # the template's initial weights must not draw from the run's RNG
                self.member_template = make_agent(OmegaConf.create(self.member_configs[0]),
                                                  RsmaMecEnv(env.config, device=env.device)).weights()
        self.lock = RunDirectoryLock(run_dir)  # before the first write into the run directory
        self.lock.acquire()
        try:
            directories = self.member_dirs if self.population == 1 else [run_dir, *self.member_dirs]
            check_unused(directories, cfg.resume)
            remove_leftover_temporaries(directories)
            resumed = self.saved is not None
            self.loggers = [RunLogger(d, self.name, cfg.logger.mode, cfg.logger.project, c, resumed=resumed)
                            for d, c in zip(self.member_dirs, self.member_configs)]
            if resumed:
                self._drop_rows_after_checkpoint()
            for directory, config in zip(self.member_dirs, self.member_configs):
                write_run_config(directory, config, self.counters["episodes"])
        except BaseException:
            self.lock.release()
            raise
        self.stop_signals = StopSignals()  # installed by the loop (trainers.loops); after_batch ends it on a signal
        self.progress = tqdm(total=cfg.episodes, initial=self.counters["episodes"], desc=self.name, unit="ep")
        self.start, self.start_counts = time.perf_counter(), dict(self.counters)

    def _member_config(self, member: int) -> dict[str, Any]:
        """The config of the single run that member ``member`` is (its seeds, population 1)."""
        if self.population == 1:
            return self.config
        seeds = {"seed": self.cfg.seed + member}
        if self.cfg.env_seed is not None:
            seeds["env_seed"] = self.cfg.env_seed + member
        return {**self.config, **seeds, "population": 1, "resume": None}

    def _restore(self, saved: dict[str, Any]) -> None:
        """Weights, optimisers, exploration, replay rows, counters and log sums; RNGs wait for ``attach``."""
        if "member_of" in saved:
            raise CheckpointError(f"resume={self.cfg.resume!r} is invalid: it holds the weights of member "
                                  f"{saved['member']} of a population, for evaluation; resume the population "
                                  f"from its checkpoint {saved['member_of']!r}")
        if saved["agent"] != self.agent.name:
            raise CheckpointError(f"resume={self.cfg.resume!r} is invalid: the checkpoint holds agent "
                                  f"{saved['agent']!r}, this run builds {self.agent.name!r}")
        check_resume_config(saved["config"], self.config, saved["counters"]["episodes"])
        self.agent.load_state_dict(saved["agent_state"])
        if self.buffer is not None and saved["buffer"] is not None:
            load_buffer_state(self.buffer, saved["buffer"], self.agent.replay_left_out)
        if self.n_step is not None and saved.get("n_step_window") is not None:
            window = saved["n_step_window"]
            set_multistep_window(self.n_step, TensorDict(window["rows"], batch_size=window["batch_shape"]))
        self.counters = dict(saved["counters"])
        self.member_episodes = list(saved["member_episodes"])
        self.loop_state = dict(saved["loop"])
        self.tracker.load_state_dict(saved["tracker"])
        self.update_sums, self.update_count = [dict(sums) for sums in saved["update_sums"]], saved["update_count"]
        self.last_eval, self.last_checkpoint = saved["last_eval"], saved["last_checkpoint"]
        self.wall_before = saved.get("wall_s", 0.0)
        last_evaluation = saved.get("last_evaluation", {"metrics": [], "trajectories": []})
        self.metrics, self.trajectories = last_evaluation["metrics"], last_evaluation["trajectories"]
        self.per_episode = last_evaluation.get("per_episode", [])
        self.saved = saved

    def _drop_rows_after_checkpoint(self) -> None:
        """Resumed into the directory of a run that was stopped after its last checkpoint: drop the rows that
        the stopped process logged past that checkpoint (the resumed run logs them again), so that curves.csv
        reads as one uninterrupted run. Each family's step is the counter it is logged at."""
        for member, logger in enumerate(self.loggers):
            logger.curves.drop_after({"train": self.member_episodes[member], "eval": self.counters["episodes"],
                                      "update": self.counters["updates"], "speed": self.counters["updates"]})

    def attach(self, collector: Collector) -> None:
        """Remember the collector; on resume restore its carrier, the envs' runtime state and every RNG."""
        self.collector = collector
        if self.saved is None:
            return
        self.env.load_runtime_state(self.saved["env"])
        same_eval_envs = all(self.saved["config"]["eval"][key] == self.config["eval"][key]
                             for key in ("episodes", "layout_seed", "layouts"))
        if same_eval_envs:  # else the run asked for other evaluation envs: they start fresh
            self.eval_env.load_runtime_state(self.saved["eval_env"])
        load_collector_state(collector, self.saved["collector"])
        set_rng_state(self.saved["rng"])
        self.saved = None

    def remaining_frames(self) -> int:
        """Env steps left to collect, per member."""
        return self.cfg.episodes * self.env.config.num_slots - self.counters["frames"]

    def collected(self, batch: TensorDictBase) -> None:
        """Count a collector batch and log the episodes it finished, each in its member's logs."""
        self.counters["frames"] += batch.numel() // self.population
        for env, episode in self.tracker.update(batch):
            member = env // self.cfg.num_envs
            self.member_episodes[member] += 1
            self.loggers[member].log({f"train/{k}": v for k, v in episode.items()}, step=self.member_episodes[member])
            if min(self.member_episodes) > self.counters["episodes"]:
                self.counters["episodes"] += 1
                self.progress.update(1)
                self.progress.set_postfix(ret=f"{episode['return']:.1f}", eta=f"{episode['eta']:.3f}")

    def updated(self, scalars: list[dict[str, float]]) -> None:
        """Count one gradient step (of every member); log each member's means of its scalars and the speeds
        every logger.log_interval."""
        self.counters["updates"] += 1
        self.update_count += 1
        for sums, member_scalars in zip(self.update_sums, scalars):
            for key, value in member_scalars.items():
                sums[key] = sums.get(key, 0.0) + value
        if self.update_count >= self.cfg.logger.log_interval:
            elapsed = time.perf_counter() - self.start
            speeds = {f"speed/{name}_per_s": (self.counters[key] - self.start_counts[key]) / elapsed
                      for name, key in (("env_steps", "frames"), ("updates", "updates"))}
            for logger, sums in zip(self.loggers, self.update_sums):
                means = {f"update/{k}": v / self.update_count for k, v in sums.items()}
                logger.log(means | speeds, step=self.counters["updates"])
            self.update_sums, self.update_count = [{} for _ in range(self.population)], 0

    def evaluate(self) -> None:
        """Deterministic episodes on the eval envs; with ``eval.optimality``, each member's return also as a
        fraction of the DP optimum of its placements (solved at the first evaluation, cached on disk)."""
        self.last_eval = self.counters["episodes"]
        if self.cfg.eval.optimality and self.eval_optima is None:
            self.eval_optima = eval_optima(self.eval_env)
        results = evaluate_members(self.agent.eval_policy, self.eval_env, self.population, optima=self.eval_optima)
        self.metrics = [metrics for metrics, _, _ in results]
        self.trajectories = [trajectory(rollout, self.eval_env) for _, rollout, _ in results]
        if self.cfg.env.layout == "random":  # each eval copy is its own held-out layout: report each
            self.per_episode = [per_episode(rollout, optima) for _, rollout, optima in results]
        self._evaluate_noise_seeds()
        self._evaluate_online_weights()
        for logger, metrics in zip(self.loggers, self.metrics):
            logger.log({f"eval/{k}": v for k, v in metrics.items()}, step=self.counters["episodes"])

    def _evaluate_noise_seeds(self) -> None:
        """With ``eval.noise_seeds`` = n > 0 and a diffusion actor, evaluate n more times with the chain's noise
        seeded ``actor.eval_seed + 1 .. + n`` and report the mean and spread over all n + 1 noise seeds
        (``return_noise_mean``, ``return_noise_std``, ``optimality_noise_mean``): the policy, not one draw."""
        evaluation = self.agent.evaluation
        if not self.cfg.eval.noise_seeds or diffusion_chain(evaluation.policy) is None:
            return
        per_seed = [self.metrics]
        for offset in range(1, self.cfg.eval.noise_seeds + 1):
            policy = evaluation.with_noise_seed(evaluation.noise_seed + offset)
            results = evaluate_members(policy, self.eval_env, self.population, optima=self.eval_optima)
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
        results = evaluate_members(self.agent.online_eval_policy, self.eval_env, self.population,
                                   optima=self.eval_optima)
        for metrics, (online, _, _) in zip(self.metrics, results):
            metrics.update({f"online_{key}": online[key] for key in ("return", "optimality") if key in online})

    def checkpoint(self, snapshot: bool = True) -> None:
        """Write checkpoint.pt (what the run resumes from), each member's weights for a population, and with
        ``checkpoint.snapshots`` (and ``snapshot``) the weights in snapshots/."""
        self.last_checkpoint = self.counters["episodes"]
        for logger in self.loggers:
            logger.flush()
        path = self.run_dir / "checkpoint.pt"
        save_checkpoint(path, {
            "agent": self.agent.name,
            "agent_state": self.agent.state_dict(),
            "buffer": buffer_state(self.buffer) if self.buffer is not None else None,
            "n_step_window": self._n_step_window(),
            "counters": dict(self.counters),
            "member_episodes": list(self.member_episodes),
            "loop": dict(self.loop_state),
            "tracker": self.tracker.state_dict(),
            "update_sums": [dict(sums) for sums in self.update_sums],
            "update_count": self.update_count,
            "last_eval": self.last_eval,
            "last_checkpoint": self.last_checkpoint,
            "last_evaluation": {"metrics": self.metrics, "trajectories": self.trajectories,
                                "per_episode": self.per_episode},
            "wall_s": self.wall_s(),
            "config": self.config,
            "rng": rng_state(),
            "env": self.env.runtime_state(),
            "eval_env": self.eval_env.runtime_state(),
            "collector": collector_state(self.collector),
        })
        snapshots = self.cfg.checkpoint.snapshots and snapshot
        if self.population == 1 and not snapshots:
            return
        weights = self._member_weights()
        if self.population > 1:  # each member's own weights, for evaluation
            self._save_member_weights(weights, "checkpoint.pt", member_of=str(path))
        if snapshots:  # the checkpoints recipes/diagnose.py follows over training
            self._save_member_weights(weights, f"snapshots/episode_{self.counters['episodes']:06d}.pt")

    def wall_s(self) -> float:
        """Wall time of the whole run so far, over every process it was resumed through."""
        return self.wall_before + time.perf_counter() - self.start

    def _n_step_window(self) -> dict[str, Any] | None:
        """The last n collected steps that the n-step transform holds back (their transitions are not written yet)."""
        window = None if self.n_step is None else multistep_window(self.n_step)
        if window is None:
            return None
        return {"rows": window.to_dict(), "batch_shape": list(window.batch_size)}

    def _member_weights(self) -> list[dict[str, Any]]:
        """Each member's weights (``Agent.weights``) in the layout of a single run's."""
        weights = self.agent.weights()
        if self.population == 1:
            return [weights]
        return [{part: member_state_dict(state, self.member_template[part], member, self.population)
                 for part, state in weights.items()} for member in range(self.population)]

    def _save_member_weights(self, weights: list[dict[str, Any]], relative: str, **extra: Any) -> None:
        """Each member's ``weights`` (``_member_weights``) with its config at ``<member dir>/<relative>``."""
        for member, (directory, config, member_weights) in enumerate(zip(self.member_dirs, self.member_configs,
                                                                            weights)):
            path = directory / relative
            path.parent.mkdir(parents=True, exist_ok=True)
            save_checkpoint(path, {
                "agent": self.agent.name, "agent_state": member_weights, "counters": dict(self.counters),
                "config": config, "rng": rng_state(), "member": member, **extra,
            })

    def after_batch(self) -> bool:
        """Evaluate / checkpoint when due; True once the episode budget is spent or a stop signal came."""
        if self._crossed(self.last_eval, self.cfg.eval.every_episodes):
            self.evaluate()
        if self._crossed(self.last_checkpoint, self.cfg.checkpoint.every_episodes):
            self.checkpoint()
        return self.counters["episodes"] >= self.cfg.episodes or self.stop_signals.received is not None

    def interrupt(self) -> None:
        """Stopped by a signal between two batches: checkpoint here (no snapshot: those follow the schedule), then
        ``StopSignals.stop`` (the signal's earlier handler, TrainingInterrupted); the caller closes the run."""
        self.progress.close()
        self.checkpoint(snapshot=False)
        self.stop_signals.stop(str(self.run_dir / "checkpoint.pt"), self.counters["episodes"])

    def _crossed(self, last: int, every: int) -> bool:
        """Whether the episode count has passed a multiple of ``every`` since ``last``: the schedule is
        absolute (the first batch end at or after each multiple), so an extra evaluation or checkpoint, as a
        run's end makes, does not shift the later ones, and a run resumed from a budget that is a multiple of
        ``every`` evaluates where the uninterrupted run does, also when a batch holds several episodes (PPO)."""
        return self.counters["episodes"] // every > last // every

    def close(self) -> None:
        """Close the progress bar and the loggers of a run that stops early (an error); release the directory."""
        self.progress.close()
        for logger in getattr(self, "loggers", []):
            logger.close()
        self.lock.release()

    def finish(self) -> dict[str, float]:
        """Final evaluation and checkpoint; writes each member's trajectory.json and eval.json, returns the
        first member's eval.json content."""
        self.progress.close()
        if self.last_eval != self.counters["episodes"] or not self.metrics:
            self.evaluate()
        self.checkpoint()
        wall = self.wall_s()
        results = []
        for member, (directory, metrics, flight) in enumerate(zip(self.member_dirs, self.metrics, self.trajectories)):
            result = {"agent": self.agent.name, **self.counters, "wall_s": wall, **metrics}
            if self.population > 1:
                result["population"] = self.population
            if self.per_episode:
                result["held_out"] = {"layouts": self.cfg.eval.layouts,
                                      "seeds": held_out_seeds(self.cfg), **self.per_episode[member]}
            (directory / "eval.json").write_text(json.dumps(result, indent=2))
            (directory / "trajectory.json").write_text(json.dumps(flight))
            results.append(result)
        for logger in self.loggers:
            logger.close()
        self.lock.release()
        for result in results:
            print(json.dumps(result))
        return results[0]
