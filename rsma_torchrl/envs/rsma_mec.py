"""RsmaMecEnv: the uplink RSMA UAV-MEC system as a batched TorchRL environment."""

from __future__ import annotations

import numpy as np
import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import Bounded, Categorical, Composite, MultiOneHot, Unbounded
from torchrl.envs import EnvBase

from rsma_torchrl.envs.action_space import ActionBranches
from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.observation import observation, observation_size, task_progress
from rsma_torchrl.envs.physics.slot import (
    GroundTerminals,
    SlotOutcome,
    UavState,
    build_tables,
    initial_state,
    step_slot,
    uav_position,
)
from rsma_torchrl.envs.terminals import draw_terminals, restart_episodes

METRIC_KEYS = ("energy", "duration", "rate", "processed", "efficiency", "violation", "boundary")


SEED_MAX = 2**63 - 1


def check_seed(seed) -> int:
    """A seed of an env: an integer (bool excluded, numpy's included) in [0, 2**63 - 1], returned as a Python int;
    else ValueError naming it."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or not 0 <= int(seed) <= SEED_MAX:
        raise ValueError(f"seed={seed!r} is invalid: must be an integer in [0, 2**63 - 1]")
    return int(seed)


def scenario_config(config) -> ScenarioConfig:
    """An env's ``config`` argument: a ScenarioConfig, or None for the default; anything else is a TypeError naming
    it (a dict of fields is ``ScenarioConfig(**fields)``)."""
    if config is None:
        return ScenarioConfig()
    if not isinstance(config, ScenarioConfig):
        hint = f": write ScenarioConfig(**{config!r})" if isinstance(config, dict) else ""
        raise TypeError(f"config={type(config).__name__} is invalid: must be a ScenarioConfig or None{hint}")
    return config


def check_device(device) -> torch.device:
    """An env's ``device``: one torch can parse and this machine has, else ValueError naming it."""
    try:
        parsed = torch.device(device)
    except (RuntimeError, TypeError) as err:
        raise ValueError(f"device={device!r} is invalid: {err}") from None
    if parsed.type == "cuda":
        count = torch.cuda.device_count() if torch.cuda.is_available() else 0
        if count == 0:
            raise ValueError(f"device={device!r} is invalid: CUDA is not available on this machine; use 'cpu'")
        if parsed.index is not None and parsed.index >= count:
            raise ValueError(f"device={device!r} is invalid: this machine has CUDA devices 0..{count - 1}")
    elif parsed.type != "cpu":
        raise ValueError(f"device={device!r} is invalid: must be 'cpu', 'cuda' or 'cuda:N'")
    return parsed


