"""A training run's whole config, typed: the scenario, the agent (actor, loss, optim), the run's sections and its own
fields, built once from the recipe's Hydra config (``TrainingConfig.of``) and the only config the loops, builders,
run, checkpoints and evaluation read. ``to_dict`` is the plain data a run records (config.yaml, checkpoints)."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

from omegaconf import DictConfig, OmegaConf

from rsma_torchrl.checked import MAX_SEED, Checked, fail
from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.modules.activations import MISH_IMPLEMENTATIONS
from rsma_torchrl.modules.fused_chain import CHAIN_IMPLEMENTATIONS
from rsma_torchrl.objectives.configs import (
    ActorConfig,
    LossConfig,
    OptimConfig,
    actor_config,
    check_loss_actor,
    loss_config,
)
from rsma_torchrl.path_names import check_path_name
from rsma_torchrl.solvers.solvability import DETERMINISTIC_DECODINGS
from rsma_torchrl.trainers.sections import (
    SECTION_CONFIGS,
    CheckpointConfig,
    CollectorConfig,
    EvalConfig,
    LoggerConfig,
    ReplayConfig,
)

MAX_POPULATION = 4096
MAX_THREADS = 1024
TYPED_SECTIONS = ("env", "actor", "loss", *SECTION_CONFIGS)
ALLOCATIONS = ("agent", "exact")  # who picks the offloading and powers: the agent, or the env exactly (allocation=)


@dataclass(frozen=True)
class TrainingConfig(Checked):
    """Every field a training run reads. The run's own fields are documented with their defaults in
    recipes/conf/gdrs.yaml, each section's in its typed config; the fields of different sections that constrain one
    another are checked here, once."""

    env: ScenarioConfig
    actor: ActorConfig
    loss: LossConfig
    optim: OptimConfig
    replay: ReplayConfig
    collector: CollectorConfig
    eval: EvalConfig
    checkpoint: CheckpointConfig
    logger: LoggerConfig
    seed: int
    env_seed: int | None
    population: int
    device: str
    threads: int | None
    flush_denormals: bool
    mish: str
    chain: str
    episodes: int
    num_envs: int
    resume: str | None
    exp_name: str | None
    init: str | None
    allocation: str
    # the recipe's keys that training does not read (an experiments job's method, figure, ...): recorded as given
    extra: dict[str, Any] = field(default_factory=dict)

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
        self._choice("chain", CHAIN_IMPLEMENTATIONS)
        self._integer("episodes", 1)
        self._integer("num_envs", 1)
        for name in ("resume", "exp_name", "init"):
            self._optional_string(name)
        self._choice("allocation", ALLOCATIONS)
        if self.exp_name is not None:
            check_path_name("exp_name", self.exp_name)
        self._check_sections()
        self._check_held_out()

    def _check_sections(self) -> None:
        evaluation, loss = self.eval, self.loss
        check_loss_actor(loss.name, self.actor.name)
        if self.chain == "fused" and not (loss.name == "sac" and self.actor.name == "diffusion"):
            fail("chain", self.chain, "must be 'autograd' unless loss=sac and actor=diffusion: only the diffusion "
                 "actor has a chain to fuse")
        if evaluation.ema_decay and loss.name != "sac":
            fail("eval.ema_decay", evaluation.ema_decay, "must be 0 unless loss=sac (the SAC actor's "
                 "weights are averaged for evaluation)")
        if evaluation.mode_draws > 1 and not (loss.name == "sac" and self.actor.name == "diffusion"):
            fail("eval.mode_draws", evaluation.mode_draws, "must be 1 unless loss=sac and actor=diffusion: "
                 "the mode of the other policies is exact and needs no draws")
        if loss.name == "sac" and loss.prior_weight and self.init is None:
            fail("loss.prior_weight", loss.prior_weight, "must be 0 unless init= names the policy it holds the "
                 "actor near (a policy file of recipes/imitate.py)")
        if evaluation.keep_best and self.env.random_layouts:
            fail("eval.keep_best", evaluation.keep_best, "must be false with env.layout=random: its evaluation is on "
                 "the held-out layouts, which would then pick the policy they judge; keep_best is for a run on one "
                 "layout (fixed or explicit), whose evaluation is the policy's own return")
        if self.allocation == "exact" and self.env.decoding not in DETERMINISTIC_DECODINGS:
            fail("allocation", self.allocation, f"needs a deterministic decoding order to solve the slot's "
                 f"allocation (env.decoding one of {DETERMINISTIC_DECODINGS}), this run's is "
                 f"{self.env.decoding!r}: use allocation=agent")
        if loss.name == "ppo" and self.optim.n_steps != 1:
            fail("optim.n_steps", self.optim.n_steps, "must be 1 with loss=ppo: PPORS's returns are GAE's "
                 "(loss.gae_lambda)")

    def _check_held_out(self) -> None:
        """eval.layouts against env.layout, and with env.layout=random held-out layouts whose seeds the training
        never uses."""
        layouts = self.eval.layouts
        if not self.env.random_layouts:
            if layouts != "drawn":
                fail("eval.layouts", layouts, "must be 'drawn' unless env.layout=random: a run on one "
                     "layout is evaluated on it")
            return
        shared = sorted(set(self.held_out_seeds) & set(self.training_seeds))
        if shared:
            train = self.training_seeds
            fail("env_seed", self.effective_env_seed, f"draws training layouts from seeds {train[0]}.."
                 f"{train[-1]}, which the held-out layouts (eval.layout_seed={self.eval.layout_seed}, "
                 f"eval.layouts={layouts}) use too ({shared[:5]}): give an env_seed whose seeds env_seed .. "
                 "env_seed + population - 1 are not theirs")

    @property
    def effective_env_seed(self) -> int:
        """The seed of the run's env (its layout and tasks, the random decoding order): ``env_seed``, or ``seed``
        when that is null. A second training seed of the same layouts keeps ``env_seed`` and changes ``seed``."""
        return self.seed if self.env_seed is None else self.env_seed

    @property
    def training_seeds(self) -> list[int]:
        """The seeds of the generators the training envs draw their layouts from (one per member)."""
        return list(range(self.effective_env_seed, self.effective_env_seed + self.population))

    @property
    def held_out_seeds(self) -> list[int]:
        """The seeds of env.layout=random's held-out layouts: ``eval.layout_seed`` (drawn), or one per layout
        (fixed)."""
        if self.eval.layouts == "fixed":
            return list(range(self.eval.layout_seed, self.eval.layout_seed + self.eval.episodes))
        return [self.eval.layout_seed]

    def replace(self, **changes: Any) -> TrainingConfig:
        """A copy with some top-level fields changed, validated again."""
        return dataclasses.replace(self, **changes)

    def member(self, index: int) -> TrainingConfig:
        """The config of the single run that member ``index`` of a population is (its seeds, population 1)."""
        if self.population == 1:
            return self
        env_seed = None if self.env_seed is None else self.env_seed + index
        return self.replace(seed=self.seed + index, env_seed=env_seed, population=1, resume=None)

    def to_dict(self) -> dict[str, Any]:
        """The plain data a run records: every field, sections as mappings (tuples as lists), the extra keys."""
        record = {}
        for item in dataclasses.fields(self):
            if item.name != "extra":
                value = getattr(self, item.name)
                record[item.name] = _plain(dataclasses.asdict(value)) if dataclasses.is_dataclass(value) else value
        return {**record, **self.extra}

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> TrainingConfig:
        """Build from a recipe's resolved config as plain data (a recorded one, read through
        ``migration.upgrade_config``): each section by its typed config, other keys kept as ``extra``."""
        run_fields = {f.name for f in dataclasses.fields(cls)} - {"extra", *TYPED_SECTIONS}
        missing = sorted(key for key in (*TYPED_SECTIONS, *run_fields) if key not in values)
        if missing:
            raise ValueError(f"{missing[0]} is invalid: absent from the run's config, which must hold every "
                             f"section {list(TYPED_SECTIONS)} and run field {sorted(run_fields)}")
        sections = {"env": ScenarioConfig.from_dict(values["env"]),
                    "actor": actor_config(values["actor"]), "loss": loss_config(values["loss"]),
                    **{name: kind.from_dict(values[name]) for name, kind in SECTION_CONFIGS.items()}}
        extra = {key: value for key, value in values.items() if key not in run_fields and key not in TYPED_SECTIONS}
        return cls(**sections, **{key: values[key] for key in run_fields}, extra=extra)

    @classmethod
    def of(cls, config: TrainingConfig | DictConfig | dict[str, Any]) -> TrainingConfig:
        """The typed config of a recipe's Hydra config or its plain data (a TrainingConfig is returned as it is):
        the package's entry points take any of the three."""
        if isinstance(config, TrainingConfig):
            return config
        if isinstance(config, DictConfig):
            config = OmegaConf.to_container(config, resolve=True)
        return cls.from_dict(config)


def _plain(value: Any) -> Any:
    """A dataclass's ``asdict`` as YAML-plain data: tuples as lists, at every depth."""
    if isinstance(value, dict):
        return {key: _plain(item) for key, item in value.items()}
    if isinstance(value, (tuple, list)):
        return [_plain(item) for item in value]
    return value
