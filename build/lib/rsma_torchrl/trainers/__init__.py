"""What the recipes share: builders from a Hydra config, episode tracking, evaluation, checkpoints, loggers."""
