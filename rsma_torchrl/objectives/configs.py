"""The typed configs of a training run besides the env's: the actor, the losses (critics and temperature), the
optimisation, the replay, the collector, the evaluation, the checkpoints and the logger.

Each is a frozen dataclass validated once, in ``__post_init__``, with an error naming the field and its range,
and holds the one default of each of its fields. ``register_configs`` stores a node of each in Hydra's
ConfigStore (groups ``actor``, ``loss``, ``optim`` and the sections below), so the recipes compose them as the env's
``ScenarioConfig``; the nodes leave the types to ``__post_init__``, which checks them with the ranges.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

from rsma_torchrl.modules.activations import MISH_IMPLEMENTATIONS
from rsma_torchrl.modules.diffusion import BETA_MAX, BETA_MIN, DENOISING_STEPS
from rsma_torchrl.modules.pairwise import CRITIC_PAIRS
from rsma_torchrl.path_names import check_path_name

MAX_SEED = 2**63 - 1
MAX_POPULATION = 4096
MAX_THREADS = 1024
MAX_DENOISING_STEPS = 1000
MAX_MODE_DRAWS = 4096
EVAL_LAYOUTS = ("drawn", "fixed")  # env.layout=random's held-out layouts (trainers.builders.make_eval_env)
LOGGER_MODES = ("offline", "online", "disabled")
LOSS_NOISE = ("fixed", "fresh")
CRITIC_COMBINE = ("min", "mean")  # how SAC's critics combine in the targets and the actor's loss


class Checked:
    """Field checks for a config dataclass whose errors read ``<section>.<field>=<value> is invalid: ...``."""

    SECTION = ""

    def _fail(self, name: str, allowed: str) -> None:
        field = f"{self.SECTION}.{name}" if self.SECTION else name
        raise ValueError(f"{field}={getattr(self, name)!r} is invalid: {allowed}")

    def _integer(self, name: str, low: int, high: int | None = None) -> None:
        value = getattr(self, name)
        if not (isinstance(value, int) and not isinstance(value, bool) and value >= low
                and (high is None or value <= high)):
            self._fail(name, f"must be an integer >= {low}" + ("" if high is None else f" and <= {high}"))

    def _number(self, name: str, low: float, high: float = math.inf, low_open: bool = False) -> None:
        value = getattr(self, name)
        ok = (isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
              and (value > low if low_open else value >= low) and value <= high)
        if not ok:
            self._fail(name, f"must be a finite number in {'(' if low_open else '['}{low:g}, {high:g}]")

    def _optional_number(self, name: str, low: float, high: float) -> None:
        if getattr(self, name) is not None:
            self._number(name, low, high, low_open=True)

    def _boolean(self, name: str) -> None:
        if not isinstance(getattr(self, name), bool):
            self._fail(name, "must be true or false")

    def _choice(self, name: str, allowed: tuple[str, ...]) -> None:
        if getattr(self, name) not in allowed:
            self._fail(name, f"must be one of {allowed}")

    @classmethod
    def from_dict(cls, values: dict[str, Any]):
        """Build from a plain mapping (a Hydra node), refusing unknown keys by name."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValueError(f"{cls.SECTION}.{unknown[0]}={values[unknown[0]]!r} is invalid: must be absent, "
                             f"{cls.__name__} ({cls.SECTION}={values.get('name', '')}) has no such field; its fields: "
                             f"{sorted(known)}")
        return cls(**values)


