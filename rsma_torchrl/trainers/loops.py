"""The training loops of the recipes: off-policy (GDRS, DQNRS) and on-policy (PPORS), one entry point.

They live in the package, not in ``recipes/``, so that a Hydra launcher running a job in another
process (joblib, Ray, Slurm) can import them.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import torch
from omegaconf import DictConfig
from tensordict import TensorDictBase
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer
from torchrl.data.replay_buffers import RandomSampler, SamplerWithoutReplacement

from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.modules.distribution import NonFiniteLogitsError
from rsma_torchrl.objectives.agent import Agent, TrainingDivergedError
from rsma_torchrl.trainers.builders import make_agent, make_env, seed_everything, validate_training_config
from rsma_torchrl.trainers.n_step import EpisodeEndMultiStep
from rsma_torchrl.trainers.run import TrainingRun
from rsma_torchrl.trainers.run_result import RunResult
from rsma_torchrl.trainers.training_config import TrainingConfig


def _run_guarded(loop: Callable[[], None], run: TrainingRun, collector: Collector) -> dict[str, float]:
    """Run the loop, then the run's final evaluation and checkpoint (which reads the collector's carrier, so
    the collector shuts down only after it); a policy whose logits became NaN / inf stops the loop with
    TrainingDivergedError. A run resumed at its budget skips the loop: it only writes its results. A stop signal
    (``stop_signals``) ends the loop after its batch: the run checkpoints there and raises TrainingInterrupted."""
    try:
        with run.stop_signals:
            try:
                if run.counters["episodes"] < run.config.episodes:
                    loop()
            except NonFiniteLogitsError as err:
                raise TrainingDivergedError(f"training diverged after update {run.counters['updates']}: {err}; "
                                            "lower the learning rates (optim.lr_actor, optim.lr_critic)") from None
            if run.stop_signals.received is not None and run.counters["episodes"] < run.config.episodes:
                run.interrupt()
        return run.finish()
    except BaseException:
        run.close()
        raise
    finally:
        collector.shutdown()


def member_rows(batch: TensorDictBase, population: int) -> TensorDictBase:
    """A collector batch [P * n, T] (member-major) as replay rows [n * T, P]: row j holds transition j of
    every member, so one sampled row index gives each member a transition of its own."""
    return batch.reshape(population, -1).transpose(0, 1).contiguous()


def member_batch(rows: TensorDictBase) -> TensorDictBase:
    """Sampled replay rows [B, P] as the loss batch [P, B]: member i's B transitions in row i."""
    return rows.transpose(0, 1).contiguous()


def _setup(cfg: TrainingConfig | DictConfig) -> tuple[TrainingConfig, RsmaMecEnv, Agent]:
    config = validate_training_config(cfg)
    if config.threads is not None:  # process-wide, as torch has it
        torch.set_num_threads(config.threads)
    seed_everything(config.seed)
    env = make_env(config, config.num_envs, config.effective_env_seed, config.population)
    return config, env, make_agent(config, env, config.population)


def available_memory() -> int | None:
    """Bytes of memory available to new allocations (Linux's MemAvailable), None where unknown."""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def check_replay_memory(config: TrainingConfig, env: RsmaMecEnv) -> None:
    """Refuse, before allocating, a replay buffer that cannot fit in memory: replay.size rows of one transition
    per member, each the env's observation and done flags twice (now and next), its action and its reward,
    sized from the env's specs (no step is taken)."""
    batch = len(env.batch_size)

    def spec_bytes(spec) -> int:
        return sum(leaf.shape[batch:].numel() * torch.empty((), dtype=leaf.dtype).element_size()
                   for leaf in spec.values(True, True))

    per_transition = (2 * (spec_bytes(env.full_observation_spec) + spec_bytes(env.full_done_spec))
                      + spec_bytes(env.full_reward_spec) + spec_bytes(env.full_action_spec))
    needed = config.replay.size * config.population * per_transition
    available = available_memory() if config.device == "cpu" else None
    if available is not None and needed > available:
        raise ValueError(f"replay.size={config.replay.size} is invalid here: with population={config.population} it "
                         f"needs about {needed / 2**30:.1f} GiB ({per_transition} bytes per transition), and this "
                         f"machine has {available / 2**30:.1f} GiB available; lower replay.size or population")


