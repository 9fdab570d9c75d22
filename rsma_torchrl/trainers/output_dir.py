"""A Hydra callback that checks a recipe's output directory before Hydra creates it and configures its log file,
so that a directory that is a file, or one that cannot be written, is refused naming the option."""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

from hydra.core.hydra_config import HydraConfig
from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf

from rsma_torchrl.paths import blocking_file


def check_output_dir(path: str, key: str) -> None:
    """Create ``path`` (as Hydra would) and write a probe file in it; any failure is a SystemExit naming ``key``."""
    directory = Path(path)
    blocked = blocking_file(directory)
    if blocked is not None:
        raise SystemExit(f"error: {key}={path!r} is invalid: {str(blocked)!r} is a file, not a directory; choose "
                         f"another {key}")
    try:
        directory.mkdir(parents=True, exist_ok=True)
        probe = directory / f".write-check.{os.getpid()}"
        probe.touch()
        probe.unlink()
    except OSError as err:
        raise SystemExit(f"error: {key}={path!r} is invalid: the directory cannot be written ({err.strerror or err}); "
                         f"choose another {key}") from None


class OutputDirCheck(Callback):
    """``check_output_dir`` of ``hydra.run.dir`` on a run's start, of ``hydra.sweep.dir`` on a multirun's."""

    def on_run_start(self, config: DictConfig, **kwargs: Any) -> None:
        self._check(config, "hydra.run.dir")

    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        self._check(config, "hydra.sweep.dir")

    @staticmethod
    def _check(config: DictConfig, key: str) -> None:
        HydraConfig.instance().set_config(config)  # ${hydra:...} in the path resolves as in Hydra's run_job
        check_output_dir(str(OmegaConf.select(config, key)), key)
