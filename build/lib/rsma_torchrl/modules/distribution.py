"""A product of independent categoricals over a concatenated one-hot (MultiOneHot) action.

torch.distributions has no factorised one-hot distribution whose ``.logits`` / ``.probs`` are
the concatenated per-branch values, which is the layout TorchRL's DiscreteSACLoss and its
one-hot critics read; this class provides exactly that.
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from torch.distributions import Categorical, Distribution, constraints


class NonFiniteLogitsError(ValueError):
    """Sampling from NaN / inf logits (the weights of the network producing them have diverged)."""


class FactorizedCategorical(Distribution):
    """Independent categoricals, one per branch of sizes ``nvec``, on concatenated logits [..., sum(nvec)].

    ``logits`` / ``probs`` are the concatenated branch log-softmax / softmax; ``log_prob(a)`` of a
    one-hot ``a`` is the sum of the branch log-probs, ``entropy()`` the sum of branch entropies,
    ``mode`` / ``deterministic_sample`` the per-branch argmax, as one-hots.
    """

    arg_constraints = {"logits": constraints.real_vector}
    has_rsample = False

    def __init__(self, logits: torch.Tensor, nvec: Sequence[int], validate_args: bool | None = None) -> None:
        self.nvec = tuple(int(n) for n in nvec)
        if logits.shape[-1] != sum(self.nvec):
            raise ValueError(f"logits have last dim {logits.shape[-1]}, expected sum(nvec)={sum(self.nvec)}")
        parts = logits.split(self.nvec, dim=-1)
        self._branch_logits = [p - p.logsumexp(-1, keepdim=True) for p in parts]
        self.logits = torch.cat(self._branch_logits, dim=-1)
        super().__init__(batch_shape=logits.shape[:-1], event_shape=logits.shape[-1:], validate_args=False)

    @property
    def probs(self) -> torch.Tensor:
        return self.logits.exp()

    def log_prob(self, value: torch.Tensor) -> torch.Tensor:
        return (value.to(self.logits.dtype) * self.logits).sum(-1)

    def entropy(self) -> torch.Tensor:
        return -(self.probs * self.logits).sum(-1)

    def _onehot(self, index: list[torch.Tensor]) -> torch.Tensor:
        parts = [torch.nn.functional.one_hot(i, n) for i, n in zip(index, self.nvec)]
        return torch.cat(parts, dim=-1).bool()

    @property
    def mode(self) -> torch.Tensor:
        return self._onehot([p.argmax(-1) for p in self._branch_logits])

    @property
    def deterministic_sample(self) -> torch.Tensor:
        return self.mode

    def sample(self, sample_shape: torch.Size | tuple = ()) -> torch.Tensor:
        """Per-branch samples as one-hots; NonFiniteLogitsError if any logit is NaN or inf."""
        finite = torch.isfinite(self.logits)
        if not bool(finite.all()):
            raise NonFiniteLogitsError(f"the policy's logits are not finite ({int((~finite).sum())} of "
                                       f"{finite.numel()} entries NaN or inf); its weights have diverged")
        return self._onehot([Categorical(logits=p).sample(torch.Size(sample_shape)) for p in self._branch_logits])