@dataclass(frozen=True)
class DiffusionActorConfig(Checked):
    """GDRS's diffusion actor (docs/system_model.md section 6); the options that are not the paper's chain are
    explained in docs/options.md ("The diffusion actor's options")."""

    SECTION = "actor"
    name: str = "diffusion"
    denoising_steps: int = DENOISING_STEPS  # T, the reverse chain's steps
    beta_min: float = BETA_MIN  # the VP noise schedule's first beta
    beta_max: float = BETA_MAX  # its last beta
    eval_seed: int = 0  # the seed of the chain's noise in evaluation (re-seeded at every call: reproducible actions)
    logit_scale: float | None = None  # s0 > 0: logits = a per-logit gain (starting at s0) times z_0; None: the paper's
    learn_logit_scale: bool = True  # false: the gain stays s0 (a fixed softmax temperature 1 / s0)
    loss_noise: str = "fresh"  # fresh: new chain noise in every loss evaluation, as collection samples (the paper);
    #   fixed: the evaluation's seeded noise
    eps_tanh: bool = True  # false: the chain's noise estimate without the paper's tanh
    saturation_penalty: float = 0.0  # lambda > 0: the actor loss adds lambda * mean relu(|x| - 2.65)^2 (eps_tanh)
    logit_bound: float | None = None  # c > 0: a bounded x0 estimate at every step, logits in (-c, c); None: the paper's
    hidden_width: int = 256  # the denoiser's two hidden layers' width (the paper's 256)

    def __post_init__(self) -> None:
        self._choice("name", ("diffusion",))
        self._integer("hidden_width", 1, 65536)
        self._integer("denoising_steps", 1, MAX_DENOISING_STEPS)
        self._integer("eval_seed", 0, MAX_SEED)
        self._number("beta_min", 0.0, 1e3, low_open=True)
        self._number("beta_max", self.beta_min, 1e3)
        self._optional_number("logit_scale", 0.0, 1e3)
        self._boolean("learn_logit_scale")
        self._choice("loss_noise", LOSS_NOISE)
        self._boolean("eps_tanh")
        self._number("saturation_penalty", 0.0, 1e6)
        if self.saturation_penalty > 0 and not self.eps_tanh:
            self._fail("saturation_penalty", "must be 0 with actor.eps_tanh=false (it penalises the saturation of "
                       "the chain's tanh)")
        self._optional_number("logit_bound", 0.0, 1e3)


@dataclass(frozen=True)
class MlpActorConfig(Checked):
    """A plain MLP actor: with loss=sac, the "discrete SAC without diffusion" ablation; PPORS's policy."""

    SECTION = "actor"
    name: str = "mlp"
    logit_bound: float | None = None  # c > 0: logits c tanh(x / c); None: the paper's

    def __post_init__(self) -> None:
        self._choice("name", ("mlp",))
        self._optional_number("logit_bound", 0.0, 1e3)


@dataclass(frozen=True)
class SacLossConfig(Checked):
    """TorchRL's DiscreteSACLoss (GDRS): the critics and the temperature."""

    SECTION = "loss"
    name: str = "sac"
    alpha: float = 0.05  # the temperature (its start when learned)
    learn_alpha: bool = False  # learn the temperature towards target_entropy_fraction of the maximum entropy
    lr_alpha: float = 3e-4
    target_entropy_fraction: float = 0.2
    tau: float = 0.005  # the target critics' soft update
    num_critics: int = 2  # critics that the targets and the actor combine (the paper's double critics); 1: no minimum
    critic_combine: str = "min"  # min: the critics' minimum per option (the paper's) | mean: their average
    critic_pairs: str = "none"  # none: Q the per-branch sum (the paper's) | flight | all: pair tables (pairwise)

    def __post_init__(self) -> None:
        self._choice("name", ("sac",))
        self._number("alpha", 0.0, 1e6, low_open=True)
        self._boolean("learn_alpha")
        self._number("lr_alpha", 0.0, low_open=True)
        self._number("target_entropy_fraction", 0.0, 1.0)
        self._number("tau", 0.0, 1.0, low_open=True)
        self._integer("num_critics", 1, 10)
        self._choice("critic_combine", CRITIC_COMBINE)
        self._choice("critic_pairs", CRITIC_PAIRS)


@dataclass(frozen=True)
class DqnLossConfig(Checked):
    """TorchRL's DQNLoss with branch-decomposed Q-values (DQNRS) and its epsilon-greedy exploration."""

    SECTION = "loss"
    name: str = "dqn"
    double_dqn: bool = False
    eps_init: float = 1.0
    eps_end: float = 0.05
    eps_steps: int = 20000  # env steps (per copy) of the linear epsilon schedule
    tau: float = 0.005  # the target network's soft update

    def __post_init__(self) -> None:
        self._choice("name", ("dqn",))
        self._boolean("double_dqn")
        self._number("eps_init", 0.0, 1.0)
        self._number("eps_end", 0.0, 1.0)
        self._integer("eps_steps", 1)
        self._number("tau", 0.0, 1.0, low_open=True)


@dataclass(frozen=True)
class PpoLossConfig(Checked):
    """TorchRL's ClipPPOLoss + GAE with an MLP policy (PPORS); on-policy, so replay and updates_per_transition
    do not apply."""

    SECTION = "loss"
    name: str = "ppo"
    steps_per_batch: int = 1000  # env steps (per copy) collected between two rounds of updates
    epochs: int = 10
    minibatch_size: int = 64
    clip_epsilon: float = 0.2
    entropy_coeff: float = 0.01
    critic_coeff: float = 0.5
    gae_lambda: float = 0.95
    max_grad_norm: float = 0.5

    def __post_init__(self) -> None:
        self._choice("name", ("ppo",))
        for name in ("steps_per_batch", "epochs", "minibatch_size"):
            self._integer(name, 1)
        self._number("clip_epsilon", 0.0, 1.0, low_open=True)
        self._number("entropy_coeff", 0.0, 1e6)
        self._number("critic_coeff", 0.0, 1e6)
        self._number("gae_lambda", 0.0, 1.0)
        self._number("max_grad_norm", 0.0, low_open=True)


