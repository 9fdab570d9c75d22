"""Which exact solver a scenario admits: whether the DP has an optimum (``solvable``), the decoding orders the
solvers solve under, and which allocation search is exact for it (the frontier search, the enumeration, or neither:
coordinate ascent). The one place these decisions are made."""

from __future__ import annotations

import math

from rsma_torchrl.envs.action_space import ActionBranches
from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.solvers.choices import total_power_options

EXHAUSTIVE_LIMIT = 100_000  # choices x SIC orders a position's enumeration may score
DETERMINISTIC_DECODINGS = ("priority", "gain", "optimal")  # the SIC orders the solvers solve under


def check_deterministic(cfg: ScenarioConfig) -> None:
    """A ValueError naming ``ScenarioConfig.decoding`` unless it is one the solvers solve under."""
    if cfg.decoding not in DETERMINISTIC_DECODINGS:
        raise ValueError(f"ScenarioConfig.decoding={cfg.decoding!r} is invalid for the reference solvers: "
                         f"they need a deterministic order, one of {DETERMINISTIC_DECODINGS}")


def solvable(cfg: ScenarioConfig) -> bool:
    """Whether the DP has an optimum for this scenario: a deterministic decoding order, and under 'optimal' an
    exact search (beyond it the table's coordinate ascent would make optimality a ratio to a guess)."""
    return cfg.decoding in DETERMINISTIC_DECODINGS and (cfg.decoding != "optimal" or exact_search(cfg))


def check_solvable(cfg: ScenarioConfig) -> None:
    """A ValueError naming ``ScenarioConfig.decoding`` unless the scenario is ``solvable``."""
    if not solvable(cfg):
        raise ValueError(f"ScenarioConfig.decoding={cfg.decoding!r} has no DP optimum here: the solver needs a "
                         f"deterministic order, one of {DETERMINISTIC_DECODINGS}, and under 'optimal' at most "
                         f"{EXHAUSTIVE_LIMIT:,} choices x SIC orders per position (num_gts <= 2 for rsma)")


def reducible(cfg: ScenarioConfig) -> bool:
    """Whether each GT's rate depends only on its total power: its sub-messages are decoded back to back (the
    optimal order may interleave them under RSMA)."""
    if cfg.access != "rsma":
        return True
    return cfg.decoding == "gain" or (cfg.decoding == "priority" and len(set(cfg.split_ratios)) == 1)


def orders_searched(cfg: ScenarioConfig) -> int:
    """How many SIC orders each choice is scored at: M! under decoding='optimal' (NOMA: K!, FDMA: none), else 1."""
    if cfg.decoding != "optimal" or cfg.access == "fdma":
        return 1
    return math.factorial(cfg.num_gts if reducible(cfg) else cfg.num_messages)


def exact_search(cfg: ScenarioConfig, reduce: bool = True) -> bool:
    """Whether ``allocation_table`` enumerates (exact) rather than ascends by coordinates: the reduced choices
    always, except where every choice is scored at several orders (decoding='optimal'), where choices times orders
    must stay within EXHAUSTIVE_LIMIT."""
    reduced = reduce and reducible(cfg)
    if reduced and orders_searched(cfg) == 1:
        return True
    options = len(total_power_options(cfg)[0]) if reduced else 1 + len(ActionBranches.from_config(cfg).power_fractions)
    return options ** cfg.num_gts * orders_searched(cfg) <= EXHAUSTIVE_LIMIT


def frontier_applies(cfg: ScenarioConfig) -> bool:
    """Whether ``frontier_search`` is exact: reducible choices under one order per position (or FDMA's none)."""
    return reducible(cfg) and (cfg.access == "fdma" or cfg.decoding != "optimal")
