"""A CSV logger always, and wandb (offline by default) beside it, behind one log_scalar."""

from __future__ import annotations

import os
from pathlib import Path

from torchrl.record.loggers import CSVLogger, Logger, WandbLogger

LOGGER_MODES = ("offline", "online", "disabled")


class RunLogger:
    """Fans every scalar out to torchrl's CSVLogger and, unless mode='disabled', its WandbLogger.

    torchrl has no logger that writes to several backends at once, hence this small fan-out.
    """

    def __init__(self, run_dir: str | Path, exp_name: str, mode: str = "offline", project: str = "rsma-torchrl",
                 config: dict | None = None) -> None:
        if mode not in LOGGER_MODES:
            raise ValueError(f"logger.mode={mode!r} is invalid: must be one of {LOGGER_MODES}")
        run_dir = Path(run_dir)
        self.csv = CSVLogger(exp_name, log_dir=str(run_dir))
        self.loggers: list[Logger] = [self.csv]
        if mode != "disabled":
            os.environ.setdefault("WANDB_SILENT", "true")
            wandb = WandbLogger(exp_name, offline=mode == "offline", save_dir=str(run_dir), project=project)
            if config is not None:
                wandb.log_hparams(config)
            self.loggers.append(wandb)

    def log(self, values: dict[str, float], step: int) -> None:
        for name, value in values.items():
            for logger in self.loggers:
                logger.log_scalar(name, float(value), step=step)

    def close(self) -> None:
        for logger in self.loggers:
            if isinstance(logger, WandbLogger):
                logger.experiment.finish()
