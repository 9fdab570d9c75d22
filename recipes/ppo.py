"""Train PPORS: TorchRL's ClipPPOLoss + GAE with an MLP policy over the factorised action.

    python recipes/ppo.py [loss.epochs=10 loss.steps_per_batch=1000 ...]

On-policy: each collector batch (loss.steps_per_batch env steps per copy) gets loss.epochs
passes, each recomputing the GAE advantages and drawing minibatches without replacement.
Writes the same config.yaml, curves.csv, wandb run, checkpoint.pt and eval.json as recipes/gdrs.py.
"""

from __future__ import annotations

import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from rsma_torchrl.trainers.hydra_config import one_line_errors, refuse_moved_keys, refuse_unknown_keys
from rsma_torchrl.trainers.loops import train_on_policy
from rsma_torchrl.trainers.training_config import TrainingConfig


@hydra.main(config_path="conf", config_name="ppo", version_base=None)
@one_line_errors
def main(cfg: DictConfig) -> None:
    refuse_unknown_keys()
    train_on_policy(TrainingConfig.of(cfg), Path(HydraConfig.get().runtime.output_dir))


if __name__ == "__main__":
    refuse_moved_keys(sys.argv[1:])
    main()
