"""The env config group's ``default`` node, generated from ScenarioConfig and registered in Hydra's ConfigStore.

ScenarioConfig is the one source of truth: every field, type and default reaches the recipes' ``env`` group
from the dataclass itself, so a new field is overridable (``env.<field>=...``) the moment it exists, and
OmegaConf checks the type of every override. The node is a mirror dataclass because OmegaConf cannot type
``gt_positions`` (a tuple of pairs): that one field is typed ``list[Any] | None`` here, and ScenarioConfig
checks it on construction as it checks every other field.
"""

from __future__ import annotations

import typing
from dataclasses import field, fields, make_dataclass
from typing import Any

from hydra.core.config_store import ConfigStore

from rsma_torchrl.envs.config import ScenarioConfig

ENV_GROUP, ENV_NODE = "env", "default"
_UNTYPED = {"gt_positions": list[Any] | None}


def scenario_node(config_class: type = ScenarioConfig) -> type:
    """A dataclass with ``config_class``'s fields, types and defaults, in types OmegaConf can check."""
    hints = typing.get_type_hints(config_class)
    return make_dataclass("ScenarioNode", [
        (f.name, _UNTYPED.get(f.name, hints[f.name]), field(default=f.default)) for f in fields(config_class)
    ])


def register_configs() -> None:
    """Store the env group's ``default`` node (idempotent)."""
    ConfigStore.instance().store(group=ENV_GROUP, name=ENV_NODE, node=scenario_node())
