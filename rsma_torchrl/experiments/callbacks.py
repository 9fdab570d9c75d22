"""A Hydra callback that aggregates a figure's multirun into its table and PNG once every job is done."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig, OmegaConf

from rsma_torchrl.analysis.row_tables import RowTables
from rsma_torchrl.analysis.study import write_part
from rsma_torchrl.experiments.aggregate import aggregate
from rsma_torchrl.experiments.generalisation import write_generalisation
from rsma_torchrl.experiments.regime_map import write_regime_map


def conf_dir(config: DictConfig) -> Path:
    """The directory of the app's own configs (recipes/conf/): its ``main`` config source."""
    source = next(s for s in config.hydra.runtime.config_sources if s.provider == "main")
    return Path(source.path.removeprefix("file://"))


class AggregateFigure(Callback):
    """On multirun end, run ``aggregate`` over the sweep directory into ``out_dir``.

    Hydra caches ``${now:...}`` in the multirun's config, so the sweep directory read here is the one
    the launcher gave the jobs.
    """

    def __init__(self, out_dir: str) -> None:
        self.out_dir = out_dir

    def on_multirun_end(self, config: DictConfig, **kwargs: Any) -> None:
        figure = OmegaConf.to_container(config.figure, resolve=True)
        if figure["kind"] == "optimality":  # the learning study: the part's tables over every row it holds
            paths = write_part(Path(config.hydra.sweep.dir), RowTables.read(conf_dir(config) / "row"), config.episodes,
                               config.population, figure["pairs"], figure["references"])
        elif figure["kind"] == "generalisation":  # held-out layouts: the part's methods beside their per-layout runs
            paths = write_generalisation(Path(config.hydra.sweep.dir), Path(config.learning_dir), figure["per_layout"],
                                         figure["title"])
        elif figure["kind"] == "regime":  # the regime map: every axis's multirun beside this one, in one table
            paths = write_regime_map(Path(config.hydra.sweep.dir).parent, self.out_dir, figure["params"])
        else:
            paths = aggregate(str(config.hydra.sweep.dir), self.out_dir, figure)
        print(f"[{figure['name']}] " + ", ".join(f"{k}: {v}" for k, v in paths.items()))
