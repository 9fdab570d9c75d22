"""The typed configs of the recipes that learn from or record the optimum: an imitation run's ``imitation``
section (recipes/conf/imitate.yaml) and its run options, and recipes/demonstrations.py's options."""

from __future__ import annotations

from dataclasses import dataclass

from hydra.core.config_store import ConfigStore

from rsma_torchrl.benchmark import FAMILIES
from rsma_torchrl.checked import MAX_SEED, Checked
from rsma_torchrl.envs.config import OBSERVATION_FIELDS, ScenarioConfig
from rsma_torchrl.modules.activations import MISH_IMPLEMENTATIONS
from rsma_torchrl.trainers.hydra_config import checked_node
from rsma_torchrl.trainers.training_config import MAX_THREADS

# Demonstration layouts start here: above every seed a study, benchmark or held-out set uses (0-19, 1000.., 5000..)
FIRST_DEMONSTRATION_SEED = 100_000
FIRST_VALIDATION_SEED = 90_000  # validation layouts: below the demonstrations, above every other seed set
DAGGER_ROLLOUTS = ("alternate", "deterministic", "sampled")
DEMONSTRATION_POLICIES = ("dp", "greedy", "centroid", "hover", "random")  # what a dataset may hold episodes of


@dataclass(frozen=True)
class ImitationConfig(Checked):
    """Behaviour cloning of the DP's optimal episodes on ``layouts`` layouts, then DAgger with the DP as the expert,
    judged on held-out layouts against each one's optimum."""

    SECTION = "imitation"
    layouts: int = 200  # demonstration layouts: the fixed layouts of env seeds first_seed .. first_seed + layouts - 1
    first_seed: int = FIRST_DEMONSTRATION_SEED
    bc_steps: int = 3000  # gradient steps on the optimal episodes alone
    dagger_rounds: int = 4  # rounds of: run the policy on every demonstration layout, label each state it visits
    #                         with the DP's optimal action there, add those states, train dagger_steps more
    dagger_steps: int = 3000  # gradient steps after each round
    dagger_rollout: str = "alternate"  # the policy's episodes in a round: its deterministic action, a sample of its
    #                                    distribution, or alternate (deterministic in rounds 1, 3, ...)
    batch_size: int = 256  # demonstrations per gradient step
    lr: float = 1e-3  # Adam's learning rate
    held_out_seed: int = 0  # the held-out layouts: the fixed layouts of env seeds held_out_seed .. + held_out - 1
    held_out: int = 20
    validation: int = 0  # validation layouts (env seeds validation_seed ..); > 0: the run keeps the stage (cloning
    #                      or a round) with the best mean optimality there, instead of the last one
    validation_seed: int = FIRST_VALIDATION_SEED
    num_gts: tuple[int, ...] = ()  # a mix of K (actor=set, whose weights act at any K): the scenario at each K,
    #                                each with these layouts, held-out and validation seeds; () is env.num_gts alone
    families: tuple[str, ...] = ()  # a mix of the benchmark families' scenarios (actor=set): each family's scenario
    #                                 (at each K of num_gts, or its own K) in place of env's, bar what env observes
    #                                 (env.observe_scenario=true lets the policy tell them apart); () is env alone

    def __post_init__(self) -> None:
        object.__setattr__(self, "num_gts", tuple(self.num_gts))
        if any(not isinstance(k, int) or isinstance(k, bool) or not 1 <= k <= 100 for k in self.num_gts) or \
                len(set(self.num_gts)) != len(self.num_gts):
            self._fail("num_gts", "must be a list of distinct integers in [1, 100] (the scenario's num_gts range), "
                       "or empty for env.num_gts alone")
        object.__setattr__(self, "families", tuple(self.families))
        if any(f not in FAMILIES for f in self.families) or len(set(self.families)) != len(self.families):
            self._fail("families", f"must be a list of distinct benchmark families ({sorted(FAMILIES)}), or empty "
                       "for env alone")
        self._integer("layouts", 1, 100_000)
        self._integer("first_seed", 0, MAX_SEED - self.layouts)
        self._integer("bc_steps", 0)
        self._integer("dagger_rounds", 0, 1000)
        self._integer("dagger_steps", 0)
        self._choice("dagger_rollout", DAGGER_ROLLOUTS)
        self._integer("batch_size", 1)
        self._number("lr", 0.0, 1.0, low_open=True)
        self._integer("held_out", 1, 10_000)
        self._integer("held_out_seed", 0, MAX_SEED - self.held_out)
        self._integer("validation", 0, 10_000)
        self._integer("validation_seed", 0, MAX_SEED - self.validation)
        shared = sorted(set(self.demonstration_seeds) & set(self.held_out_seeds))
        if shared:
            self._fail("first_seed", f"its layouts {self.first_seed}..{self.first_seed + self.layouts - 1} share "
                       f"seeds {shared[:5]} with the held-out layouts (held_out_seed={self.held_out_seed}, "
                       f"held_out={self.held_out}): they must be disjoint")
        shared = sorted(set(self.validation_seeds) & (set(self.demonstration_seeds) | set(self.held_out_seeds)))
        if shared:
            last = self.validation_seed + self.validation - 1
            self._fail("validation_seed", f"its layouts {self.validation_seed}..{last} share seeds {shared[:5]} with "
                       "the demonstration or held-out layouts: they must be disjoint")

    @property
    def demonstration_seeds(self) -> range:
        return range(self.first_seed, self.first_seed + self.layouts)

    @property
    def held_out_seeds(self) -> range:
        return range(self.held_out_seed, self.held_out_seed + self.held_out)

    @property
    def validation_seeds(self) -> range:
        return range(self.validation_seed, self.validation_seed + self.validation)

    def scenarios(self, env: ScenarioConfig) -> dict[str, ScenarioConfig]:
        """The run's parts by label: ``env`` (or each of ``families``' scenarios, observing what env observes) at
        each K of ``num_gts`` (or its own K); the label ``k<K>``, or ``<family>_k<K>`` in a mix of families."""
        bases = {name: FAMILIES[name].scenario.replace(**{f: getattr(env, f) for f in OBSERVATION_FIELDS})
                 for name in self.families} or {"": env}
        return {f"{name}_k{k}" if name else f"k{k}": base.replace(num_gts=k)
                for name, base in bases.items() for k in (self.num_gts or (base.num_gts,))}

    def deterministic_round(self, round_index: int) -> bool:
        """Whether DAgger round ``round_index`` (0-based) runs the policy's deterministic action."""
        return self.dagger_rollout == "deterministic" or (self.dagger_rollout == "alternate" and round_index % 2 == 0)


