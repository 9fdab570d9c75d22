"""MLP networks over the flat observation: policy logits, per-option critics, state value, Q-network."""

from __future__ import annotations

from collections.abc import Sequence

import torch
from tensordict.nn import TensorDictModule
from torch import nn
from torchrl.modules import MLP

from rsma_torchrl.modules.activations import mish_class
from rsma_torchrl.modules.pairwise import critic_outputs
from rsma_torchrl.modules.population import PopulationMLP


def mlp(in_dim: int, out_dim: int, hidden: Sequence[int] = (256, 256), mish: str = "torch", population: int = 1
        ) -> nn.Module:
    """Mish MLP, the activation of the paper's denoiser, used for every plain network here.

    ``mish``: 'fast' (the closed form of ``modules.activations``) or 'torch' (``nn.Mish``), the same function.
    ``population`` > 1 stacks that many independent MLPs (``modules.population``) on member-major inputs.
    """
    if population > 1:
        return PopulationMLP(in_dim, out_dim, list(hidden), mish_class(mish), population)
    return MLP(in_features=in_dim, out_features=out_dim, num_cells=list(hidden), activation_class=mish_class(mish))


class SoftBound(nn.Module):
    """x -> c tanh(x / c): logits kept inside (-c, c), the identity near 0 (the MLP actor's ``logit_bound``)."""

    def __init__(self, bound: float) -> None:
        super().__init__()
        if not bound > 0:
            raise ValueError(f"logit_bound={bound} is invalid: must be null or a number > 0")
        self.bound = bound

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.bound * torch.tanh(x / self.bound)


def mlp_logits(obs_dim: int, nvec: Sequence[int], hidden: Sequence[int] = (256, 256), mish: str = "torch",
               population: int = 1, logit_bound: float | None = None) -> TensorDictModule:
    """observation -> concatenated branch logits (the PPORS policy and the MLP-actor ablation), bounded
    to (-logit_bound, logit_bound) by ``SoftBound`` when one is given."""
    net = mlp(obs_dim, sum(nvec), hidden, mish, population)
    if logit_bound is not None:
        net = nn.Sequential(net, SoftBound(logit_bound))
    return TensorDictModule(net, in_keys=["observation"], out_keys=["logits"])


def option_values(obs_dim: int, nvec: Sequence[int], hidden: Sequence[int] = (256, 256), mish: str = "torch",
                  population: int = 1, pairs: str = "none") -> TensorDictModule:
    """observation -> one value per option of every branch, ``action_value`` [..., sum(nvec)].

    Q(s, a) = sum over branches of the chosen options' values: the SAC critic and the DQN Q-net. With
    ``pairs`` other than 'none' the outputs also hold a table of values for each interacting pair of branches
    (``modules.pairwise``), whose chosen cells Q adds.
    """
    return TensorDictModule(mlp(obs_dim, critic_outputs(nvec, pairs), hidden, mish, population),
                            in_keys=["observation"], out_keys=["action_value"])


def state_value(obs_dim: int, hidden: Sequence[int] = (256, 256), mish: str = "torch", population: int = 1
                ) -> TensorDictModule:
    """observation -> ``state_value`` [..., 1], the PPO critic."""
    return TensorDictModule(mlp(obs_dim, 1, hidden, mish, population), in_keys=["observation"],
                            out_keys=["state_value"])
