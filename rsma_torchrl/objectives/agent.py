"""What a recipe needs of an agent: its loss, policies, optimisers and target updater."""

from __future__ import annotations

from dataclasses import dataclass, field

import torch
from tensordict.nn import TensorDictModuleBase
from torchrl.objectives import LossModule
from torchrl.objectives.utils import TargetNetUpdater


@dataclass
class Agent:
    """A stock TorchRL loss with the modules around it.

    ``collect_policy`` explores (sampling, epsilon-greedy); ``eval_policy`` is run under
    ``ExplorationType.DETERMINISTIC`` for evaluation; ``optimizers`` maps a name to an optimiser
    over one part of ``loss`` (actor, critic, alpha, ...), so checkpoints can name them.
    """

    name: str
    loss: LossModule
    collect_policy: TensorDictModuleBase
    eval_policy: TensorDictModuleBase
    optimizers: dict[str, torch.optim.Optimizer]
    target_updater: TargetNetUpdater | None = None
    exploration: TensorDictModuleBase | None = None
    extras: dict = field(default_factory=dict)

    def step_optimizers(self, loss_td) -> dict[str, float]:
        """Backward the sum of every ``loss_*`` entry, step every optimiser; returns the scalars logged."""
        losses = {k: v for k, v in loss_td.items() if k.startswith("loss_")}
        total = sum(losses.values())
        for opt in self.optimizers.values():
            opt.zero_grad(set_to_none=True)
        total.backward()
        for opt in self.optimizers.values():
            opt.step()
        if self.target_updater is not None:
            self.target_updater.step()
        return {k: float(v.detach()) for k, v in loss_td.items() if v.numel() == 1}
