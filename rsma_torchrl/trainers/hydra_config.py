"""The env config group's ``default`` node, generated from ScenarioConfig and registered in Hydra's ConfigStore,
beside the nodes of the run's other typed configs (``objectives.configs``: groups actor and loss;
``trainers.sections``: a ``default`` node for each of SECTION_CONFIGS' sections, ``section_group``); the imitation
recipe's ``imitation`` node registers itself the same way (``imitation.config``).

ScenarioConfig is the one source of truth: every field, type and default reaches the recipes' ``env`` group
from the dataclass itself, so a new field is overridable (``env.<field>=...``) the moment it exists, and
OmegaConf checks the type of every override. The node is a mirror dataclass because OmegaConf cannot type
``gt_positions`` (a tuple of pairs): that one field is typed ``list[Any] | None`` here, and ScenarioConfig
checks it on construction as it checks every other field.
"""

from __future__ import annotations

import difflib
import functools
import os
import sys
import typing
from collections.abc import Callable
from dataclasses import field, fields, make_dataclass
from typing import Any, NoReturn

from hydra import compose
from hydra.core.config_store import ConfigStore
from hydra.core.hydra_config import HydraConfig
from hydra.core.override_parser.overrides_parser import OverridesParser
from omegaconf import DictConfig, OmegaConf

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.objectives.configs import ACTOR_CONFIGS, LOSS_CONFIGS
from rsma_torchrl.trainers.migration import MOVED_FIELDS
from rsma_torchrl.trainers.sections import SECTION_CONFIGS

ENV_GROUP, ENV_NODE = "env", "default"
_UNTYPED = {"gt_positions": list[Any] | None}


def scenario_node(config_class: type = ScenarioConfig) -> type:
    """A dataclass with ``config_class``'s fields, types and defaults, in types OmegaConf can check."""
    hints = typing.get_type_hints(config_class)
    return make_dataclass("ScenarioNode", [
        (f.name, _UNTYPED.get(f.name, hints[f.name]), field(default=f.default)) for f in fields(config_class)
    ])


def checked_node(config_class: type) -> type:
    """A dataclass with ``config_class``'s fields and defaults, untyped: the agent configs check their own types
    and ranges on construction (``objectives.configs``), with errors that name the field."""
    return make_dataclass(f"{config_class.__name__}Node", [
        (f.name, Any, field(default=f.default)) for f in fields(config_class)
    ])


def section_group(section: str) -> str:
    """The group of a section's node: ``optim`` itself, the others ``section/<name>`` (composed at package
    ``<name>``), so that a recipe's own key of that name (evaluate.py's ``checkpoint=PATH``) is no group choice."""
    return section if section == "optim" else f"section/{section}"


def register_configs() -> None:
    """Store the env group's ``default`` node and the other typed configs' nodes (idempotent)."""
    store = ConfigStore.instance()
    store.store(group=ENV_GROUP, name=ENV_NODE, node=scenario_node())
    for name, config_class in ACTOR_CONFIGS.items():
        store.store(group="actor", name=name, node=checked_node(config_class))
    for name, config_class in LOSS_CONFIGS.items():
        store.store(group="loss", name=name, node=checked_node(config_class))
    for section, config_class in SECTION_CONFIGS.items():
        store.store(group=section_group(section), name="default", node=checked_node(config_class))


def scenario(cfg: DictConfig) -> ScenarioConfig:
    """The scenario of a recipe's Hydra config (its ``env`` node), validated."""
    return ScenarioConfig.from_dict(OmegaConf.to_container(cfg.env, resolve=True))


def dotted_keys(tree: dict, prefix: str = "") -> list[str]:
    """Every key of a nested dict, nested ones dotted (``optim.lr_actor``)."""
    keys = []
    for key, value in tree.items():
        keys.append(f"{prefix}{key}")
        if isinstance(value, dict):
            keys += dotted_keys(value, f"{prefix}{key}.")
    return keys


def refuse_moved_keys(arguments: list[str]) -> None:
    """Refuse a command-line override of a key that moved (``checkpoint.MOVED_FIELDS``), naming its new key; call it
    before the Hydra app, whose struct check would otherwise say only that the key is absent."""
    lines = [a for a in arguments if "=" in a and not a.startswith("-")]
    for override in OverridesParser.create().parse_overrides(lines):
        new = MOVED_FIELDS.get(override.key_or_group)
        if new is not None:
            refuse(f"{override.input_line!r}: the option {override.key_or_group!r} moved to {new!r}; write "
                   f"{new}={override.value()}")


def refuse(message: str) -> NoReturn:
    """Print ``error: <message>`` on stderr, one line as a command line's refusal reads, and exit 2."""
    print(f"error: {message}", file=sys.stderr)
    sys.exit(2)


def one_line_errors(task: Callable[[DictConfig], Any]) -> Callable[[DictConfig], Any]:
    """A recipe's Hydra task whose ValueError (an invalid option or config value, a refused file: every input check
    here raises one) is ``refuse``d in one line, its class named where it is not a plain ValueError; the traceback
    only under HYDRA_FULL_ERROR=1, as for Hydra's own errors. Put it under ``@hydra.main``."""

    @functools.wraps(task)
    def run(cfg: DictConfig) -> Any:
        try:
            return task(cfg)
        except ValueError as err:
            if os.environ.get("HYDRA_FULL_ERROR") == "1":
                raise
            refuse(("" if type(err) is ValueError else f"{type(err).__name__}: ") + str(err))

    return run


def refuse_unknown_keys() -> None:
    """Refuse a ``+key=value`` or ``++key=value`` override of the running Hydra app that adds a key its config
    does not have (Hydra's struct mode refuses a plain ``key=value`` of an unknown key already), naming the nearest
    known key. The known keys are those of the config composed with every other override of the command line."""
    hydra_cfg = HydraConfig.get()
    overrides = OverridesParser.create().parse_overrides(list(hydra_cfg.overrides.task))
    groups = set(hydra_cfg.runtime.choices)
    added = [o for o in overrides if (o.is_add() or o.is_force_add()) and o.key_or_group not in groups]
    if not added:
        return
    known = compose(config_name=hydra_cfg.job.config_name,
                    overrides=[o.input_line for o in overrides if o not in added])
    keys = dotted_keys(OmegaConf.to_container(known, resolve=False))
    for override in added:
        key = override.key_or_group
        if OmegaConf.select(known, key, default=_ABSENT) is _ABSENT:
            nearest = difflib.get_close_matches(key, keys, n=1, cutoff=0.6)
            hint = f"did you mean {nearest[0]!r}?" if nearest else "no key of the config is close to it"
            raise ValueError(f"{override.input_line!r} adds the key {key!r}, which the config does not have: "
                             f"{hint} (recipes/conf/ and the typed configs of envs/config.py, objectives/configs.py "
                             "and trainers/sections.py list every option; an option of another group choice, e.g. "
                             "actor.denoising_steps of actor=diffusion, needs that choice)")


_ABSENT = object()
