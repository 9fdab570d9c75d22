"""A gymnasium front (``RsmaMec-v0``) for other stacks, on the same pure physics as RsmaMecEnv."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
import torch

from rsma_torchrl.envs.action_space import ActionBranches
from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.observation import observation, observation_size
from rsma_torchrl.envs.physics.slot import build_tables, initial_state, step_slot, uav_position
from rsma_torchrl.envs.rsma_mec import check_seed, scenario_config
from rsma_torchrl.envs.terminals import draw_terminals

RESET_OPTIONS: tuple[str, ...] = ()  # reset(options=...) keys this env reads: none


def check_options(options, allowed: tuple[str, ...]) -> None:
    """``reset(options=...)``: None or a dict of the keys ``allowed``; an unknown key is a ValueError naming it, not
    an option silently ignored."""
    if options is None:
        return
    if not isinstance(options, dict):
        raise ValueError(f"options={options!r} is invalid: must be None or a dict with keys from {list(allowed)}")
    unknown = sorted(str(key) for key in options if key not in allowed)
    if unknown:
        raise ValueError(f"options has unknown key(s) {unknown}: this env's reset reads "
                         f"{list(allowed) if allowed else 'no options'}")


def check_training_seed(seed, held_out: frozenset[int]) -> int:
    """``check_seed``, and never a seed in ``held_out``: a benchmark family's training env refuses the seeds whose
    layouts it judges on, so no training sees them."""
    seed = check_seed(seed)
    if seed in held_out:
        raise ValueError(f"seed={seed!r} is invalid: its layout is one of this family's held-out layouts (seeds "
                         f"{min(held_out)}..{max(held_out)}), which its training env never shows")
    return seed


class RsmaMecGymEnv(gym.Env):
    """One scenario copy with a ``MultiDiscrete(nvec)`` action and a ``Box(0, 1)`` observation.

    ``reset(seed=s)`` re-seeds the env's generator and, for layout='fixed', redraws the layout
    from it, as ``RsmaMecEnv.set_seed`` does. The slot metrics are returned in ``info``. ``held_out_seeds`` are
    seeds it refuses (a benchmark family's held-out layouts, ``RsmaMec-<family>-v0``).
    """

    metadata = {"render_modes": []}

    def __init__(self, config: ScenarioConfig | None = None, seed: int = 0, held_out_seeds: tuple[int, ...] = (),
                 **overrides: Any) -> None:
        base = scenario_config(config)
        self._held_out = frozenset(held_out_seeds)
        self.config = base.replace(**overrides) if overrides else base
        self.action_branches = ActionBranches.from_config(self.config)
        self.action_space = gym.spaces.MultiDiscrete(np.array(self.action_branches.nvec, dtype=np.int64))
        self.observation_space = gym.spaces.Box(0.0, 1.0, shape=(observation_size(self.config),), dtype=np.float32)
        self._tables = build_tables(self.config)
        self._generator = torch.Generator()
        self._state = None
        self._seed(check_training_seed(seed, self._held_out))

    def _seed(self, seed: int) -> None:
        self._generator.manual_seed(seed)
        self._terminals = draw_terminals(self.config, torch.Size([]), self._generator, "cpu")

    @property
    def terminals(self):
        """The layout of this copy: the GTs' positions, task cycles and task data (``GroundTerminals``)."""
        return self._terminals

    def _obs(self) -> np.ndarray:
        return observation(self.config, self._tables, self._terminals, self._state).numpy()

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        if seed is not None:
            seed = check_training_seed(seed, self._held_out)
        check_options(options, RESET_OPTIONS)
        super().reset(seed=seed)
        if seed is not None:
            self._seed(seed)
        elif self.config.random_layouts:
            self._terminals = draw_terminals(self.config, torch.Size([]), self._generator, "cpu")
        self._state = initial_state(self.config, torch.Size([]), "cpu")
        return self._obs(), {}

    def step(self, action):
        if self._state is None:
            raise ValueError("step() before reset(): call env.reset() first")
        if int(self._state.slot) >= self.config.num_slots:
            raise ValueError(f"the episode ended after num_slots={self.config.num_slots} slots: call env.reset() "
                             "before stepping again")
        index = self.action_branches.multidiscrete_index(action)
        self._state, out = step_slot(self.config, self._tables, self._terminals, self._state, index, self._generator)
        info = {
            "energy": float(out.energy),
            "duration": float(out.duration),
            "rate": out.rate.numpy(),
            "processed": out.processed.numpy(),
            "efficiency": float(out.efficiency),
            "violation": bool(out.violation),
            "boundary": bool(out.boundary),
            "uav_position": uav_position(self.config, self._tables, self._state.cell, self._state.altitude).numpy(),
        }
        return self._obs(), float(out.reward), bool(out.terminated), False, info
