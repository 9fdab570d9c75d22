"""Every reference policy by name: the one factory the recipes, the experiments and the tests use."""

from __future__ import annotations

from tensordict.nn import TensorDictModuleBase
from torchrl.collectors import RandomPolicy

from rsma_torchrl.envs.physics.slot import GroundTerminals
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.solvers.dynamic_programming import greedy_policy, solve
from rsma_torchrl.solvers.optimum import cached_allocation_table
from rsma_torchrl.solvers.policies import CentroidPolicy, ExactAllocationPolicy, HoverFullPowerPolicy, TablePolicy

REFERENCE_POLICIES = ("random", "hover", "centroid", "centroid-exact", "greedy", "dp")
SOLVED_POLICIES = ("greedy", "dp")


def reference_policy(name: str, env: RsmaMecEnv, discount: float = 1.0) -> TensorDictModuleBase:
    """The reference policy ``name`` on ``env``: uniform random actions, hovering at full power, the centroid
    heuristic, the centroid's motion with each slot's exact allocation (no DP solve), or the one-step greedy /
    exact DP policy of the env's layout (solved here, with ``discount``, on the allocation table of the disk
    cache)."""
    if name not in REFERENCE_POLICIES:
        raise ValueError(f"policy={name!r} is invalid: must be one of {REFERENCE_POLICIES}")
    if name == "random":
        return RandomPolicy(env.action_spec)
    if name == "hover":
        return HoverFullPowerPolicy(env)
    if name == "centroid":
        return CentroidPolicy(env.config)
    if name == "centroid-exact":
        return ExactAllocationPolicy(env.config, CentroidPolicy(env.config))
    if env.config.random_layouts:
        raise ValueError(f"policy={name!r} solves one layout: env.layout must be 'fixed' or 'explicit', not 'random'")
    scen, terminals = env.config, env.terminals
    table = cached_allocation_table(scen, GroundTerminals(*(value[0] for value in terminals)))
    solution = solve(scen, table, discount)
    motions = solution.policy if name == "dp" else greedy_policy(solution.model)
    return TablePolicy(scen, table, solution.model, motions)
