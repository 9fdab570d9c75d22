"""The paper's experiments: one Hydra job per (method, parameters, seed), a tidy table per figure,
confidence intervals over seeds, the figures and the claims checked against them."""

from rsma_torchrl.analysis.stats import mean_ci, paired_difference, summarize
from rsma_torchrl.experiments import resolvers  # noqa: F401  (registers ${abspath:...})
from rsma_torchrl.experiments.aggregate import aggregate, collect_curves, collect_runs
from rsma_torchrl.experiments.runner import METHOD_KINDS, run_experiment

__all__ = [
    "METHOD_KINDS",
    "aggregate",
    "collect_curves",
    "collect_runs",
    "mean_ci",
    "paired_difference",
    "run_experiment",
    "summarize",
]