def train_off_policy(cfg: TrainingConfig | DictConfig, run_dir: Path) -> RunResult:
    """Algorithm 1 of the paper: a Collector steps the batched env, transitions go to a replay buffer,
    and every collected transition is followed by ``optim.updates_per_transition`` gradient steps
    (for a population: per member transition, each step updating every member on its own rows). With
    ``optim.n_steps`` = n > 1 the buffer stores n-step transitions, each written once its n steps are
    collected."""
    config, env, agent = _setup(cfg)
    population, replay, optim = agent.population, config.replay, config.optim
    check_replay_memory(config, env)
    buffer = ReplayBuffer(storage=LazyTensorStorage(replay.size, device=config.device),
                          sampler=RandomSampler(), batch_size=replay.batch_size)
    n_step = EpisodeEndMultiStep(optim.n_steps, optim.gamma) if optim.n_steps > 1 else None
    run = TrainingRun(config, run_dir, agent, env, buffer, n_step)
    frames_per_batch = config.collector.steps_per_batch * config.num_envs * population
    random_frames = config.collector.init_random_steps * config.num_envs
    collector = Collector(
        env,
        agent.collect_policy,
        frames_per_batch=frames_per_batch,
        total_frames=max(run.remaining_frames() * population, frames_per_batch),
        init_random_frames=max(random_frames - run.counters["frames"], 0) * population,
        auto_register_policy_transforms=False,
    )
    run.attach(collector)

    def loop() -> None:
        for batch in collector:
            rows = batch if n_step is None else n_step.inv(batch)
            if rows is not None:
                buffer.extend(member_rows(rows.exclude(*agent.replay_left_out), population))
            run.collected(batch)
            transitions = batch.numel() // population
            if agent.exploration is not None:
                agent.exploration.step(transitions)
            if len(buffer) >= replay.batch_size and run.counters["frames"] >= random_frames:
                run.state.loop["pending_updates"] += optim.updates_per_transition * transitions
                while run.state.loop["pending_updates"] >= 1:
                    run.state.loop["pending_updates"] -= 1
                    loss = agent.loss(member_batch(buffer.sample()))
                    run.updated(agent.step_optimizers(loss, update=run.counters["updates"] + 1))
            if run.after_batch():
                break

    return _run_guarded(loop, run, collector)


def train_on_policy(cfg: TrainingConfig | DictConfig, run_dir: Path) -> RunResult:
    """PPO: each collector batch (loss.steps_per_batch env steps per copy) gets loss.epochs passes, each
    recomputing the GAE advantages and drawing minibatches without replacement (the same row indices for
    every member of a population, each member on its own transitions)."""
    config, env, agent = _setup(cfg)
    population, ppo = agent.population, config.loss
    advantage = agent.extras["advantage"]
    frames_per_batch = ppo.steps_per_batch * config.num_envs * population
    buffer = ReplayBuffer(storage=LazyTensorStorage(frames_per_batch // population, device=config.device),
                          sampler=SamplerWithoutReplacement(), batch_size=ppo.minibatch_size)
    run = TrainingRun(config, run_dir, agent, env)
    collector = Collector(env, agent.collect_policy, frames_per_batch=frames_per_batch,
                          total_frames=max(run.remaining_frames() * population, frames_per_batch),
                          auto_register_policy_transforms=False)
    run.attach(collector)

    def loop() -> None:
        for batch in collector:
            run.collected(batch)
            for _ in range(ppo.epochs):
                with torch.no_grad():
                    advantage(batch)
                buffer.empty()
                buffer.extend(member_rows(batch, population))
                for minibatch in buffer:
                    minibatch = member_batch(minibatch)
                    # a member's one-transition minibatch has no spread to normalise by: ClipPPOLoss skips
                    # a one-element advantage for a single agent, and a population must do the same
                    agent.loss.normalize_advantage = minibatch.shape[1] > 1
                    loss = agent.loss(minibatch)
                    run.updated(agent.step_optimizers(loss, ppo.max_grad_norm, update=run.counters["updates"] + 1))
            if run.after_batch():
                break

    return _run_guarded(loop, run, collector)


@contextmanager
def denormals_flushed(enabled: bool) -> Iterator[None]:
    """Flush denormal floats to zero on the CPU for the block, then restore the IEEE default.

    Trained networks produce denormals in the diffusion chain, and keeping them costs about 20 % of a
    GDRS update; torch's switch is process-wide and has no getter, hence the restore to the default.
    """
    torch.set_flush_denormal(enabled)
    try:
        yield
    finally:
        torch.set_flush_denormal(False)


def train(cfg: TrainingConfig | DictConfig, run_dir: Path) -> RunResult:
    """Train the agent the config's loss names: PPO on-policy, SAC and DQN off-policy; denormals are flushed
    to zero for the run when ``flush_denormals``."""
    config = TrainingConfig.of(cfg)
    loop = train_on_policy if config.loss.name == "ppo" else train_off_policy
    with denormals_flushed(config.flush_denormals):
        return loop(config, run_dir)
