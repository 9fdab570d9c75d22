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

    def step_optimizers(self, loss_td, max_grad_norm: float | None = None) -> dict[str, float]:
        """Backward the sum of the ``loss``/``loss_*`` entries, clip the gradient norm if asked, step every
        optimiser and the target updater; returns the scalar entries, for logging."""
        total = sum(v for k, v in loss_td.items() if k == "loss" or k.startswith("loss_"))
        for opt in self.optimizers.values():
            opt.zero_grad(set_to_none=True)
        total.backward()
        if max_grad_norm is not None:
            torch.nn.utils.clip_grad_norm_(list(self.loss.parameters()), max_grad_norm)
        for opt in self.optimizers.values():
            opt.step()
        if self.target_updater is not None:
            self.target_updater.step()
        return {k: float(v.detach()) for k, v in loss_td.items() if v.numel() == 1}
