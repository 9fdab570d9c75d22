"""The named benchmark suite: scenario families with fixed held-out layouts and a committed answer key (each
layout's exact DP optimum), and the one call that scores a policy on a family in % of each optimum.

    from rsma_torchrl.benchmark import family, score
    rows = score(my_policy, "scarce_crowded")      # one row per held-out layout: return, optimum, optimality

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

import torch
from tensordict.nn import TensorDictModuleBase

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.physics.slot import GroundTerminals
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.solvers.optimum import OPTIMUM_VERSION, dp_optimum, solving
from rsma_torchrl.trainers.evaluation import evaluate

ANSWER_KEYS_DIR = Path(__file__).resolve().parent / "benchmark_keys"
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
        """SHA-256 of what the family's answers depend on: every scenario field and the layout seeds."""
        definition = {"scenario": dataclasses.asdict(self.scenario), "layout_seeds": list(self.layout_seeds)}
        return hashlib.sha256(json.dumps(definition, sort_keys=True, default=list).encode()).hexdigest()

    def env(self, seed: int) -> RsmaMecEnv:
        """One copy of the scenario on the held-out layout of ``seed``."""
        if seed not in self.layout_seeds:
            raise ValueError(f"seed={seed!r} is invalid for family {self.name!r}: its layouts are {self.layout_seeds}")
        return RsmaMecEnv(self.scenario, batch_size=1, seed=seed)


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


def score(policy: Policy, name: str) -> list[dict]:
    """A deterministic episode of ``policy`` on each held-out layout of family ``name``: one row per layout with
    its return, eta, the answer key's optimum and optimality = return / optimum. ``policy`` is a module acting
    on RsmaMecEnv's tensordicts, or a function of the layout's env that builds one (a heuristic, a DP policy)."""
    fam, key = family(name), answer_key(name)
    optima = {layout["seed"]: layout["return"] for layout in key["layouts"]}
    rows = []
    for seed in fam.layout_seeds:
        env = fam.env(seed)
        module = policy if isinstance(policy, TensorDictModuleBase) else policy(env)
        metrics, _ = evaluate(module, env, optima=torch.tensor([optima[seed]], dtype=torch.float64))
        rows.append({"family": name, "layout": seed, "return": metrics["return"], "eta": metrics["eta"],
                     "optimum": optima[seed], "optimality": metrics["optimality"]})
    return rows
