"""Demonstrations as a Minari dataset (the Farama standard for offline RL; ``pip install rsma-torchrl[minari]``).

Each episode is one layout's: the DP's optimal episode, or for contrast the centroid heuristic's or a uniformly
random policy's. The action is stored as a Dict of one Discrete space per branch (move, altitude, duration,
offload_k, power_k, in the env's order), the branch indices of the env's MultiDiscrete action: torchrl's
``MinariExperienceReplay`` reads Dict, Box and Discrete spaces but not MultiDiscrete (its ``_spec_to_dict`` raises
NotImplementedError), so this one layout serves both loaders. The metadata (``description``, a JSON document) names
the scenario, each episode's policy, layout seed and optimum, and the commit; ``read_dataset`` refuses a dataset
that is not one of these, naming what is wrong.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
from collections.abc import Mapping, Sequence
from pathlib import Path

import gymnasium as gym
import numpy as np
import torch
from tensordict import TensorDictBase

from rsma_torchrl.envs import GYM_ID
from rsma_torchrl.envs.action_space import ActionBranches
from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.observation import observation_size

FORMAT = "rsma-torchrl-demonstrations/1"  # the metadata's ``format``: what read_dataset accepts


class DatasetError(ValueError):
    """A dataset that is not a demonstrations dataset of this project, or is corrupt."""


def spaces(cfg: ScenarioConfig) -> tuple[gym.spaces.Box, gym.spaces.Dict]:
    """The dataset's observation space (the gym front's Box) and action space (a Dict of Discrete branches)."""
    branches = ActionBranches.from_config(cfg)
    observation = gym.spaces.Box(0.0, 1.0, shape=(observation_size(cfg),), dtype=np.float32)
    action = gym.spaces.Dict({name: gym.spaces.Discrete(n) for name, n in zip(branches.names, branches.nvec)})
    return observation, action


def dataset_path(dataset_id: str) -> Path:
    """Where minari keeps the local dataset ``dataset_id`` (``$MINARI_DATASETS_PATH``, else ~/.minari/datasets)."""
    from minari.storage import get_dataset_path

    return Path(get_dataset_path(dataset_id))


def check_new_dataset(dataset_id: str) -> None:
    """A ValueError naming ``dataset_id`` if a local dataset of that id exists: minari never overwrites one, and the
    solves before the write would be lost."""
    if dataset_path(dataset_id).exists():
        raise ValueError(f"dataset_id={dataset_id!r} is invalid: a local dataset of that id exists at "
                         f"{str(dataset_path(dataset_id))!r}; delete it or choose another id")


def write_dataset(dataset_id: str, cfg: ScenarioConfig, rollouts: Mapping[str, TensorDictBase],
                  layout_seeds: Sequence[int], optima: Sequence[float], provenance: dict, env_id: str = GYM_ID):
    """Write ``rollouts`` (policy name -> [L, N] rollout on the layouts of ``layout_seeds``) as Minari dataset
    ``dataset_id`` in minari's local datasets directory, its env the gym id ``env_id``; returns the MinariDataset.
    A write that fails leaves no directory of ``dataset_id`` behind, so the same command can run again."""
    import minari
    from minari.data_collector import EpisodeBuffer

    check_new_dataset(dataset_id)

    branches = ActionBranches.from_config(cfg)
    observation_space, action_space = spaces(cfg)
    buffers, episodes = [], []
    for policy, rollout in rollouts.items():
        for i, seed in enumerate(layout_seeds):
            episode = rollout[i]
            index = branches.decode(episode["action"]).numpy()
            observations = torch.cat([episode["observation"], episode["next", "observation"][-1:]]).numpy()
            done = episode["next", "done"].squeeze(-1).numpy()
            buffers.append(EpisodeBuffer(
                id=len(buffers), seed=int(seed), observations=list(observations),
                actions={name: index[:, b].astype(np.int64) for b, name in enumerate(branches.names)},
                rewards=list(episode["next", "reward"].squeeze(-1).double().numpy()),
                terminations=list(np.zeros_like(done)), truncations=list(done)))
            episodes.append({"policy": policy, "layout_seed": int(seed), "optimum": float(optima[i]),
                             "return": float(episode["next", "reward"].sum())})
    metadata = {"format": FORMAT, "scenario": dataclasses.asdict(cfg), "branches": list(branches.names),
                "episodes": episodes, **provenance}
    try:
        return minari.create_dataset_from_buffers(
            dataset_id=dataset_id, buffer=buffers, env=gym.spec(env_id), observation_space=observation_space,
            action_space=action_space, algorithm_name="exact DP optimum (rsma_torchrl.solvers), centroid, random",
            author="rsma-torchrl", description=json.dumps(metadata, default=list), data_format="hdf5")
    except BaseException:
        shutil.rmtree(dataset_path(dataset_id), ignore_errors=True)
        raise


def read_dataset(dataset_id: str) -> tuple[object, dict]:
    """The MinariDataset ``dataset_id`` and its metadata, refused (DatasetError) unless it is a demonstrations
    dataset of this project whose every episode reads and sums to the return its metadata lists."""
    import minari

    try:
        dataset = minari.load_dataset(dataset_id)
    except Exception as err:  # minari raises several kinds for an absent or unreadable dataset
        raise DatasetError(f"dataset {dataset_id!r} cannot be loaded: {type(err).__name__}: {err}") from None
    try:
        metadata = json.loads(dataset.storage.metadata.get("description") or "")
    except json.JSONDecodeError:
        metadata = None
    if not isinstance(metadata, dict) or metadata.get("format") != FORMAT:
        raise DatasetError(f"dataset {dataset_id!r} is not an rsma-torchrl demonstrations dataset: its description "
                           f"holds no metadata of format {FORMAT!r}")
    if dataset.total_episodes != len(metadata["episodes"]):
        raise DatasetError(f"dataset {dataset_id!r} is corrupt: {dataset.total_episodes} episodes stored, its metadata "
                           f"lists {len(metadata['episodes'])}")
    try:
        episodes = list(dataset.iterate_episodes())
    except Exception as err:  # h5py raises several kinds on a damaged file
        raise DatasetError(f"dataset {dataset_id!r} is corrupt: its episodes cannot be read ({type(err).__name__}: "
                           f"{str(err).splitlines()[0] if str(err) else ''})") from None
    for index, (episode, listed) in enumerate(zip(episodes, metadata["episodes"])):
        stored = float(np.sum(episode.rewards))
        if abs(stored - listed["return"]) > 1e-5 * max(1.0, abs(listed["return"])):
            raise DatasetError(f"dataset {dataset_id!r} is corrupt: episode {index}'s rewards sum to {stored:.6g}, its "
                               f"metadata says {listed['return']:.6g}")
    return dataset, metadata


def episode_actions(episode, branches: ActionBranches) -> torch.Tensor:
    """A stored episode's actions as the env's one-hot action [N, sum(nvec)]."""
    index = torch.stack([torch.as_tensor(np.asarray(episode.actions[name])) for name in branches.names], dim=-1)
    return branches.encode(index)
