"""One recipe run: the glue between its state (``run_state``), its evaluation (``evaluator``), its members' outputs
(``member_outputs``), its loggers and its checkpoint (``checkpoint``)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from tensordict import TensorDictBase
from torchrl.collectors import Collector
from torchrl.data import ReplayBuffer
from torchrl.envs.transforms import MultiStepTransform
from tqdm import tqdm

from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.objectives.agent import Agent
from rsma_torchrl.trainers import checkpoint as ckpt
from rsma_torchrl.trainers.evaluator import Evaluator
from rsma_torchrl.trainers.loggers import RunLogger
from rsma_torchrl.trainers.member_outputs import MemberOutputs
from rsma_torchrl.trainers.provenance import write_run_config
from rsma_torchrl.trainers.run_lock import RunDirectoryLock, check_unused, remove_leftover_temporaries
from rsma_torchrl.trainers.run_result import RunResult
from rsma_torchrl.trainers.run_state import RunState
from rsma_torchrl.trainers.stop_signals import StopSignals
from rsma_torchrl.trainers.training_config import TrainingConfig


class TrainingRun:
    """Restores a checkpoint (``resume``), logs episodes, updates and speeds, evaluates and checkpoints at every
    multiple of ``eval.every_episodes`` / ``checkpoint.every_episodes``, and writes each member's eval.json and
    trajectory.json (the final evaluation's first episode).

    A resume is exact: the checkpoint holds everything the run's future depends on (``checkpoint.RESUME_SCHEMA``),
    so N episodes + a resume to 2N give the numbers of 2N uninterrupted, and a resume to N the results of N. Call
    ``attach`` once the collector exists: it restores what the collector's construction would otherwise overwrite
    or draw from. A population (P > 1) is P runs in one (``member_outputs``); its checkpoint.pt, to resume from,
    stays in the run directory."""

    def __init__(self, config: TrainingConfig, run_dir: Path, agent: Agent, env: RsmaMecEnv,
                 buffer: ReplayBuffer | None = None, n_step: MultiStepTransform | None = None) -> None:
        self.config, self.run_dir, self.agent, self.env, self.buffer, self.n_step = (config, run_dir, agent, env,
                                                                                    buffer, n_step)
        self.state = RunState(config.num_envs, agent.population)
        self.evaluator = Evaluator(config, agent)
        self.saved = self._restore(ckpt.read_checkpoint(config.resume)) if config.resume else None
        self.name = config.exp_name or agent.name
        self.members = MemberOutputs(run_dir, config, agent, env)
        self.lock = RunDirectoryLock(run_dir)  # before the first write into the run directory
        self.lock.acquire()
        try:
            directories = self.members.dirs if agent.population == 1 else [run_dir, *self.members.dirs]
            check_unused(directories, config.resume)
            remove_leftover_temporaries(directories)
            logger = config.logger
            self.loggers = [RunLogger(d, self.name, logger.mode, logger.project, c, resumed=self.saved is not None)
                            for d, c in zip(self.members.dirs, self.members.configs)]
            if self.saved is not None:  # drop the rows a process stopped after its last checkpoint logged
                for member, run_logger in enumerate(self.loggers):
                    run_logger.curves.drop_after(self.state.logged_steps(member))
            for directory, member_config in zip(self.members.dirs, self.members.configs):
                write_run_config(directory, member_config, self.state.counters["episodes"])
        except BaseException:
            self.lock.release()
            raise
        self.stop_signals = StopSignals()  # installed by the loop (trainers.loops); after_batch ends it on a signal
        self.progress = tqdm(total=config.episodes, initial=self.state.counters["episodes"], desc=self.name, unit="ep")
        self.state.start_clock()

    @property
    def counters(self) -> dict[str, int]:
        return self.state.counters

    def _restore(self, saved: dict[str, Any]) -> dict[str, Any]:
        """Weights, optimisers, exploration, replay rows, n-step window, run state; RNGs wait for ``attach``."""
        ckpt.check_resumable(saved, self.config, self.agent.name)
        self.agent.load_state_dict(saved["agent_state"])
        if self.buffer is not None and saved["buffer"] is not None:
            ckpt.load_buffer_state(self.buffer, saved["buffer"], self.agent.replay_left_out)
        if self.n_step is not None and saved.get("n_step_window") is not None:
            ckpt.load_n_step_window(self.n_step, saved["n_step_window"])
        self.state.load(saved)
        self.evaluator.load_last(saved)
        return saved

    def attach(self, collector: Collector) -> None:
        """Remember the collector; on resume restore its carrier, the envs' runtime state and every RNG; else, with
        ``eval.at_start``, evaluate the starting policy."""
        self.collector = collector
        if self.saved is None:
            if self.config.eval.at_start:
                self.evaluate()
            return
        self.env.load_runtime_state(self.saved["env"])
        self.evaluator.load_envs(self.saved)
        ckpt.load_collector_state(collector, self.saved["collector"])
        ckpt.set_rng_state(self.saved["rng"])
        self.saved = None

    def remaining_frames(self) -> int:
        """Env steps left to collect, per member."""
        return self.config.episodes * self.env.config.num_slots - self.counters["frames"]

    def collected(self, batch: TensorDictBase) -> None:
        """Count a collector batch and log the episodes it finished, each in its member's logs."""
        for member, episode, advanced in self.state.count_batch(batch):
            self.loggers[member].log({f"train/{k}": v for k, v in episode.items()},
                                     step=self.state.member_episodes[member])
            if advanced:
                self.progress.update(1)
                self.progress.set_postfix(ret=f"{episode['return']:.1f}", eta=f"{episode['eta']:.3f}")

    def updated(self, scalars: list[dict[str, float]]) -> None:
        """Count one gradient step (of every member); log the means of its scalars and the speeds when due."""
        logged = self.state.count_update(scalars, self.config.logger.log_interval)
        if logged is not None:
            means, speeds = logged
            for run_logger, member_means in zip(self.loggers, means):
                run_logger.log(member_means | speeds, step=self.counters["updates"])

    def evaluate(self) -> None:
        self.state.last_eval = self.counters["episodes"]
        metrics = self.evaluator.evaluate()
        if self.config.eval.keep_best:
            self.evaluator.keep_best(self.members.weights, self.counters["episodes"])
        for run_logger, member_metrics in zip(self.loggers, metrics):
            run_logger.log({f"eval/{k}": v for k, v in member_metrics.items()}, step=self.counters["episodes"])

    def checkpoint(self, snapshot: bool = True) -> None:
        """Write checkpoint.pt (what the run resumes from), each member's weights for a population, and with
        ``checkpoint.snapshots`` (and ``snapshot``) the weights in snapshots/."""
        self.state.last_checkpoint = self.counters["episodes"]
        for run_logger in self.loggers:
            run_logger.flush()
        path = self.run_dir / "checkpoint.pt"
        ckpt.save_checkpoint(path, {
            "agent": self.agent.name, "agent_state": self.agent.state_dict(), "config": self.config.to_dict(),
            "buffer": ckpt.buffer_state(self.buffer) if self.buffer is not None else None,
            "n_step_window": None if self.n_step is None else ckpt.n_step_window_state(self.n_step),
            **self.state.entries(), **self.evaluator.entries(), "rng": ckpt.rng_state(),
            "env": self.env.runtime_state(), "collector": ckpt.collector_state(self.collector),
        })
        if self.agent.population > 1:  # each member's own weights, for evaluation
            self.members.save_weights("checkpoint.pt", self.counters, member_of=str(path))
        if self.config.checkpoint.snapshots and snapshot:  # the checkpoints recipes/diagnose.py follows
            self.members.save_weights(f"snapshots/episode_{self.counters['episodes']:06d}.pt", self.counters)

    def after_batch(self) -> bool:
        """Evaluate / checkpoint when due; True once the episode budget is spent or a stop signal came."""
        if self.state.crossed(self.state.last_eval, self.config.eval.every_episodes):
            self.evaluate()
        if self.state.crossed(self.state.last_checkpoint, self.config.checkpoint.every_episodes):
            self.checkpoint()
        return self.counters["episodes"] >= self.config.episodes or self.stop_signals.received is not None

    def interrupt(self) -> None:
        """Stopped by a signal between two batches: checkpoint here (no snapshot: those follow the schedule), then
        ``StopSignals.stop`` (the signal's earlier handler, TrainingInterrupted); the caller closes the run."""
        self.progress.close()
        self.checkpoint(snapshot=False)
        self.stop_signals.stop(str(self.run_dir / "checkpoint.pt"), self.counters["episodes"])

    def close(self) -> None:
        """Close the progress bar and the loggers of a run that stops early (an error); release the directory."""
        self.progress.close()
        for run_logger in getattr(self, "loggers", []):
            run_logger.close()
        self.lock.release()

    def finish(self) -> RunResult:
        """Final evaluation and checkpoint; writes each member's trajectory.json and eval.json, returns the
        first member's result."""
        self.progress.close()
        if self.state.last_eval != self.counters["episodes"] or not self.evaluator.metrics:
            self.evaluate()
        self.checkpoint()
        results = self.members.write_results(self.counters, self.state.wall_s(), self.evaluator)
        if self.config.eval.keep_best:  # each member's best-evaluated policy, as its checkpoint's weights are kept
            self.members.save_weights("kept.pt", self.counters, [kept["weights"] for kept in self.evaluator.kept],
                                      kept_episode=[kept["episode"] for kept in self.evaluator.kept])
        for run_logger in self.loggers:
            run_logger.close()
        self.lock.release()
        for result in results:
            print(json.dumps(result.to_dict()))
        return results[0]
