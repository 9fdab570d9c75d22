"""Reading what older versions wrote: a recorded config (a checkpoint's, a committed run's) in today's layout, and a
checkpoint payload of an earlier format upgraded step by step. The one place that knows old layouts."""

from __future__ import annotations

import copy
import dataclasses
from typing import Any

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.objectives.configs import ACTOR_CONFIGS, LOSS_CONFIGS
from rsma_torchrl.trainers.sections import SECTION_CONFIGS

CHECKPOINT_FORMAT = 4
# A recorded config without a field of a typed section reads as if it held the field's default, which for a new
# field is what runs did before it existed. The exceptions, fields whose default is not what runs did before them,
# are ADDED_FIELDS, each with the value that does.
ADDED_FIELDS = {"actor.loss_noise": "fixed", "env_seed": None, "threads": None, "init": None,
                "optim.actor_delay": 0, "allocation": "agent", "chain": "autograd"}
# Config fields that moved (format 4: the weight average is the evaluation's), old key -> new key.
MOVED_FIELDS = {"actor.ema_decay": "eval.ema_decay"}


def upgrade_config(config: dict[str, Any]) -> dict[str, Any]:
    """A recorded config (a checkpoint's, a committed run's) in today's layout, the one place that knows old
    ones: each field of MOVED_FIELDS at its new key, then each field of a typed section that it lacks set to what
    the run did before the field existed: ADDED_FIELDS' value, else the field's default."""
    config = copy.deepcopy(config)
    for old, new in MOVED_FIELDS.items():
        (old_section, old_leaf), (new_section, new_leaf) = old.split("."), new.split(".")
        source, target = config.get(old_section), config.get(new_section)
        if isinstance(source, dict) and old_leaf in source and isinstance(target, dict):
            target.setdefault(new_leaf, source.pop(old_leaf))
    for key, value in ADDED_FIELDS.items():
        *parents, leaf = key.split(".")
        node = config.get(parents[0]) if parents else config
        if isinstance(node, dict) and leaf not in node and (not parents or leaf in _typed_fields(parents[0], node)):
            node[leaf] = value
    for section, node in config.items():
        if isinstance(node, dict):
            for name, default in _typed_fields(section, node).items():
                node.setdefault(name, list(default) if isinstance(default, tuple) else default)
    return config


def _typed_fields(section: str, node: dict[str, Any]) -> dict[str, Any]:
    """The fields and defaults of the typed config of a recorded section (the actor's and the loss's by their
    ``name``), or none for a section without one."""
    kinds = {"actor": ACTOR_CONFIGS.get(node.get("name")), "loss": LOSS_CONFIGS.get(node.get("name")),
             "env": ScenarioConfig, **SECTION_CONFIGS}
    kind = kinds.get(section)
    return {} if kind is None else {f.name: f.default for f in dataclasses.fields(kind)
                                    if f.default is not dataclasses.MISSING}


def _from_format_3(state: dict[str, Any]) -> dict[str, Any]:
    """Format 3 -> 4: the actor's weight average leaves the loss's state dict for its own entry (the
    evaluation's); its config field moves with it (MOVED_FIELDS, ``upgrade_config``)."""
    loss = state["agent_state"]["loss"]
    prefix = "policy_average."
    average = {key[len(prefix):]: value for key, value in loss.items() if key.startswith(prefix)}
    agent_state = {**state["agent_state"], "loss": {k: v for k, v in loss.items() if not k.startswith(prefix)}}
    if average:
        agent_state["policy_average"] = average
    return {**state, "format": 4, "agent_state": agent_state}


# format -> the function that upgrades a checkpoint of that format by one step
UPGRADES = {3: _from_format_3}
