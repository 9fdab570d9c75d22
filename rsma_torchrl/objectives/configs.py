"""The typed configs of the agent: the actor, the losses (critics and temperature) and the optimisation.

Each is a frozen dataclass validated once, in ``__post_init__``, with an error naming the field and its range,
and holds the one default of each of its fields. ``trainers.hydra_config.register_configs`` stores a node of each
in Hydra's ConfigStore (groups ``actor``, ``loss`` and ``optim``); the nodes leave the types to ``__post_init__``,
which checks them with the ranges. The run's own sections are the trainers' (``trainers.training_config``).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rsma_torchrl.checked import MAX_SEED, Checked
from rsma_torchrl.modules.diffusion import BETA_MAX, BETA_MIN, DENOISING_STEPS
from rsma_torchrl.modules.pairwise import CRITIC_PAIRS

MAX_DENOISING_STEPS = 1000
LOSS_NOISE = ("fixed", "fresh")
CRITIC_COMBINE = ("min", "mean")  # how SAC's critics combine in the targets and the actor's loss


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
class SetActorConfig(Checked):
    """A permutation-equivariant actor over the GTs (``modules.set_actor``): one shared network per GT, mean
    pooled, so one set of weights acts at any K; with loss=sac, loss=ppo and the imitation recipe."""

    SECTION = "actor"
    name: str = "set"
    width: int = 128  # the GT embedding's and every head's hidden width
    logit_bound: float | None = None  # c > 0: logits c tanh(x / c); None: unbounded

    def __post_init__(self) -> None:
        self._choice("name", ("set",))
        self._integer("width", 1, 65536)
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
    prior_weight: float = 0.0  # beta of beta * KL(pi || pi_init) in the actor's loss: holds a warm-started actor
    #                            (init=) near the policy it started from while its critics learn; 0: no such term

    def __post_init__(self) -> None:
        self._choice("name", ("sac",))
        self._number("prior_weight", 0.0, 1e6)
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


ACTOR_CONFIGS = {"diffusion": DiffusionActorConfig, "mlp": MlpActorConfig, "set": SetActorConfig}
LOSS_CONFIGS = {"sac": SacLossConfig, "dqn": DqnLossConfig, "ppo": PpoLossConfig}
ActorConfig = DiffusionActorConfig | MlpActorConfig | SetActorConfig
# the actors each loss can train; DQN has no actor (its Q-network is an MLP) and leaves the actor section unread
LOSS_ACTORS = {"sac": ("diffusion", "mlp", "set"), "ppo": ("mlp", "set"), "dqn": ("diffusion", "mlp")}
LossConfig = SacLossConfig | DqnLossConfig | PpoLossConfig


def actor_config(values: dict[str, Any]) -> ActorConfig:
    """The actor config a node's ``name`` selects, validated."""
    name = values.get("name")
    if name not in ACTOR_CONFIGS:
        raise ValueError(f"actor.name={name!r} is invalid: must be one of {tuple(ACTOR_CONFIGS)}")
    return ACTOR_CONFIGS[name].from_dict(values)


def check_loss_actor(loss: str, actor: str) -> None:
    """Refuse, naming actor, an actor that ``loss`` cannot train (``LOSS_ACTORS``)."""
    if actor not in LOSS_ACTORS[loss]:
        hint = {"ppo": ": PPORS's policy is an MLP (python recipes/ppo.py, or actor=mlp)",
                "dqn": ": DQNRS's Q-network is an MLP over the flat observation"}[loss]
        raise ValueError(f"actor={actor} is invalid: must be one of {LOSS_ACTORS[loss]} with loss={loss}{hint}")


def loss_config(values: dict[str, Any]) -> LossConfig:
    """The loss config a node's ``name`` selects, validated."""
    name = values.get("name")
    if name not in LOSS_CONFIGS:
        raise ValueError(f"loss.name={name!r} is invalid: must be one of {tuple(LOSS_CONFIGS)}")
    return LOSS_CONFIGS[name].from_dict(values)
