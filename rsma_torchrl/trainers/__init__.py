"""What the recipes share: builders from a Hydra config, episode tracking, evaluation, checkpoints, loggers.

Importing the package registers the env group's structured config in Hydra's ConfigStore (``hydra_config``),
so that every recipe, test and launcher worker composes the same ``env`` node from ScenarioConfig.
"""

from rsma_torchrl.trainers.hydra_config import register_configs

register_configs()
