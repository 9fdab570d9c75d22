"""What an agent's critic says, asked one way whatever the loss: SAC's C per-option critics and DQN's one give the
value of every option (``ActionValueCritics``), combined over the critics as the SAC loss combines them
(``CriticCombination``); PPO's critic gives a state value (``StateValueCritic``). Each agent builder hands its own."""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import torch
from tensordict import TensorDictBase
from torchrl.objectives import ClipPPOLoss, DiscreteSACLoss, DQNLoss

from rsma_torchrl.modules.pairwise import PairwiseLayout
from rsma_torchrl.objectives.configs import CRITIC_COMBINE


@dataclass(frozen=True)
class CriticCombination:
    """How a loss reads its critics: each critic's Q(s, a) from ``layout`` (``modules.pairwise``; per branch, or
    with pairs of options), then their 'min' or 'mean'."""

    layout: PairwiseLayout
    combine: str = "min"

    def __post_init__(self) -> None:
        if self.combine not in CRITIC_COMBINE:
            raise ValueError(f"critic combine {self.combine!r} is invalid: must be one of {CRITIC_COMBINE}")

    def combined(self, values: torch.Tensor) -> torch.Tensor:
        """The critics' values [C, ...] combined: their minimum or their mean."""
        return values.min(0).values if self.combine == "min" else values.mean(0)

    def chosen(self, values: torch.Tensor, action: torch.Tensor) -> torch.Tensor:
        """Each critic's Q(s, a) of the taken one-hot action [C, ...] from critic outputs [C, ..., outputs]."""
        return self.layout.joint_value(values, action)

    def expected(self, values: torch.Tensor, probs: torch.Tensor) -> torch.Tensor:
        """The critics' min or mean of E_pi Q(s, a) [...] (exact over the factorised policy ``probs``)."""
        return self.combined(self.layout.joint_value(values, probs))


class ActionValueCritics(ABC):
    """A loss's per-option critics, read through its parameters (``to_module``) without gradients, in float64 on
    the CPU (for analysis: ``analysis.diagnosis``)."""

    kind = "Q"

    def __init__(self, combination: CriticCombination) -> None:
        self.combination = combination

    @abstractmethod
    def outputs(self, observation: TensorDictBase) -> list[torch.Tensor]:
        """Each critic's outputs [B, outputs]."""

    def option_values(self, observation: TensorDictBase) -> torch.Tensor:
        """Each critic's outputs [C, B, outputs]: every option of every branch and, for a pairwise critic, its
        pairs' tables."""
        with torch.no_grad():
            return torch.stack(self.outputs(observation)).cpu().double()

    def action_value(self, observation: TensorDictBase, action: torch.Tensor) -> torch.Tensor:
        """Q(s, a) [B] of one-hot actions, the critics combined as the loss combines them."""
        options = self.option_values(observation)
        return self.combination.combined(self.combination.layout.joint_value(options, action.cpu()))

    def conditional_option_values(self, observation: TensorDictBase, onehot: torch.Tensor) -> torch.Tensor:
        """The combined value [B, outputs] of each option of each branch with the other branches at ``onehot``."""
        options = self.option_values(observation)
        return self.combination.combined(self.combination.layout.conditional_option_values(options, onehot))


class SacCritics(ActionValueCritics):
    """SAC's ``num_qvalue_nets`` critics, combined as its loss combines them."""

    def __init__(self, loss: DiscreteSACLoss, combination: CriticCombination) -> None:
        super().__init__(combination)
        self.loss = loss

    def outputs(self, observation: TensorDictBase) -> list[torch.Tensor]:
        loss, values = self.loss, []
        for i in range(loss.num_qvalue_nets):
            with loss.qvalue_network_params[i].to_module(loss.qvalue_network):
                values.append(loss.qvalue_network(observation.clone())["action_value"])
        return values


class DqnCritic(ActionValueCritics):
    """DQN's one value network (Q a per-branch sum)."""

    def __init__(self, loss: DQNLoss, nvec: tuple[int, ...]) -> None:
        super().__init__(CriticCombination(PairwiseLayout(tuple(nvec), "none")))
        self.loss = loss

    def outputs(self, observation: TensorDictBase) -> list[torch.Tensor]:
        loss = self.loss
        with loss.value_network_params.to_module(loss.value_network):
            return [loss.value_network(observation.clone())["action_value"]]


class StateValueCritic:
    """PPO's critic: a state value."""

    kind = "V"

    def __init__(self, loss: ClipPPOLoss) -> None:
        self.loss = loss

    def state_value(self, observation: TensorDictBase) -> torch.Tensor:
        """V(s) [B], in float64 on the CPU."""
        loss = self.loss
        with torch.no_grad(), loss.critic_network_params.to_module(loss.critic_network):
            return loss.critic_network(observation.clone())["state_value"].squeeze(-1).cpu().double()
