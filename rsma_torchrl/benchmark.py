"""The named benchmark suite: scenario families with fixed held-out layouts and a committed answer key (each
layout's exact DP optimum), and the calls that score a policy on a family in % of each optimum.

    from rsma_torchrl.benchmark import family, score, score_gym
    rows = score(my_policy, "scarce_crowded")      # one row per held-out layout: return, optimum, optimality
    rows = score_gym(lambda obs: model.predict(obs, deterministic=True)[0], "scarce")   # any stack's agent

Importing this module registers a gymnasium id per family, ``RsmaMec-<family>-v0`` (single and vector entry
points, as ``RsmaMec-v0``): the family's scenario with a new layout every episode and each GT's task observed,
which refuses the seeds of the family's held-out layouts, so no training sees them. ``score_gym`` judges on the
same observation.

A family's name never changes meaning: its definition (scenario and layout seeds) is fingerprinted, and the
answer key in ``benchmark_keys/<name>.json`` records the fingerprint it was solved for, with the commit and the
heuristics' scores; ``tests/test_benchmark.py`` fails when the two differ. A changed family is a new name.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Callable
from pathlib import Path

import gymnasium
import numpy as np
import torch
from tensordict.nn import TensorDictModuleBase

from rsma_torchrl.envs.config import OBSERVATION_FIELDS, ScenarioConfig
from rsma_torchrl.envs.gym_env import RsmaMecGymEnv
from rsma_torchrl.envs.gym_vector_env import RsmaMecVectorEnv
from rsma_torchrl.envs.observation import SCENARIO_FEATURES
from rsma_torchrl.envs.physics.slot import GroundTerminals
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.experiments.aggregate import write_csv
from rsma_torchrl.objectives.configs import SetActorConfig
from rsma_torchrl.objectives.policy_file import acting_policy, is_policy_file, read_policy
from rsma_torchrl.path_names import check_path_name
from rsma_torchrl.solvers.optimum import OPTIMUM_VERSION, dp_optimum, solving
from rsma_torchrl.solvers.policies import ExactAllocationPolicy
from rsma_torchrl.solvers.references import REFERENCE_POLICIES, reference_policy
from rsma_torchrl.trainers.builders import make_agent
from rsma_torchrl.trainers.checkpoint import read_checkpoint
from rsma_torchrl.trainers.evaluation import evaluate
from rsma_torchrl.trainers.provenance import REPOSITORY, clean_commit
from rsma_torchrl.trainers.training_config import TrainingConfig

ANSWER_KEYS_DIR = Path(__file__).resolve().parent / "benchmark_keys"
SCORES_DIR = REPOSITORY / "results" / "benchmark" / "scores"  # <family>/<method>.csv: saved leaderboard entries
SCORE_KINDS = ("one policy (cloned)", "one policy (RL)", "training-free")  # how a scored policy was made
HELD_OUT_SEEDS = tuple(range(5000, 5010))  # no committed training run or study layout uses them (tested)
Policy = TensorDictModuleBase | Callable[[RsmaMecEnv], TensorDictModuleBase]


@dataclasses.dataclass(frozen=True)
class Family:
    """A named scenario and its held-out layouts: the layout='fixed' layout of each env seed in ``layout_seeds``."""

    name: str
    description: str
    scenario: ScenarioConfig
    layout_seeds: tuple[int, ...] = HELD_OUT_SEEDS

    def fingerprint(self) -> str:
        """SHA-256 of what the family's answers depend on: every scenario field but what an agent observes
        (``OBSERVATION_FIELDS``), and the layout seeds."""
        scenario = {k: v for k, v in dataclasses.asdict(self.scenario).items() if k not in OBSERVATION_FIELDS}
        definition = {"scenario": scenario, "layout_seeds": list(self.layout_seeds)}
        return hashlib.sha256(json.dumps(definition, sort_keys=True, default=list).encode()).hexdigest()

    def env(self, seed: int, observe_tasks: bool = False, observe_scenario: bool = False) -> RsmaMecEnv:
        """One copy of the scenario on the held-out layout of ``seed`` (observing each GT's task with
        ``observe_tasks``, the scenario's parameters with ``observe_scenario``: no optimum depends on them)."""
        if seed not in self.layout_seeds:
            raise ValueError(f"seed={seed!r} is invalid for family {self.name!r}: its layouts are {self.layout_seeds}")
        return RsmaMecEnv(self.scenario.replace(observe_tasks=observe_tasks, observe_scenario=observe_scenario),
                          batch_size=1, seed=seed)


_SCARCE = {"bandwidth_hz": 1e5, "f_uav": 100.0}
FAMILIES = {f.name: f for f in (
    Family("default", "the paper's default scenario (K = 3, B = 1 MHz, f_u = 300 kcycles/s)", ScenarioConfig()),
    Family("scarce", "scarce bandwidth and a slow UAV server: B = 0.1 MHz, f_u = 100 kcycles/s, K = 3",
           ScenarioConfig(**_SCARCE)),
    Family("crowded", "five ground terminals (K = 5) in the default scenario", ScenarioConfig(num_gts=5)),
    Family("scarce_crowded", "B = 0.1 MHz, f_u = 100 kcycles/s and K = 5 together",
           ScenarioConfig(num_gts=5, **_SCARCE)),
    Family("strict_rate", "a strict minimum rate r_min = 1.0 (constraint C10) in the default scenario",
           ScenarioConfig(r_min=1.0)),
    Family("crowded10", "ten ground terminals (K = 10) in the default scenario", ScenarioConfig(num_gts=10)),
    Family("scarce_crowded10", "B = 0.1 MHz, f_u = 100 kcycles/s and K = 10 together",
           ScenarioConfig(num_gts=10, **_SCARCE)),
    Family("crowded20", "twenty ground terminals (K = 20) in the default scenario", ScenarioConfig(num_gts=20)),
)}


def family(name: str) -> Family:
    """The family ``name`` (one of FAMILIES)."""
    if name not in FAMILIES:
        raise ValueError(f"family={name!r} is invalid: must be one of {sorted(FAMILIES)}")
    return FAMILIES[name]


def answer_key(name: str) -> dict:
    """The committed answer key of family ``name``, refused if it was solved for another definition of it."""
    path = ANSWER_KEYS_DIR / f"{name}.json"
    if not path.is_file():
        raise FileNotFoundError(f"family {name!r} has no answer key at {str(path)!r}: python recipes/benchmark.py "
                                f"--solve {name}")
    key = json.loads(path.read_text())
    if key.get("fingerprint") != family(name).fingerprint():
        raise ValueError(f"answer key {str(path)!r} was solved for another definition of family {name!r} "
                         "(its fingerprint differs): a family never changes meaning; give a changed one a new name")
    return key


def solve_answer_key(name: str, commit: str | None) -> dict:
    """Each held-out layout's DP optimum (return, eta, solve time) for family ``name``, to commit as its key."""
    fam = family(name)
    layouts = []
    for seed in solving(fam.layout_seeds, f"{name}: DP optima"):
        terminals = GroundTerminals(*(value[0] for value in fam.env(seed).terminals))
        optimum = dp_optimum(fam.scenario, terminals)
        layouts.append({"seed": seed, "return": optimum["return"], "eta": optimum["eta"],
                        "exact": optimum["exact"], "solve_s": optimum.get("solve_s")})
    return {"family": name, "description": fam.description, "fingerprint": fam.fingerprint(),
            "scenario": dataclasses.asdict(fam.scenario), "layout_seeds": list(fam.layout_seeds),
            "optimum_version": OPTIMUM_VERSION, "commit": commit, "layouts": layouts}


def gym_id(name: str) -> str:
    """The gymnasium id of family ``name``'s training env."""
    return f"RsmaMec-{family(name).name}-v0"


def training_scenario(name: str) -> ScenarioConfig:
    """What a learner of family ``name`` trains on: its scenario, a new layout every episode, the tasks observed."""
    return family(name).scenario.replace(layout="random", observe_tasks=True)


def _family_only(name: str, overrides: dict) -> None:
    if overrides:
        raise ValueError(f"{sorted(overrides)} are invalid for {gym_id(name)}: a family's env is its scenario as "
                         "named; make RsmaMec-v0 with those options instead")


def family_gym_env(family_name: str, seed: int = 0, **overrides) -> RsmaMecGymEnv:
    """``RsmaMec-<family>-v0``: one copy of ``training_scenario``, refusing the held-out layouts' seeds."""
    _family_only(family_name, overrides)
    return RsmaMecGymEnv(training_scenario(family_name), seed=seed, held_out_seeds=family(family_name).layout_seeds)


def family_vector_env(family_name: str, num_envs: int = 1, seed: int = 0, **overrides) -> RsmaMecVectorEnv:
    """``RsmaMec-<family>-v0``'s vector entry point: ``num_envs`` copies of ``training_scenario``."""
    _family_only(family_name, overrides)
    return RsmaMecVectorEnv(num_envs, training_scenario(family_name), seed=seed,
                            held_out_seeds=family(family_name).layout_seeds)


for _name in FAMILIES:
    if gym_id(_name) not in gymnasium.registry:
        gymnasium.register(id=gym_id(_name), entry_point="rsma_torchrl.benchmark:family_gym_env",
                           vector_entry_point="rsma_torchrl.benchmark:family_vector_env",
                           kwargs={"family_name": _name})


def score(policy: Policy, name: str, observe_tasks: bool = False, observe_scenario: bool = False) -> list[dict]:
    """A deterministic episode of ``policy`` on each held-out layout of family ``name``: one row per layout with
    its return, eta, the answer key's optimum and optimality = return / optimum. ``policy`` is a module acting
    on RsmaMecEnv's tensordicts, or a function of the layout's env that builds one (a heuristic, a DP policy);
    ``observe_tasks`` and ``observe_scenario`` for a policy that observes each GT's task or the scenario."""
    fam, key = family(name), answer_key(name)
    optima = {layout["seed"]: layout["return"] for layout in key["layouts"]}
    rows = []
    for seed in fam.layout_seeds:
        env = fam.env(seed, observe_tasks, observe_scenario)
        module = policy if isinstance(policy, TensorDictModuleBase) else policy(env)
        metrics, _ = evaluate(module, env, optima=torch.tensor([optima[seed]], dtype=torch.float64))
        rows.append({"family": name, "layout": seed, "return": metrics["return"], "eta": metrics["eta"],
                     "optimum": optima[seed], "optimality": metrics["optimality"]})
    return rows


def score_gym(predict: Callable[[np.ndarray], np.ndarray], name: str) -> list[dict]:
    """``score``'s rows for an agent of any stack: ``predict`` maps the gym front's observation (that of
    ``RsmaMec-<family>-v0``: the family's scenario, the tasks observed) to a ``MultiDiscrete`` action, e.g. SB3's
    ``lambda obs: model.predict(obs, deterministic=True)[0]``; one episode on each held-out layout."""
    fam, key = family(name), answer_key(name)
    optima = {layout["seed"]: layout["return"] for layout in key["layouts"]}
    scenario = fam.scenario.replace(observe_tasks=True)
    rows = []
    for seed in fam.layout_seeds:
        env = RsmaMecGymEnv(scenario, seed=seed)
        judged = fam.env(seed).terminals
        if not all(torch.equal(mine, theirs[0]) for mine, theirs in zip(env.terminals, judged)):
            raise RuntimeError(f"the gym front's layout of seed {seed} is not family {name!r}'s: the fronts disagree")
        obs, _ = env.reset()
        total = processed = energy = 0.0
        for _ in range(scenario.num_slots):
            obs, reward, terminated, truncated, info = env.step(np.asarray(predict(obs)))
            total, energy = total + reward, energy + info["energy"]
            processed += float(info["processed"].sum())
            if terminated or truncated:
                break
        rows.append({"family": name, "layout": seed, "return": total, "eta": processed / energy,
                     "optimum": optima[seed], "optimality": total / optima[seed]})
    return rows


def _check_scenario(name: str, scenario: ScenarioConfig, source: str, any_k: bool = False) -> None:
    """A ValueError naming the fields where ``scenario`` (what ``source`` was trained on) is not family ``name``'s,
    up to the layout and what the policy observes (and ``num_gts``, for a policy that acts at ``any_k``; the
    ``SCENARIO_FEATURES``, for one that observes them)."""
    ignored = {"layout", "gt_positions", "task_cycles", "task_data", *OBSERVATION_FIELDS, *(["num_gts"] * any_k),
               *(SCENARIO_FEATURES if scenario.observe_scenario else ())}
    mine, theirs = dataclasses.asdict(scenario), dataclasses.asdict(family(name).scenario)
    differ = sorted(k for k in mine if k not in ignored and mine[k] != theirs[k])
    if differ:
        raise ValueError(f"{source} is invalid for family {name!r}: it was trained on another scenario "
                         f"({', '.join(f'{k}={mine[k]!r}, the family {theirs[k]!r}' for k in differ)})")


def score_kind(spec: str) -> str:
    """The ``SCORE_KINDS`` entry of ``scored_policy``'s ``spec``: a reference policy is training-free, a policy file
    cloned (recipes/imitate.py writes them), a checkpoint an RL agent's."""
    if spec in REFERENCE_POLICIES:
        return "training-free"
    return "one policy (cloned)" if is_policy_file(spec) else "one policy (RL)"


def scored_policy(spec: str, name: str, exact_allocation: bool = False) -> tuple[Policy, dict[str, bool]]:
    """What ``score`` takes for ``spec`` on family ``name``, and what it observes (``score``'s observe_tasks and
    observe_scenario, as keywords): a reference policy
    by name (``REFERENCE_POLICIES``), an imitation run's policy file or a training checkpoint (its scenario must be
    the family's, up to num_gts for the set actor, which acts at any K); with ``exact_allocation`` its motions with
    each slot's exact allocation. A checkpoint trained with ``allocation=exact`` acts so always, as it was trained."""
    if spec in REFERENCE_POLICIES:
        def build(env: RsmaMecEnv) -> TensorDictModuleBase:
            return reference_policy(spec, env)
        observe = {}
    elif is_policy_file(spec):
        stored = read_policy(spec)
        any_k = isinstance(stored["actor"], SetActorConfig)
        _check_scenario(name, stored["scenario"], f"policy file {spec!r}", any_k)
        def build(env: RsmaMecEnv) -> TensorDictModuleBase:
            return acting_policy(stored, env)
        observe = observed(stored["scenario"])
    else:
        state = read_checkpoint(spec)
        trained = TrainingConfig.of(state["config"])
        _check_scenario(name, trained.env, f"checkpoint {spec!r}")
        exact_allocation = exact_allocation or trained.allocation == "exact"
        def build(env: RsmaMecEnv) -> TensorDictModuleBase:
            agent = make_agent(trained, env)
            agent.load_weights(state["agent_state"])
            return agent.eval_policy
        observe = observed(trained.env)
    if not exact_allocation:
        return build, observe
    return (lambda env: ExactAllocationPolicy(env.config, build(env))), observe


def observed(scenario: ScenarioConfig) -> dict[str, bool]:
    """What a policy trained on ``scenario`` observes: its ``OBSERVATION_FIELDS``."""
    return {name: getattr(scenario, name) for name in OBSERVATION_FIELDS}


def entry_rows(rows: list[dict], name: str, method: str, kind: str, training_min: float, commit: str | None
               ) -> list[dict]:
    """``score``'s or ``score_gym``'s rows on family ``name`` as leaderboard entry ``method``: each with the
    ``kind`` of policy (``SCORE_KINDS``), its difference from centroid-exact (paired by layout), the training cost
    (minutes) and the commit."""
    if kind not in SCORE_KINDS:
        raise ValueError(f"kind={kind!r} is invalid: one of {SCORE_KINDS}")
    baseline = dict(zip(family(name).layout_seeds, answer_key(name)["heuristics"]["centroid-exact"]))
    return [row | {"method": method, "kind": kind,
                   "minus_centroid_exact": row["optimality"] - baseline[row["layout"]] / row["optimum"],
                   "training_min": training_min, "commit": commit} for row in rows]


def save_scores(rows: list[dict], name: str, method: str, kind: str, training_min: float,
                scores_dir: Path = SCORES_DIR) -> Path:
    """``entry_rows`` written as ``<scores_dir>/<name>/<method>.csv``, the leaderboard's saved entry: refused from
    a dirty checkout, since the rows name its commit."""
    table = entry_rows(rows, name, method, kind, training_min, clean_commit("saving a leaderboard entry"))
    path = scores_dir / name / f"{check_path_name('method', method)}.csv"
    path.parent.mkdir(parents=True, exist_ok=True)
    write_csv(table, path)
    return path
