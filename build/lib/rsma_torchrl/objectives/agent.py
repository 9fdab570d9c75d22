"""What a recipe needs of an agent: its loss, policies, optimisers and target updater."""

from __future__ import annotations

from dataclasses import dataclass, field

import torch
from tensordict.nn import TensorDictModuleBase
from torchrl.objectives import LossModule
from torchrl.objectives.utils import TargetNetUpdater


class TrainingDivergedError(ValueError):
    """Training produced non-finite losses or policy outputs (typically a far too large learning rate)."""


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

    def state_dict(self) -> dict:
        """The loss module (networks, targets, temperature), every optimiser and the exploration state."""
        return {
            "loss": self.loss.state_dict(),
            "optimizers": {name: opt.state_dict() for name, opt in self.optimizers.items()},
            "exploration": self.exploration.state_dict() if self.exploration is not None else None,
        }

    def load_state_dict(self, state: dict) -> None:
        self.loss.load_state_dict(state["loss"])
        for name, opt in self.optimizers.items():
            opt.load_state_dict(state["optimizers"][name])
        if self.exploration is not None:
            self.exploration.load_state_dict(state["exploration"])

    def step_optimizers(self, loss_td, max_grad_norm: float | None = None, update: int | None = None
                        ) -> dict[str, float]:
        """Backward the sum of the ``loss``/``loss_*`` entries, clip the gradient norm if asked, step every
        optimiser and the target updater; returns the scalar entries, for logging.

        A non-finite loss term stops training with TrainingDivergedError naming the term and ``update``
        (the number of this gradient step), before it can spread into the weights.
        """
        terms = {k: v for k, v in loss_td.items() if k == "loss" or k.startswith("loss_")}
        finite = torch.stack([torch.isfinite(v).all() for v in terms.values()])
        if not bool(finite.all()):
            bad = {k: float(v.detach().float().mean()) for k, v in terms.items() if not bool(torch.isfinite(v).all())}
            raise TrainingDivergedError(f"training diverged at update {update}: non-finite loss term(s) {bad}; "
                                        "lower the learning rates (optim.lr_actor, optim.lr_critic)")
        total = sum(terms.values())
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
