"""Train DQNRS (TorchRL's DQNLoss, branch-decomposed Q-values, epsilon-greedy) with the off-policy loop.

    python recipes/dqn.py [loss.double_dqn=true] [env.num_gts=5 ...]

The same loop as recipes/gdrs.py, on conf/dqn.yaml (= gdrs.yaml with loss=dqn).
"""

from __future__ import annotations

import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from rsma_torchrl.trainers.hydra_config import one_line_errors, refuse_moved_keys, refuse_unknown_keys
from rsma_torchrl.trainers.loops import train_off_policy
from rsma_torchrl.trainers.training_config import TrainingConfig


@hydra.main(config_path="conf", config_name="dqn", version_base=None)
@one_line_errors
def main(cfg: DictConfig) -> None:
    refuse_unknown_keys()
    train_off_policy(TrainingConfig.of(cfg), Path(HydraConfig.get().runtime.output_dir))


if __name__ == "__main__":
    refuse_moved_keys(sys.argv[1:])
    main()
