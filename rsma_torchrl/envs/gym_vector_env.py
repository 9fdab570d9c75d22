"""``gymnasium.make_vec("RsmaMec-v0", num_envs=N)``: N copies stepped by the batched physics in one call.

gymnasium's SyncVectorEnv steps N single envs in a Python loop; this VectorEnv keeps the N copies in
batched tensors, as ``RsmaMecEnv`` does, and applies ``step_slot`` once per step. Same seed, same
layouts and same numbers as ``RsmaMecEnv(config, batch_size=N, seed=seed)``.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import torch
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from rsma_torchrl.envs.action_space import ActionBranches
from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.gym_env import check_options, check_training_seed
from rsma_torchrl.envs.observation import observation, observation_size
from rsma_torchrl.envs.physics.slot import UavState, build_tables, initial_state, step_slot, uav_position
from rsma_torchrl.envs.rsma_mec import scenario_config
from rsma_torchrl.envs.terminals import draw_terminals, restart_episodes

INFO_KEYS = ("energy", "duration", "rate", "processed", "efficiency", "violation", "boundary")
RESET_OPTIONS = ("reset_mask",)  # reset(options=...) keys this env reads



def reset_mask(mask, num_envs: int) -> torch.Tensor:
    """``options['reset_mask']`` as a bool tensor: a bool array, or one of 0/1 integers, of shape (num_envs,);
    anything else (floats, strings, other integers, another shape) is a ValueError."""
    array = np.asarray(mask)
    expected = f"a bool (or 0/1 integer) array of shape ({num_envs},)"
    if array.dtype.kind not in "biu" or (array.dtype.kind != "b" and not np.isin(array, (0, 1)).all()):
        raise ValueError(f"options['reset_mask'] must be {expected}, got dtype {array.dtype} with values "
                         f"{array.ravel()[:8].tolist()}")
    if array.shape != (num_envs,):
        raise ValueError(f"options['reset_mask'] has shape {array.shape}, expected ({num_envs},): {expected}")
    return torch.as_tensor(array.astype(bool))

class RsmaMecVectorEnv(gym.vector.VectorEnv):
    """N scenario copies with a batched ``MultiDiscrete`` action [N, branches] and ``Box(0, 1)`` observation.

    Autoreset is gymnasium 1.x's default NEXT_STEP: the step after an episode ends resets that copy
    (its action is ignored, its reward is 0) and returns the reset observation. ``reset(seed=s)``
    re-seeds the generator (layouts, random decoding orders); ``options={"reset_mask": mask}`` resets
    only the masked copies. The slot metrics are in ``info`` as [N] / [N, K] arrays, each with its
    ``_key`` mask. ``held_out_seeds`` are seeds it refuses (a benchmark family's held-out layouts).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(self, num_envs: int = 1, config: ScenarioConfig | None = None, seed: int = 0,
                 held_out_seeds: tuple[int, ...] = (), **overrides: Any) -> None:
        if not (isinstance(num_envs, int) and not isinstance(num_envs, bool) and num_envs >= 1):
            raise ValueError(f"num_envs={num_envs!r} is invalid: must be an integer >= 1")
        base = scenario_config(config)
        self.config = base.replace(**overrides) if overrides else base
        self._held_out = frozenset(held_out_seeds)
        self.num_envs = num_envs
        self.action_branches = ActionBranches.from_config(self.config)
        self.single_action_space = gym.spaces.MultiDiscrete(np.array(self.action_branches.nvec, dtype=np.int64))
        self.single_observation_space = gym.spaces.Box(0.0, 1.0, shape=(observation_size(self.config),),
                                                       dtype=np.float32)
        self.action_space = gym.spaces.MultiDiscrete(np.tile(self.single_action_space.nvec, (num_envs, 1)))
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self._batch = torch.Size([num_envs])
        self._tables = build_tables(self.config)
        self._generator = torch.Generator()
        self._state: UavState | None = None
        self._autoreset = torch.zeros(num_envs, dtype=torch.bool)
        self._seed(check_training_seed(seed, self._held_out))

    def _seed(self, seed: int) -> None:
        self._generator.manual_seed(seed)
        self._terminals = draw_terminals(self.config, self._batch, self._generator, "cpu")

    def _observe(self) -> np.ndarray:
        return observation(self.config, self._tables, self._terminals, self._state).numpy()

    def _reset_where(self, mask: torch.Tensor) -> None:
        self._state, self._terminals = restart_episodes(self.config, self._state, self._terminals, self._generator,
                                                        mask)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            seed = check_training_seed(seed, self._held_out)
        check_options(options, RESET_OPTIONS)
        super().reset(seed=seed)
        mask = None if options is None else options.get("reset_mask")
        if seed is not None:
            self._seed(seed)
        if mask is None or self._state is None:
            self._state = initial_state(self.config, self._batch, "cpu")
            if seed is None and self.config.random_layouts:
                self._terminals = draw_terminals(self.config, self._batch, self._generator, "cpu")
            self._autoreset = torch.zeros(self.num_envs, dtype=torch.bool)
        else:
            mask = reset_mask(mask, self.num_envs)
            self._reset_where(mask)
            self._autoreset &= ~mask
        return self._observe(), {}

    def step(self, actions):
        if self._state is None:
            raise ValueError("step() before reset(): call envs.reset() first")
        index = self.action_branches.multidiscrete_index(actions, (self.num_envs,))
        restart = self._autoreset
        self._state, out = step_slot(self.config, self._tables, self._terminals, self._state, index, self._generator)
        if bool(restart.any()):
            self._reset_where(restart)
        reward = torch.where(restart, 0.0, out.reward).numpy().astype(np.float64)
        terminated = (out.terminated & ~restart).numpy()
        self._autoreset = torch.as_tensor(terminated)
        info = {key: getattr(out, key).numpy() for key in INFO_KEYS}
        info["uav_position"] = uav_position(self.config, self._tables, self._state.cell, self._state.altitude).numpy()
        info.update({f"_{key}": ~restart.numpy() for key in list(info)})
        truncated = np.zeros(self.num_envs, dtype=bool)
        return self._observe(), reward, terminated, truncated, info
