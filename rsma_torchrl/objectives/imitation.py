"""Behaviour cloning of the factorised action: the negative log-likelihood of an expert's action under the policy."""

from __future__ import annotations

from tensordict import TensorDict, TensorDictBase
from torchrl.modules import ProbabilisticActor
from torchrl.objectives import LossModule

REDUCTIONS = ("none", "mean", "sum")


class FactorizedBCLoss(LossModule):
    """loss_bc = -log pi(a* | s) of the expert's one-hot action a* (``action``): the policy's distribution is the
    product of its branches' categoricals, so this is the sum of every branch's cross-entropy."""

    def __init__(self, actor_network: ProbabilisticActor, reduction: str = "mean") -> None:
        super().__init__()
        if reduction not in REDUCTIONS:
            raise ValueError(f"reduction={reduction!r} is invalid: must be one of {REDUCTIONS}")
        self.actor_network = actor_network
        self.reduction = reduction

    def forward(self, tensordict: TensorDictBase) -> TensorDict:
        loss = -self.actor_network.get_dist(tensordict).log_prob(tensordict["action"])
        if self.reduction != "none":
            loss = loss.mean() if self.reduction == "mean" else loss.sum()
        return TensorDict({"loss_bc": loss}, [])
