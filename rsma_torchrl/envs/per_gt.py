"""The observation's per-GT view as TensorDict keys, for set and graph networks of other code: a TorchRL transform
beside the flat ``observation`` (which the project's own actors and every gym front read)."""

from __future__ import annotations

from tensordict import TensorDictBase
from torchrl.data import Bounded, Composite
from torchrl.envs import EnvBase, Transform, TransformedEnv

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.observation import context_size, gt_feature_size, observation_parts

GT_FEATURES_KEY, CONTEXT_KEY = "gt_features", "context"


class PerGtObservation(Transform):
    """Writes ``gt_features`` [..., K, F] (each GT's x, y, task progress and, with ``observe_tasks``, C_k and D_k)
    and ``context`` [..., C] (the UAV's and the slot's features and, with ``observe_scenario``, the scenario's) from
    ``observation`` by ``observation_parts``, on reset and step, with their [0, 1] specs; ``observation`` stays."""

    def __init__(self, cfg: ScenarioConfig) -> None:
        super().__init__(in_keys=["observation"], out_keys=[GT_FEATURES_KEY, CONTEXT_KEY])
        self.cfg = cfg

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        cfg = self.cfg
        gts, context = observation_parts(next_tensordict["observation"], cfg.num_gts, cfg.observe_tasks,
                                         cfg.observe_scenario)
        return next_tensordict.set(GT_FEATURES_KEY, gts).set(CONTEXT_KEY, context)

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        return self._call(tensordict_reset)

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        flat = observation_spec["observation"]
        batch, cfg = flat.shape[:-1], self.cfg
        features = (cfg.num_gts, gt_feature_size(cfg.observe_tasks))
        observation_spec[GT_FEATURES_KEY] = Bounded(0.0, 1.0, shape=(*batch, *features), device=flat.device)
        observation_spec[CONTEXT_KEY] = Bounded(0.0, 1.0, shape=(*batch, context_size(cfg.observe_scenario)),
                                                device=flat.device)
        return observation_spec


def with_per_gt_observation(env: EnvBase) -> TransformedEnv:
    """``env`` (an RsmaMecEnv) with the ``PerGtObservation`` transform."""
    return TransformedEnv(env, PerGtObservation(env.config))
