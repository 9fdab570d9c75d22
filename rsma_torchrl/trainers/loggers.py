"""The run's curves.csv always, and wandb (offline by default) beside it, behind one ``log``."""

from __future__ import annotations

import os
from pathlib import Path

from torchrl.record.loggers import WandbLogger

from rsma_torchrl.trainers.curves import CurvesFile
from rsma_torchrl.trainers.sections import LOGGER_MODES


class RunLogger:
    """Fans every scalar out to the run directory's ``CurvesFile`` and, unless mode='disabled', torchrl's
    WandbLogger. ``resumed``: keep the rows the directory's curves.csv already holds."""

    def __init__(self, run_dir: str | Path, exp_name: str, mode: str = "offline", project: str = "rsma-torchrl",
                 config: dict | None = None, resumed: bool = False) -> None:
        if mode not in LOGGER_MODES:
            raise ValueError(f"logger.mode={mode!r} is invalid: must be one of {LOGGER_MODES}")
        self.curves = CurvesFile(run_dir, keep_existing=resumed)
        self.wandb = None
        if mode != "disabled":
            os.environ.setdefault("WANDB_SILENT", "true")
            self.wandb = WandbLogger(exp_name, offline=mode == "offline", save_dir=str(run_dir), project=project)
            if config is not None:
                self.wandb.log_hparams(config)

    def log(self, values: dict[str, float], step: int) -> None:
        self.curves.log(values, step)
        if self.wandb is not None:
            for name, value in values.items():
                self.wandb.log_scalar(name, float(value), step=step)

    def flush(self) -> None:
        self.curves.flush()

    def close(self) -> None:
        self.curves.flush()
        if self.wandb is not None:
            self.wandb.experiment.finish()
