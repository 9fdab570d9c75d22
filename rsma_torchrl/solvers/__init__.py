"""Reference solvers for a fixed layout: exact DP, one-step greedy and the centroid heuristic."""

from rsma_torchrl.solvers.allocation import AllocationTable, allocation_table
from rsma_torchrl.solvers.dynamic_programming import DPSolution, follow, greedy_policy, solve, start_state
from rsma_torchrl.solvers.policies import CentroidPolicy, ExactAllocationPolicy, HoverFullPowerPolicy, TablePolicy
from rsma_torchrl.solvers.references import REFERENCE_POLICIES, reference_policy

__all__ = [
    "AllocationTable",
    "CentroidPolicy",
    "ExactAllocationPolicy",
    "HoverFullPowerPolicy",
    "REFERENCE_POLICIES",
    "DPSolution",
    "TablePolicy",
    "reference_policy",
    "allocation_table",
    "follow",
    "greedy_policy",
    "solve",
    "start_state",
]
