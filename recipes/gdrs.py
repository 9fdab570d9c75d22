"""Train GDRS (discrete SAC with the diffusion actor) on the RSMA UAV-MEC env, or an off-policy baseline.

    python recipes/gdrs.py                                  # GDRS, default scenario, paper schedule
    python recipes/gdrs.py actor=mlp                        # SAC ablation without diffusion
    python recipes/gdrs.py env.decoding=random              # GDRS-Random (also env.access=fdma|noma)
    python recipes/gdrs.py loss=dqn                         # DQNRS (same as recipes/dqn.py)
    python recipes/gdrs.py loss=ppo actor=mlp               # PPORS (the on-policy loop of recipes/ppo.py)

Algorithm 1 of the paper (``rsma_torchrl.trainers.loops``): a torchrl Collector steps the batched env,
transitions go to a LazyTensorStorage replay buffer, and every collected transition is followed by
``optim.updates_per_transition`` gradient steps of the stock loss with soft target updates.
Writes config.yaml (config and commit), curves.csv (always), an offline wandb run, checkpoint.pt, eval.json and
trajectory.json to the run directory.
"""

from __future__ import annotations

import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from rsma_torchrl.trainers.hydra_config import one_line_errors, refuse_moved_keys, refuse_unknown_keys
from rsma_torchrl.trainers.loops import train
from rsma_torchrl.trainers.training_config import TrainingConfig


@hydra.main(config_path="conf", config_name="gdrs", version_base=None)
@one_line_errors
def main(cfg: DictConfig) -> None:
    refuse_unknown_keys()
    train(TrainingConfig.of(cfg), Path(HydraConfig.get().runtime.output_dir))


if __name__ == "__main__":
    refuse_moved_keys(sys.argv[1:])
    main()
