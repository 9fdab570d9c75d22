"""What a recipe needs of an agent: its loss, policies, optimisers and target updater."""

from __future__ import annotations

from dataclasses import dataclass, field

import torch
from tensordict import NonTensorData
from tensordict.nn import TensorDictModuleBase
from torchrl.objectives import LossModule
from torchrl.objectives.utils import TargetNetUpdater

from rsma_torchrl.modules.population import clip_grad_norm_per_member
from rsma_torchrl.objectives.critics import ActionValueCritics, StateValueCritic
from rsma_torchrl.objectives.evaluation_policy import EvaluationPolicy


class TrainingDivergedError(ValueError):
    """Training produced non-finite losses or policy outputs (typically a far too large learning rate)."""


@dataclass
class Agent:
    """A stock TorchRL loss with the modules around it.

    ``collect_policy`` explores (sampling, epsilon-greedy); ``evaluation`` holds the policies run under
    ``ExplorationType.DETERMINISTIC`` for evaluation (``objectives.evaluation_policy``); ``optimizers`` maps a
    name to an optimiser over one part of ``loss`` (actor, critic, alpha, ...), so checkpoints can name them.
    ``population`` is the number of independent members whose networks are stacked
    (``modules.population``); the loss runs with ``reduction='none'`` on [P, B] batches.
    """

    name: str
    loss: LossModule
    collect_policy: TensorDictModuleBase
    evaluation: EvaluationPolicy
    optimizers: dict[str, torch.optim.Optimizer]
    target_updater: TargetNetUpdater | None = None
    exploration: TensorDictModuleBase | None = None
    extras: dict = field(default_factory=dict)
    population: int = 1
    actor_delay: int = 0  # gradient steps in which the "actor" optimiser does not step (optim.actor_delay)
    critic: ActionValueCritics | StateValueCritic | None = None  # what its critic says of states and actions

    @property
    def eval_policy(self) -> TensorDictModuleBase:
        """The policy an evaluation acts with (the weight average's, where there is one)."""
        return self.evaluation.policy

    @property
    def online_eval_policy(self) -> TensorDictModuleBase | None:
        """With a weight average, the policy of the trained weights; else None."""
        return self.evaluation.online

    @property
    def replay_left_out(self) -> list:
        """The collect policy's outputs besides the action (the logits, DQN's action values): every loss
        recomputes them from the observation, so the replay rows leave them out (most of a row's bytes)."""
        return [key for key in self.collect_policy.out_keys if key != "action"]

    def weights(self) -> dict[str, dict]:
        """What evaluating the agent needs: the loss module's state (networks, targets, temperature) and, with
        one, the weight average's (``policy_average``)."""
        average = self.evaluation.state_dict()
        return {"loss": self.loss.state_dict(), **({} if average is None else {"policy_average": average})}

    def load_weights(self, weights: dict[str, dict]) -> None:
        self.loss.load_state_dict(weights["loss"])
        self.evaluation.load_state_dict(weights.get("policy_average"))

    def state_dict(self) -> dict:
        """The weights, every optimiser and the exploration state."""
        return {
            **self.weights(),
            "optimizers": {name: opt.state_dict() for name, opt in self.optimizers.items()},
            "exploration": self.exploration.state_dict() if self.exploration is not None else None,
        }

    def load_state_dict(self, state: dict) -> None:
        self.load_weights(state)
        for name, opt in self.optimizers.items():
            opt.load_state_dict(state["optimizers"][name])
        if self.exploration is not None:
            self.exploration.load_state_dict(state["exploration"])

    def step_optimizers(self, loss_td, max_grad_norm: float | None = None, update: int | None = None
                        ) -> list[dict[str, float]]:
        """Backward the members' losses, clip each member's gradient norm if asked, step every optimiser and
        the target updater, then the evaluation's weight average; returns each member's scalars, for logging. In
        the first ``actor_delay`` updates the actor's optimiser does not step (its gradient is dropped).

        The loss terms (``loss``/``loss_*``) are per sample, [P, B]: member i's loss is the mean of its row,
        and the backward runs on the sum over members, so each member's gradient is exactly that of its
        own loss (a mean over P * B would scale it by 1 / P, which Adam's eps would then feel). The
        loss's other scalars are reported where they are one per member: all of them for a single agent,
        a learned temperature per member for a population (SAC's entropy and PPO's KL are means over the
        whole batch). A non-finite loss term stops training with
        TrainingDivergedError naming the term and ``update`` (the number of this gradient step), before
        it can spread into the weights.
        """
        population = self.population
        terms = {k: v.reshape(population, -1).mean(-1) for k, v in loss_td.items()
                 if k == "loss" or k.startswith("loss_")}
        finite = torch.stack([torch.isfinite(v).all() for v in terms.values()])
        if not bool(finite.all()):
            bad = {k: v.detach().float().tolist() for k, v in terms.items() if not bool(torch.isfinite(v).all())}
            raise TrainingDivergedError(f"training diverged at update {update}: non-finite loss term(s) {bad} "
                                        "(one value per member); lower the learning rates (optim.lr_actor, "
                                        "optim.lr_critic)")
        total = sum(v.sum() for v in terms.values())
        for opt in self.optimizers.values():
            opt.zero_grad(set_to_none=True)
        total.backward()
        if max_grad_norm is not None:
            if population == 1:
                torch.nn.utils.clip_grad_norm_(list(self.loss.parameters()), max_grad_norm)
            else:
                clip_grad_norm_per_member(self.loss.parameters(), max_grad_norm, population)
        for name, opt in self.optimizers.items():
            if name != "actor" or update is None or update > self.actor_delay:
                opt.step()
        if self.target_updater is not None:
            self.target_updater.step()
        self.evaluation.update()
        values = torch.stack(list(terms.values())).detach().tolist()
        members = [{k: column[i] for k, column in zip(terms, values)} for i in range(population)]
        for key, value in loss_td.items():
            if key not in terms and (population == 1 or key == "alpha"):  # a population: alpha is per member
                value = torch.as_tensor(value.data if isinstance(value, NonTensorData) else value).detach()
                if value.numel() == population:
                    for member, item in zip(members, value.flatten().tolist()):
                        member[key] = item
        return members
