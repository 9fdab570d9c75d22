"""Population-batched layers: P independent networks whose parameters are stacked, evaluated in one call.

Every network input is member-major: its first dim is P (a loss batch [P, B, ...]) or P * n (an env
batch [P * n, ...] of n copies per member, or a collector batch [P * n, T, ...]), and member i owns the
i-th block of it. A ``PopulationLinear`` stores weights [P, out, in] and biases [P, out] and evaluates all
P members with one batched matmul, so the per-kernel overhead of small networks is paid once for the
population. torchrl's ``MultiAgentMLP(share_params=False)`` does the same for agents of one env; it
expects an agent dim next to the features, where these layers read the population off the batch's
first dim, which is what lets TorchRL's stock losses run on population batches unchanged.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import torch
import torch.nn.functional as F
from torch import nn


def member_blocks(x: torch.Tensor, population: int) -> torch.Tensor:
    """[P * n, ..., F] (member-major) -> [P, n * ..., F]: each member's rows, in order."""
    if x.dim() < 2 or x.shape[0] % population:
        raise ValueError(f"a population input has shape {tuple(x.shape)}: its first dim must be a multiple of "
                         f"population={population} (member-major blocks) and it needs a feature dim")
    return x.reshape(population, -1, x.shape[-1])


def linear(x: torch.Tensor, weight: torch.Tensor, bias: torch.Tensor | None = None) -> torch.Tensor:
    """``F.linear`` for one network (weight [out, in]) or a population (weight [P, out, in], x [P, m, in])."""
    if weight.dim() == 2:
        return F.linear(x, weight, bias)
    if bias is None:
        return torch.bmm(x, weight.transpose(1, 2))
    return torch.baddbmm(bias.unsqueeze(1), x, weight.transpose(1, 2))


class PopulationLinear(nn.Module):
    """P independent ``nn.Linear(in_features, out_features)``, each initialised as torch initialises one;
    the input is [P, m, in_features]."""

    def __init__(self, in_features: int, out_features: int, population: int) -> None:
        super().__init__()
        self.in_features, self.out_features, self.population = in_features, out_features, population
        self.weight = nn.Parameter(torch.empty(population, out_features, in_features))
        self.bias = nn.Parameter(torch.empty(population, out_features))
        bound = 1 / math.sqrt(in_features)
        for member in range(population):
            nn.init.kaiming_uniform_(self.weight.data[member], a=math.sqrt(5))
        nn.init.uniform_(self.bias, -bound, bound)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return linear(x, self.weight, self.bias)

    def extra_repr(self) -> str:
        return f"in_features={self.in_features}, out_features={self.out_features}, population={self.population}"


def linear_layer(in_features: int, out_features: int, population: int = 1) -> nn.Module:
    """``nn.Linear`` for one network, ``PopulationLinear`` for a population of them."""
    if population == 1:
        return nn.Linear(in_features, out_features)
    return PopulationLinear(in_features, out_features, population)


class PopulationMLP(nn.Sequential):
    """P MLPs laid out as torchrl's ``MLP`` (Linear, activation, ..., Linear: the same parameter names), on
    member-major inputs of any batch shape."""

    def __init__(self, in_features: int, out_features: int, num_cells: Sequence[int], activation_class: type,
                 population: int) -> None:
        sizes = [in_features, *num_cells, out_features]
        layers: list[nn.Module] = []
        for i, (a, b) in enumerate(zip(sizes[:-1], sizes[1:])):
            layers.append(PopulationLinear(a, b, population))
            if i < len(sizes) - 2:
                layers.append(activation_class())
        super().__init__(*layers)
        self.population = population

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return super().forward(member_blocks(x, self.population)).reshape(*x.shape[:-1], -1)


def population_dim(name: str, population_shape: torch.Size, member_shape: torch.Size, population: int) -> int:
    """Where the population dim sits in a stacked parameter (or its optimiser moment) named ``name``.

    A PopulationLinear's weight is [P, out, in] and its bias [P, out]; a loss may stack several copies in
    front (DiscreteSACLoss's twin critics: [2, P, out, in]), so the dim is counted from the back.
    """
    own = min(2 if name.endswith("weight") else 1, len(member_shape))  # a member's scalar (log_alpha) owns none
    dim = len(population_shape) - 1 - own
    ok = (dim >= 0 and population_shape[dim] == population
          and population_shape[:dim] + population_shape[dim + 1:] == member_shape)
    if not ok:
        raise ValueError(f"{name}: shape {tuple(population_shape)} is not a population of {population} "
                         f"stacked on {tuple(member_shape)}")
    return dim


def member_state_dict(population_state: dict[str, torch.Tensor], member_state: dict[str, torch.Tensor],
                      member: int, population: int) -> dict[str, torch.Tensor]:
    """Member ``member``'s share of a population's state dict, in the layout of ``member_state`` (the state
    dict of the same network built for one member): stacked tensors are sliced, shared ones copied."""
    out = {}
    for name, reference in member_state.items():
        value = population_state[name]
        if value.shape == reference.shape:
            out[name] = value.clone()
        else:
            out[name] = value.select(population_dim(name, value.shape, reference.shape, population), member).clone()
    return out


def with_member_state(population_state: dict[str, torch.Tensor], member_state: dict[str, torch.Tensor],
                      member: int, population: int) -> dict[str, torch.Tensor]:
    """The inverse of ``member_state_dict``: a copy of ``population_state`` whose member ``member`` holds
    ``member_state``; the tensors the members share are left as they are."""
    out = dict(population_state)
    for name, value in member_state.items():
        stacked = population_state[name]
        if stacked.shape != value.shape:
            stacked = stacked.clone()
            stacked.select(population_dim(name, stacked.shape, value.shape, population), member).copy_(value)
            out[name] = stacked
    return out


@torch.no_grad()
def clip_grad_norm_per_member(parameters: Iterable[torch.Tensor], max_norm: float, population: int) -> None:
    """``clip_grad_norm_`` for each member on its own: member i's gradient (its slice, dim 0, of every
    stacked parameter) is scaled to norm at most ``max_norm``, never by the norm of another member."""
    grads = [p.grad for p in parameters if p.grad is not None]
    for grad in grads:
        if grad.shape[0] != population:
            raise ValueError(f"a parameter of shape {tuple(grad.shape)} is not stacked over population={population}")
    squares = torch.stack([g.reshape(population, -1).pow(2).sum(1) for g in grads]).sum(0)
    scale = (max_norm / (squares.sqrt() + 1e-6)).clamp(max=1.0)
    for grad in grads:
        grad.mul_(scale.reshape(population, *([1] * (grad.dim() - 1))))
