"""Run one of the paper's figures (docs/system_model.md section 8) as a Hydra multirun, then aggregate it.

    python recipes/experiments.py figure=fig6_power profile=quick                 # local, one job at a time
    python recipes/experiments.py figure=fig6_power profile=quick hydra/launcher=joblib   # local, parallel
    python recipes/experiments.py figure=fig6_power profile=paper hydra/launcher=ray \\
        hydra.launcher.ray.init.address=HEAD:6379                                  # a Ray cluster
    python recipes/experiments.py figure=fig6_power profile=paper hydra/launcher=submitit_slurm  # Slurm

``figure`` (recipes/conf/figure/) names the plot, ``profile`` (recipes/conf/profile/) the scale and
seeds, and recipes/conf/grid/<figure>_<profile>.yaml the sweep (methods x parameters x seeds). Every
job writes to runs/experiments/<figure>/<profile>/<date>/<job>/; when all are done the AggregateFigure
callback writes results/<profile>/<figure>.{csv,png} (recipes/aggregate.py redoes it from the runs).
"""

from __future__ import annotations

import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from rsma_torchrl.experiments import run_experiment
from rsma_torchrl.trainers.hydra_config import one_line_errors, refuse_moved_keys, refuse_unknown_keys


@hydra.main(config_path="conf", config_name="experiments", version_base=None)
@one_line_errors
def main(cfg: DictConfig) -> None:
    refuse_unknown_keys()
    run_experiment(cfg, Path(HydraConfig.get().runtime.output_dir))


if __name__ == "__main__":
    refuse_moved_keys(sys.argv[1:])
    main()