@dataclass(frozen=True)
class ImitationRunOptions(Checked):
    """recipes/imitate.py's options beside its sections: the seed (initial weights, minibatches, sampled rounds),
    the actor's Mish, torch's CPU threads (None: torch's default), and where the layouts' allocation tables are
    solved first: ``processes`` worker processes, or the Ray cluster at ``ray_address`` (none: as they are met)."""

    seed: int = 0
    mish: str = "fast"
    threads: int | None = 1
    processes: int = 1
    ray_address: str | None = None

    def __post_init__(self) -> None:
        self._integer("seed", 0, MAX_SEED)
        self._choice("mish", MISH_IMPLEMENTATIONS)
        if self.threads is not None:
            self._integer("threads", 1, MAX_THREADS)
        self._integer("processes", 1, 1024)
        self._optional_string("ray_address")


@dataclass(frozen=True)
class DemonstrationsConfig(Checked):
    """recipes/demonstrations.py's options: the benchmark family whose scenario it records (None: the recipe's env),
    the Minari dataset id (``namespace/name-v<version>``, checked before any solve; None: the family's,
    ``rsma-torchrl/<family>-optimal-v0``), the fixed layouts of env seeds first_seed .. first_seed + layouts - 1,
    the policies recorded on each, the random policy's seed and torch's CPU threads."""

    family: str | None = None
    dataset_id: str | None = None
    layouts: int = 100
    first_seed: int = FIRST_DEMONSTRATION_SEED
    policies: tuple[str, ...] = ("dp", "centroid", "random")
    seed: int = 0
    threads: int | None = 1

    def __post_init__(self) -> None:
        from minari.dataset.minari_dataset import DATASET_ID_RE  # minari's own rule (the minari extra)

        if self.family is not None and self.family not in FAMILIES:
            self._fail("family", f"must be null or one of {sorted(FAMILIES)}")
        if self.dataset_id is None:
            object.__setattr__(self, "dataset_id", f"rsma-torchrl/{self.family or 'default'}-optimal-v0")
        match = DATASET_ID_RE.fullmatch(self.dataset_id) if isinstance(self.dataset_id, str) else None
        if match is None or not match.group("namespace") or match.group("version") is None:
            self._fail("dataset_id", "must be namespace/name-v<version>, as minari names datasets (e.g. "
                       "rsma-torchrl/default-optimal-v0)")
        self._integer("layouts", 1, 100_000)
        self._integer("first_seed", 0, MAX_SEED - self.layouts)
        object.__setattr__(self, "policies", tuple(self.policies))
        if not self.policies or any(p not in DEMONSTRATION_POLICIES for p in self.policies):
            self._fail("policies", f"must be a non-empty list of {DEMONSTRATION_POLICIES}")
        self._integer("seed", 0, MAX_SEED)
        if self.threads is not None:
            self._integer("threads", 1, MAX_THREADS)
        if self.family is not None:
            held_out = sorted(set(self.seeds) & set(FAMILIES[self.family].layout_seeds))
            if held_out:
                self._fail("first_seed", f"its layouts share seeds {held_out[:5]} with family {self.family!r}'s "
                           "held-out layouts: a dataset to learn from must not hold them")

    @property
    def seeds(self) -> range:
        return range(self.first_seed, self.first_seed + self.layouts)


# the imitation recipe's ``imitation`` group, composed like the training recipes' typed sections
ConfigStore.instance().store(group="imitation", name="default", node=checked_node(ImitationConfig))
