"""The greedy Q-value actor's last step, with ties broken: one option per branch, always."""

from __future__ import annotations

import torch
from torchrl.modules import QValueModule


class FirstMaxQValueModule(QValueModule):
    """``QValueModule`` whose one-hot action takes the first of the maximal options of each branch.

    torchrl 0.14's one-hot is ``value == value.max()``, which sets every option that ties for the maximum:
    an exact float32 tie of two options' Q-values (it came in episode 124 of a 5-member DQNRS population on
    the default scenario) gives a two-hot branch, which the env refuses, and a chosen value (the DQN target)
    counted twice. Without a tie the action is torchrl's.
    """

    @staticmethod
    def _one_hot(value: torch.Tensor) -> torch.Tensor:
        return torch.nn.functional.one_hot(value.argmax(dim=-1), value.shape[-1])