class RsmaMecEnv(EnvBase):
    """B copies of the scenario stepped in one call; a thin stateful shell around ``step_slot``.

    The UAV state and the layouts live in tensors of batch shape [B]; every reset and step is
    a handful of batched tensor ops. Actions are ``MultiOneHot`` over docs/system_model.md section 3's
    branches; the slot metrics are returned in "next" (docs/system_model.md section 7). Every random draw
    (layouts, tasks, the random decoding order) comes from the env's own generator, seeded
    by ``seed`` / ``set_seed``.
    """

    batch_locked = True

    def __init__(
        self,
        config: ScenarioConfig | None = None,
        batch_size: int | tuple[int, ...] = 1,
        device: torch.device | str = "cpu",
        seed: int = 0,
    ) -> None:
        batch = torch.Size([batch_size] if isinstance(batch_size, int) else batch_size)
        if len(batch) != 1 or batch[0] < 1:
            raise ValueError(f"batch_size={tuple(batch)} is invalid: must be a single int >= 1")
        config = scenario_config(config)
        super().__init__(device=check_device(device), batch_size=batch)
        self.config = config
        self.action_branches = ActionBranches.from_config(self.config)
        self._tables = build_tables(self.config, self.device)
        self._generator = torch.Generator(device=self.device)
        self._make_specs()
        self.set_seed(seed)

    def _make_specs(self) -> None:
        cfg, batch, k = self.config, self.batch_size, self.config.num_gts

        def unbounded(*shape, dtype=torch.float32):
            return Unbounded(shape=(*batch, *shape), dtype=dtype, device=self.device)

        def flag():
            return Categorical(2, shape=(*batch, 1), dtype=torch.bool, device=self.device)

        self.observation_spec = Composite(
            observation=Bounded(0.0, 1.0, shape=(*batch, observation_size(cfg)), device=self.device),
            gt_position=unbounded(k, 2),
            task_cycles=unbounded(k),
            task_data=unbounded(k),
            uav_position=unbounded(3),
            slot=Bounded(0, cfg.num_slots, shape=(*batch, 1), dtype=torch.int64, device=self.device),
            task_progress=Bounded(0.0, 1.0, shape=(*batch, k), device=self.device),
            energy=unbounded(1),
            duration=unbounded(1),
            rate=unbounded(k),
            processed=unbounded(k),
            efficiency=unbounded(1),
            violation=flag(),
            boundary=flag(),
            shape=batch,
            device=self.device,
        )
        self.action_spec = MultiOneHot(
            list(self.action_branches.nvec), shape=(*batch, self.action_branches.onehot_size), device=self.device
        )
        self.reward_spec = Unbounded(shape=(*batch, 1), device=self.device)
        self.done_spec = Composite(done=flag(), terminated=flag(), shape=batch, device=self.device)

    @property
    def terminals(self) -> GroundTerminals:
        return self._terminals

    def runtime_state(self) -> dict[str, torch.Tensor]:
        """The UAV state, the layout and the generator: what a checkpoint needs to continue exactly."""
        return {**{f"state.{k}": v for k, v in self._state._asdict().items()},
                **{f"terminals.{k}": v for k, v in self._terminals._asdict().items()},
                "generator": self._generator.get_state()}

    def load_runtime_state(self, saved: dict[str, torch.Tensor]) -> None:
        """Restore ``runtime_state``'s output (same batch size and scenario)."""
        self._state = UavState(*(saved[f"state.{k}"].to(self.device) for k in UavState._fields))
        self.set_terminals(GroundTerminals(*(saved[f"terminals.{k}"] for k in GroundTerminals._fields)))
        self._generator.set_state(saved["generator"])
        self._started = True

    def set_terminals(self, terminals: GroundTerminals) -> None:
        """Use these GT positions [B, K, 2], C_k and D_k [B, K] from now on (e.g. a held-out layout)."""
        expected = (*self.batch_size, self.config.num_gts)
        for name, value, shape in zip(GroundTerminals._fields, terminals, ((*expected, 2), expected, expected)):
            if tuple(value.shape) != shape:
                raise ValueError(f"terminals.{name} has shape {tuple(value.shape)}, expected {shape}")
        self._terminals = GroundTerminals(*(x.to(self.device, torch.float32) for x in terminals))

    @property
    def terminals_pinned(self) -> bool:
        """Whether every episode keeps the current terminals (``pin_terminals``)."""
        return self._terminals_pinned

    def pin_terminals(self, terminals: GroundTerminals) -> None:
        """``set_terminals``, and keep these layouts in every later episode, even with layout='random'
        (evaluation on fixed held-out layouts; one layout per copy for the members of a population)."""
        self.set_terminals(terminals)
        self._terminals_pinned = True

    def _set_seed(self, seed: int | None) -> None:
        if seed is None:
            seed = int(torch.empty((), dtype=torch.int64).random_().item()) & SEED_MAX
        self._generator.manual_seed(check_seed(seed))
        self._started = False  # new layouts and a new start: reset() before the next step
        self._terminals_pinned = False
        self._terminals = draw_terminals(self.config, self.batch_size, self._generator, self.device)
        self._state = initial_state(self.config, self.batch_size, self.device)

    def _observe(self, outcome: SlotOutcome | None) -> dict[str, torch.Tensor]:
        cfg, state, terminals = self.config, self._state, self._terminals
        uav, progress = uav_position(cfg, self._tables, state.cell, state.altitude), task_progress(state, terminals)
        out = {
            "observation": observation(cfg, self._tables, terminals, state, uav, progress),
            "gt_position": terminals.gt_position,
            "task_cycles": terminals.task_cycles,
            "task_data": terminals.task_data,
            "uav_position": uav,
            "slot": state.slot[:, None],
            "task_progress": progress,
        }
        if outcome is None:
            zeros1 = torch.zeros(*self.batch_size, 1, device=self.device)
            zeros_k = torch.zeros(*self.batch_size, cfg.num_gts, device=self.device)
            false = torch.zeros(*self.batch_size, 1, dtype=torch.bool, device=self.device)
            out.update(energy=zeros1, duration=zeros1.clone(), rate=zeros_k, processed=zeros_k.clone(),
                       efficiency=zeros1.clone(), violation=false, boundary=false.clone())
        else:
            out.update({key: getattr(outcome, key) for key in METRIC_KEYS})
            for key in ("energy", "duration", "efficiency", "violation", "boundary"):
                out[key] = out[key][:, None]
        return out

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs) -> TensorDictBase:
        mask = None if tensordict is None else tensordict.get("_reset", None)
        if mask is not None and mask.dtype != torch.bool:
            raise ValueError(f"'_reset' has dtype {mask.dtype}: expected a torch.bool mask of batch_size "
                             f"{tuple(self.batch_size)} (True: reset that copy)")
        mask = None if mask is None else mask.reshape(self.batch_size)
        self._started = True
        self._state, self._terminals = restart_episodes(self.config, self._state, self._terminals, self._generator,
                                                        mask, keep_terminals=self._terminals_pinned)
        false = torch.zeros(*self.batch_size, 1, dtype=torch.bool, device=self.device)
        return TensorDict(
            {**self._observe(None), "done": false, "terminated": false.clone()},
            batch_size=self.batch_size,
            device=self.device,
        )

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        if not self._started:
            raise ValueError("step before reset: call env.reset() first (a new env, or one re-seeded with set_seed)")
        action = tensordict.get("action")
        expected = (*self.batch_size, self.action_branches.onehot_size)
        if action.shape != expected:
            raise ValueError(
                f"action has shape {tuple(action.shape)}, expected {expected}: batch_size x sum(nvec)="
                f"{self.action_branches.onehot_size} concatenated one-hots, nvec={list(self.action_branches.nvec)}"
            )
        index = self.action_branches.decode(action)
        finished = self._state.slot >= self.config.num_slots
        if bool(finished.any()):
            raise ValueError(
                f"env {finished.nonzero()[0].tolist()} finished its episode of num_slots={self.config.num_slots} "
                "slots; reset it (env.reset(), or a '_reset' mask) before stepping again"
            )
        self._state, outcome = step_slot(
            self.config, self._tables, self._terminals, self._state, index, self._generator
        )
        terminated = outcome.terminated[:, None]
        return TensorDict(
            {
                **self._observe(outcome),
                "reward": outcome.reward[:, None],
                "done": terminated,
                "terminated": terminated.clone(),
            },
            batch_size=self.batch_size,
            device=self.device,
        )