@dataclass(frozen=True)
class OptimConfig(Checked):
    """The optimisation: learning rates, discount, updates per collected transition, n-step targets."""

    SECTION = "optim"
    lr_actor: float = 5e-4
    lr_critic: float = 5e-4
    gamma: float = 0.95
    updates_per_transition: float = 1.0
    n_steps: int = 1  # n-step TD targets from the replay buffer (MultiStepTransform); 1: the paper's one-step target
    actor_delay: int = 0  # SAC: gradient steps before the actor's first, so the critics first learn the values of
    #                       the policy the run starts from (a warm start, init=); 0: the paper's

    def __post_init__(self) -> None:
        self._number("lr_actor", 0.0, low_open=True)
        self._number("lr_critic", 0.0, low_open=True)
        self._number("gamma", 0.0, 1.0)
        self._number("updates_per_transition", 0.0, 1e4)
        self._integer("n_steps", 1, 1000)
        self._integer("actor_delay", 0)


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


@dataclass(frozen=True)
class RunConfig(Checked):
    """A training run's own fields (the recipe config's top level, where each is documented with its default:
    recipes/conf/gdrs.yaml); checked here with the ranges, the other sections by their own configs."""

    seed: int
    env_seed: int | None
    population: int
    device: str
    threads: int | None
    flush_denormals: bool
    mish: str
    episodes: int
    num_envs: int
    resume: str | None
    exp_name: str | None
    init: str | None

    def __post_init__(self) -> None:
        self._integer("population", 1, MAX_POPULATION)
        self._integer("seed", 0, MAX_SEED - (self.population - 1))
        if self.env_seed is not None:
            self._integer("env_seed", 0, MAX_SEED - (self.population - 1))
        if not (self.device in ("cpu", "cuda") or (isinstance(self.device, str) and self.device.startswith("cuda:"))):
            self._fail("device", "must be 'cpu', 'cuda' or 'cuda:N'")
        if self.threads is not None:
            self._integer("threads", 1, MAX_THREADS)
        self._boolean("flush_denormals")
        self._choice("mish", MISH_IMPLEMENTATIONS)
        self._integer("episodes", 1)
        self._integer("num_envs", 1)
        for name in ("resume", "exp_name", "init"):
            if getattr(self, name) is not None and not isinstance(getattr(self, name), str):
                self._fail(name, "must be null or a string")
        if self.exp_name is not None:
            check_path_name("exp_name", self.exp_name)

    @classmethod
    def from_config(cls, values: dict[str, Any]) -> RunConfig:
        """The run's own fields of a whole recipe config (its sections and Hydra's keys left aside)."""
        return cls(**{f.name: values.get(f.name) for f in fields(cls)})


# the run's sections with one typed config each (Hydra groups with a ``default`` node), beside actor and loss
SECTION_CONFIGS = {"optim": OptimConfig, "replay": ReplayConfig, "collector": CollectorConfig, "eval": EvalConfig,
                   "checkpoint": CheckpointConfig, "logger": LoggerConfig}
ACTOR_CONFIGS = {"diffusion": DiffusionActorConfig, "mlp": MlpActorConfig}
LOSS_CONFIGS = {"sac": SacLossConfig, "dqn": DqnLossConfig, "ppo": PpoLossConfig}
ActorConfig = DiffusionActorConfig | MlpActorConfig
LossConfig = SacLossConfig | DqnLossConfig | PpoLossConfig


def actor_config(values: dict[str, Any]) -> ActorConfig:
    """The actor config a node's ``name`` selects, validated."""
    name = values.get("name")
    if name not in ACTOR_CONFIGS:
        raise ValueError(f"actor.name={name!r} is invalid: must be one of {tuple(ACTOR_CONFIGS)}")
    return ACTOR_CONFIGS[name].from_dict(values)


def loss_config(values: dict[str, Any]) -> LossConfig:
    """The loss config a node's ``name`` selects, validated."""
    name = values.get("name")
    if name not in LOSS_CONFIGS:
        raise ValueError(f"loss.name={name!r} is invalid: must be one of {tuple(LOSS_CONFIGS)}")
    return LOSS_CONFIGS[name].from_dict(values)
