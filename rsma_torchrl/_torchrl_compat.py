"""The one place this package touches torchrl's private members; ``tests/test_torchrl_compat.py`` checks each.

torchrl (0.14 and 0.15, the pinned range) has no public API for these: the collector's carrier (the tensordict its next
step starts from) and trajectory-id pool, which an exact resume must restore; the n-step transform's window
of held-back steps; and the parts of DiscreteSACLoss a subclass with another critic layout or temperature
needs (its vmapped critics, their detached parameters, its temperature and temperature loss, its priority
weights and reduction). A torchrl release that moves any of them fails that test, naming the member.
"""

from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.collectors import Collector
from torchrl.envs.transforms import MultiStepTransform
from torchrl.objectives import DiscreteSACLoss

# (owner, member) of every private member used below, for the test
PRIVATE_MEMBERS = (
    (Collector, "_carrier"), (Collector, "_traj_pool"), (MultiStepTransform, "_buffer"),
    (MultiStepTransform, "_inv_call"), (DiscreteSACLoss, "_vmap_qnetworkN0"),
    (DiscreteSACLoss, "_cached_detached_qvalue_params"), (DiscreteSACLoss, "_alpha"),
    (DiscreteSACLoss, "_alpha_loss"), (DiscreteSACLoss, "_maybe_get_priority_weight"),
    (DiscreteSACLoss, "_reduce_loss"), (DiscreteSACLoss, "_compute_target"),
)


def collector_carrier(collector: Collector) -> TensorDictBase:
    """The tensordict the collector's next step starts from."""
    return collector._carrier


def set_collector_carrier(collector: Collector, carrier: dict) -> None:
    collector._carrier = TensorDict(carrier, batch_size=collector._carrier.batch_size)


def collector_trajectory_pool(collector: Collector):
    """The pool that numbers the collector's trajectories (``track_traj_ids``)."""
    return collector._traj_pool


def multistep_window(transform: MultiStepTransform) -> TensorDictBase | None:
    """The last n steps the n-step transform holds back (None before the first)."""
    return transform._buffer


def set_multistep_window(transform: MultiStepTransform, window: TensorDictBase) -> None:
    transform._buffer = window


class MultiStepHooks(MultiStepTransform):
    """MultiStepTransform whose replay-side transform of a batch of steps is the overridable ``transform_steps``."""

    def _inv_call(self, tensordict: TensorDictBase) -> TensorDictBase | None:
        return self.transform_steps(tensordict)

    def transform_steps(self, tensordict: TensorDictBase) -> TensorDictBase | None:
        """torchrl's n-step transform of the batch (None while the window fills)."""
        return MultiStepTransform._inv_call(self, tensordict)


class DiscreteSACHooks(DiscreteSACLoss):
    """DiscreteSACLoss with the members its subclasses use under public names, and its temperature hooks
    (``temperature``, ``temperature_loss``) overridable by name."""

    def critic_values(self, tensordict: TensorDictBase, params, detached: bool = False) -> torch.Tensor:
        """Every critic's action values [C, ..., outputs] under ``params`` (the online, target or, ``detached``,
        the online critics' detached parameters)."""
        params = self._cached_detached_qvalue_params if detached else params
        inputs = tensordict.select(*self.qvalue_network.in_keys, strict=False)
        return self._vmap_qnetworkN0(inputs, params).get(self.tensor_keys.action_value)

    def target_value(self, tensordict: TensorDictBase) -> torch.Tensor:
        """The critics' TD target of a batch (torchrl's by default)."""
        return DiscreteSACLoss._compute_target(self, tensordict)

    def priority_weight(self, tensordict: TensorDictBase):
        return self._maybe_get_priority_weight(tensordict)

    def reduce(self, loss: torch.Tensor, tensordict: TensorDictBase, weights) -> torch.Tensor:
        return self._reduce_loss(loss, tensordict=tensordict, weights=weights)

    def temperature(self) -> torch.Tensor:
        """alpha, without gradient (torchrl's scalar by default)."""
        return DiscreteSACLoss._alpha.fget(self)

    def temperature_loss(self, log_prob: torch.Tensor) -> torch.Tensor:
        return DiscreteSACLoss._alpha_loss(self, log_prob)

    @property
    def _alpha(self) -> torch.Tensor:
        return self.temperature()

    def _alpha_loss(self, log_prob: torch.Tensor) -> torch.Tensor:
        return self.temperature_loss(log_prob)
