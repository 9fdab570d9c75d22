"""An imitation run's policy as one sealed file: its weights, the actor config and the scenario it was cloned on,
which an RL run starts from (``init=``) and an evaluation reads."""

from __future__ import annotations

import dataclasses
import io
from pathlib import Path
from typing import Any

import torch
from tensordict.nn import TensorDictModuleBase
from torchrl.envs import EnvBase

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.objectives.configs import ActorConfig, DiffusionActorConfig, actor_config
from rsma_torchrl.objectives.evaluation_policy import EvaluationPolicy
from rsma_torchrl.objectives.policies import make_policy
from rsma_torchrl.sealed_file import CorruptFileError, header, read_sealed, write_sealed

KIND = "imitation-policy"
ENTRIES = {"actor": dict, "scenario": dict, "weights": dict, "provenance": dict}


class PolicyFileError(ValueError):
    """A policy file that is missing, corrupt, foreign, or not an imitation run's."""


def save_policy(path: str | Path, policy: torch.nn.Module, actor: ActorConfig, scenario: ScenarioConfig,
                provenance: dict[str, Any]) -> None:
    """Write the policy's weights with the configs that rebuild it, atomically, behind a digest."""
    payload = io.BytesIO()
    torch.save({"actor": dataclasses.asdict(actor), "scenario": dataclasses.asdict(scenario),
                "weights": policy.state_dict(), "provenance": provenance}, payload)
    write_sealed(path, payload.getvalue(), KIND)


def is_policy_file(path: str | Path) -> bool:
    """Whether ``path`` is a file of this kind (its header says so), not a checkpoint or another file."""
    path = Path(path)
    if not path.is_file():
        return False
    with path.open("rb") as f:
        return f.read(len(header(KIND))) == header(KIND)


def acting_policy(stored: dict[str, Any], env: EnvBase) -> TensorDictModuleBase:
    """The deterministic policy of a policy file's entries (``read_policy``) on ``env``: its actor rebuilt for the
    env's spec, its weights loaded, the diffusion chain's noise seeded as the actor config's ``eval_seed``."""
    actor = stored["actor"]
    policy = make_policy(env, actor, mish="fast")
    policy.load_state_dict(stored["weights"])
    return EvaluationPolicy(env, policy, actor.eval_seed if isinstance(actor, DiffusionActorConfig) else 0).policy


def read_policy(path: str | Path) -> dict[str, Any]:
    """The entries of a policy file, its digest verified and its configs validated; ``actor`` and ``scenario`` come
    back as their typed configs. Anything else raises PolicyFileError naming the path."""
    path = Path(path)
    if not path.is_file():
        raise PolicyFileError(f"policy file {str(path)!r} is invalid: no file there (an imitation run writes "
                              "policy.pt in its directory)")
    try:
        payload = read_sealed(path, KIND)
    except CorruptFileError as err:
        raise PolicyFileError(f"{err}: run the imitation again") from None
    if payload is None:
        raise PolicyFileError(f"policy file {str(path)!r} is not an imitation policy (no '{KIND}' header): a "
                              "training checkpoint continues with resume=, not init=")
    try:
        state = torch.load(io.BytesIO(payload), weights_only=True, map_location="cpu")
    except Exception as err:  # the unpickler of a foreign payload can raise almost anything
        raise PolicyFileError(f"policy file {str(path)!r} is unreadable: {str(err).splitlines()[0]}") from None
    wrong = [key for key, kind in ENTRIES.items()
             if not isinstance(state, dict) or not isinstance(state.get(key), kind)]
    if wrong:
        raise PolicyFileError(f"policy file {str(path)!r} is invalid: it lacks the entries {wrong}")
    return {**state, "actor": actor_config(state["actor"]), "scenario": ScenarioConfig.from_dict(state["scenario"])}
