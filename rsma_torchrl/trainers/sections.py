"""The typed configs of a training run's own sections: the replay, the collector, the evaluation, the checkpoints
and the logger, each a frozen dataclass validated once with errors naming the field and its range (``Checked``), and
a Hydra group's ``default`` node (``hydra_config.register_configs``)."""

from __future__ import annotations

from dataclasses import dataclass

from rsma_torchrl.checked import MAX_SEED, Checked
from rsma_torchrl.objectives.configs import OptimConfig

MAX_MODE_DRAWS = 4096
EVAL_LAYOUTS = ("drawn", "fixed")  # env.layout=random's held-out layouts (trainers.builders.make_eval_env)
LOGGER_MODES = ("offline", "online", "disabled")


@dataclass(frozen=True)
class ReplayConfig(Checked):
    """The replay buffer of the off-policy agents (GDRS, DQNRS)."""

    SECTION = "replay"
    size: int = 100000  # transitions kept (per member of a population)
    batch_size: int = 64  # transitions per gradient step

    def __post_init__(self) -> None:
        self._integer("size", 1)
        self._integer("batch_size", 1)
        if self.size < self.batch_size:
            self._fail("size", f"must be >= replay.batch_size={self.batch_size}, or no minibatch can ever be drawn")


@dataclass(frozen=True)
class CollectorConfig(Checked):
    """How the off-policy agents collect: env steps between rounds of updates, random steps first."""

    SECTION = "collector"
    steps_per_batch: int = 1  # env steps (per copy) between two rounds of updates
    init_random_steps: int = 0  # env steps (per copy) of uniform random actions before learning

    def __post_init__(self) -> None:
        self._integer("steps_per_batch", 1)
        self._integer("init_random_steps", 0)


@dataclass(frozen=True)
class EvalConfig(Checked):
    """The evaluation: when, on which layouts, and with which policy (``objectives.evaluation_policy``)."""

    SECTION = "eval"
    every_episodes: int = 50  # evaluate at the first batch end at or after every multiple of this many episodes
    episodes: int = 4  # evaluation copies; held-out layouts from layout_seed when env.layout=random
    layout_seed: int = 100000
    layouts: str = "drawn"  # env.layout=random's held-out layouts: drawn (one draw of `episodes` layouts seeded
    #   layout_seed) | fixed (the fixed layout of each seed layout_seed .. layout_seed + episodes - 1); seeds the
    #   training uses are refused
    noise_seeds: int = 4  # diffusion actor: also evaluate with eval_seed + 1..n and report the mean over n + 1 seeds
    mode_draws: int = 1  # diffusion actor's deterministic action: 1, the argmax of one chain run (eval_seed's noise);
    #   N > 1, the policy's per-branch mode over N runs
    ema_decay: float = 0.0  # d in (0, 1): evaluate a moving average of the actor's weights (SAC); 0: the trained ones
    optimality: bool = True  # also report return / DP optimum of the eval placements (solved once, cached on disk)
    at_start: bool = False  # also evaluate the starting policy, at episode 0 (a warm start's, init=), before training
    keep_best: bool = False  # keep each member's best-evaluated policy (kept.pt) and report its return (kept_*): on
    #   a fixed layout, where an evaluation is the policy's exact return, the run delivers the best policy it evaluated

    def __post_init__(self) -> None:
        self._integer("every_episodes", 1)
        self._integer("episodes", 1)
        self._integer("layout_seed", 0, MAX_SEED - (self.episodes - 1) if isinstance(self.episodes, int) else None)
        self._choice("layouts", EVAL_LAYOUTS)
        self._integer("noise_seeds", 0, 1000)
        self._integer("mode_draws", 1, MAX_MODE_DRAWS)
        if self.ema_decay != 0.0:
            self._number("ema_decay", 0.0, 1.0, low_open=True)
            if self.ema_decay >= 1.0:
                self._fail("ema_decay", "must be < 1 (1 would never move the average)")
        self._boolean("optimality")
        self._boolean("at_start")
        self._boolean("keep_best")


@dataclass(frozen=True)
class CheckpointConfig(Checked):
    """When a run writes its checkpoint (what it resumes from)."""

    SECTION = "checkpoint"
    every_episodes: int = 50
    snapshots: bool = False  # also keep every checkpoint's weights in snapshots/ (recipes/diagnose.py plots them)

    def __post_init__(self) -> None:
        self._integer("every_episodes", 1)
        self._boolean("snapshots")


@dataclass(frozen=True)
class LoggerConfig(Checked):
    """Where a run's scalars go besides its CSV files."""

    SECTION = "logger"
    mode: str = "offline"  # wandb's mode: offline | online | disabled (CSV is always written)
    project: str = "rsma-torchrl"
    log_interval: int = 100  # updates between two logged means of the update scalars

    def __post_init__(self) -> None:
        self._choice("mode", LOGGER_MODES)
        if not isinstance(self.project, str) or not self.project:
            self._fail("project", "must be a non-empty string")
        self._integer("log_interval", 1)


# the run's sections with one typed config each (Hydra groups with a ``default`` node), beside actor and loss
SECTION_CONFIGS = {"optim": OptimConfig, "replay": ReplayConfig, "collector": CollectorConfig, "eval": EvalConfig,
                   "checkpoint": CheckpointConfig, "logger": LoggerConfig}
