"""A permutation-equivariant actor over the ground terminals: one network for any number of them.

Each GT's features (its position, its position relative to the UAV, its task progress, and where observed its task
C_k, D_k) are embedded by one shared network together with the context (the UAV's and the slot's features, and
where observed the scenario's B, f_u, f_gt, P_max, r_min); the embeddings' mean, with the context, is the pooled
state. The motion's branches (move, altitude, duration) read the
pooled state; each GT's offloading and power branches read that GT's embedding beside it. Relabelling the GTs
permutes the per-GT logits the same way and leaves the motion's unchanged, and no weight's shape depends on K, so
weights trained at one K act at another (mean pooling, as the size-generalising set and graph networks of power
allocation use).
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from torch import nn
from torchrl.modules import MLP

from rsma_torchrl.envs.observation import context_size, gt_feature_size, num_gts_of, observation_parts
from rsma_torchrl.modules.activations import mish_class


class SetLogits(nn.Module):
    """The flat observation (``envs.observation``) of any K -> the factorised action's logits (motion branches
    ``motion_nvec``, then each GT's offload options, then each GT's power options, as ``ActionBranches`` orders
    them); K is read off the observation's size."""

    def __init__(self, observe_tasks: bool, motion_nvec: Sequence[int], n_offload: int, n_power: int,
                 width: int = 128, mish: str = "torch", observe_scenario: bool = False) -> None:
        super().__init__()
        self.observe_tasks, self.observe_scenario = observe_tasks, observe_scenario
        self.motion_nvec, self.n_offload, self.n_power = tuple(motion_nvec), n_offload, n_power
        activation = mish_class(mish)
        context = context_size(observe_scenario)
        gt_in = gt_feature_size(observe_tasks) + 2 + context  # + the GT's position relative to the UAV
        self.embed = MLP(in_features=gt_in, out_features=width, num_cells=[width], activation_class=activation,
                         activate_last_layer=True)
        self.pool = MLP(in_features=width + context, out_features=width, num_cells=[width],
                        activation_class=activation, activate_last_layer=True)
        self.motion = MLP(in_features=width, out_features=sum(self.motion_nvec), num_cells=[width],
                          activation_class=activation)
        self.per_gt = MLP(in_features=2 * width, out_features=n_offload + n_power, num_cells=[width],
                          activation_class=activation)

    def forward(self, observation: torch.Tensor) -> torch.Tensor:
        num_gts = num_gts_of(observation.shape[-1], self.observe_tasks, self.observe_scenario)
        gts, context = observation_parts(observation, num_gts, self.observe_tasks, self.observe_scenario)
        relative = gts[..., :2] - context[..., None, :2]  # both in area units
        shared = context[..., None, :].expand(*gts.shape[:-1], context.shape[-1])
        embedded = self.embed(torch.cat([gts, relative, shared], dim=-1))  # [..., K, W]
        pooled = self.pool(torch.cat([embedded.mean(-2), context], dim=-1))  # [..., W]
        own = self.per_gt(torch.cat([embedded, pooled[..., None, :].expand_as(embedded)], dim=-1))  # [..., K, O + P]
        offload, power = own[..., :self.n_offload], own[..., self.n_offload:]
        return torch.cat([self.motion(pooled), offload.flatten(-2), power.flatten(-2)], dim=-1)
