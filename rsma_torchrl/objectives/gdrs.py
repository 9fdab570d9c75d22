"""GDRS: TorchRL's DiscreteSACLoss with the diffusion (or MLP) actor and per-option (or pairwise) critics."""

from __future__ import annotations

import math

import torch
from tensordict.nn import TensorDictParams
from torchrl.objectives import SoftUpdate
from torchrl.objectives.utils import distance_loss

from rsma_torchrl._torchrl_compat import DiscreteSACHooks
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.modules.diffusion import ChainNoise
from rsma_torchrl.modules.networks import option_values
from rsma_torchrl.modules.pairwise import PairwiseLayout
from rsma_torchrl.objectives.agent import Agent
from rsma_torchrl.objectives.configs import (
    ActorConfig,
    DiffusionActorConfig,
    OptimConfig,
    SacLossConfig,
)
from rsma_torchrl.objectives.critics import CriticCombination, SacCritics
from rsma_torchrl.objectives.evaluation_policy import EvaluationPolicy
from rsma_torchrl.objectives.policies import SATURATION_KEY, make_policy, with_chain_noise


class GdrsSACLoss(DiscreteSACHooks):
    """TorchRL's DiscreteSACLoss with GDRS's options, each an argument, none a subclass:

    - ``combination``: None keeps torchrl's critic path (Q as a per-branch sum, the minimum over critics per
      option); a ``CriticCombination`` replaces it in its three places (the target, the chosen value, the
      actor's expectation). Temperature, targets and TD(0) stay torchrl's.
    - ``member_temperatures`` P > 0: one learned temperature per member of a population (``log_alpha`` [P]), so
      member i's alpha scales its own log-probabilities and its loss term is its own.
    - the diffusion actor's saturation penalty: the loss's actor writes its chain's saturation term beside the
      logits, and ``actor_loss`` passes it on as ``loss_saturation`` (per sample).
    - ``prior_weight`` beta > 0: the actor's loss adds beta * KL(pi || pi_prior), pi_prior the actor's weights
      when ``hold_prior`` was called (a warm start's, after ``init=``), held as buffers of the loss.
    """

    def __init__(self, *args, combination: CriticCombination | None = None, member_temperatures: int = 0,
                 prior_weight: float = 0.0, **kwargs) -> None:
        super().__init__(*args, **kwargs)
        self.combination = combination
        self.prior_weight = prior_weight
        self.prior_params = None
        if member_temperatures:
            value = self.log_alpha.detach().expand(member_temperatures).clone()
            del self.log_alpha
            self.log_alpha = torch.nn.Parameter(value)

    def hold_prior(self) -> None:
        """Take the actor's weights now as pi_prior of the prior term (a no-op unless prior_weight > 0)."""
        if self.prior_weight > 0:
            self.prior_params = TensorDictParams(self.actor_network_params.detach().clone(), no_convert=True)

    def forward(self, tensordict):
        out = super().forward(tensordict)
        if "loss_saturation" in tensordict.keys():  # actor_loss's, beside torchrl's td_error
            out.set("loss_saturation", tensordict.get("loss_saturation").reshape(out.batch_size))
        return out

    def temperature(self) -> torch.Tensor:
        if self.log_alpha.dim() == 0:
            return super().temperature()
        with torch.no_grad():
            return self.log_alpha.exp()[:, None, None]

    def temperature_loss(self, log_prob: torch.Tensor) -> torch.Tensor:
        if self.log_alpha.dim() == 0:
            return super().temperature_loss(log_prob)
        return -self.log_alpha[:, None] * (log_prob + self.target_entropy)

    def _soft_value(self, values: torch.Tensor, probs: torch.Tensor) -> torch.Tensor:
        """The combination's E_pi Q minus alpha E_pi log pi, [...], of critic outputs [C, ..., outputs]."""
        log_prob = torch.log(torch.where(probs == 0, 1e-8, probs))
        return self.combination.expected(values, probs) - (self.temperature() * probs * log_prob).sum(-1)

    def target_value(self, tensordict):
        if self.combination is None:
            return super().target_value(tensordict)
        tensordict = tensordict.clone(False)
        with torch.no_grad():
            next_tensordict = tensordict.get("next").clone(False)
            with self.actor_network_params.to_module(self.actor_network, preserve_module_state=False):
                probs = self.actor_network.get_dist(next_tensordict).probs
            values = self.critic_values(next_tensordict, self.target_qvalue_network_params)
            next_value = self._soft_value(values, probs)
            tensordict.set(("next", self.value_estimator.tensor_keys.value), next_value.unsqueeze(-1))
            return self.value_estimator.value_estimate(tensordict).squeeze(-1)

    def qvalue_loss(self, tensordict):
        if self.combination is None:
            return super().qvalue_loss(tensordict)
        weights = self.priority_weight(tensordict)
        target_value = self.target_value(tensordict)
        values = self.critic_values(tensordict, self.qvalue_network_params)
        chosen = self.combination.chosen(values, tensordict.get(self.tensor_keys.action))
        loss = distance_loss(chosen, target_value.expand_as(chosen), loss_function=self.loss_function).sum(0)
        loss = self.reduce(loss, tensordict, weights)
        return loss, {"td_error": (chosen - target_value).abs().detach().max(0)[0]}

    def actor_loss(self, tensordict):
        """E_pi [alpha log pi - Q]: torchrl's with the critics' minimum per option, or the combination's; the
        actor's saturation term, where it writes one, goes back in ``tensordict`` as ``loss_saturation``."""
        weights = self.priority_weight(tensordict)
        actor_input = tensordict.clone(False)
        with self.actor_network_params.to_module(self.actor_network, preserve_module_state=False):
            dist = self.actor_network.get_dist(actor_input)
        probs, log_prob = dist.probs, dist.logits
        values = self.critic_values(tensordict, None, detached=True)
        if self.combination is None:
            loss = (probs * (self.temperature() * log_prob - values.min(0)[0])).sum(-1)
        else:
            loss = -self._soft_value(values, probs)
        if self.prior_weight > 0:
            if self.prior_params is None:
                raise RuntimeError("GdrsSACLoss with prior_weight > 0 has no prior: call hold_prior() after the "
                                   "actor's starting weights are loaded")
            with torch.no_grad(), self.prior_params.to_module(self.actor_network, preserve_module_state=False):
                prior = self.actor_network.get_dist(tensordict.clone(False)).logits
            loss = loss + self.prior_weight * (probs * (log_prob - prior)).sum(-1)
        if SATURATION_KEY in actor_input.keys():
            tensordict.set("loss_saturation", actor_input.get(SATURATION_KEY))
        return self.reduce(loss, tensordict, weights), {"log_prob": (log_prob * probs).sum(-1).detach()}


def loss_chain_noise(actor: ActorConfig) -> ChainNoise:
    """The noise the SAC loss runs the diffusion chain on: fresh, or with ``loss_noise`` 'fixed' the evaluation's."""
    fixed = isinstance(actor, DiffusionActorConfig) and actor.loss_noise == "fixed"
    return ChainNoise(actor.eval_seed if fixed else None)


def make_gdrs(env: RsmaMecEnv, actor: ActorConfig = DiffusionActorConfig(), loss: SacLossConfig = SacLossConfig(),
              optim: OptimConfig = OptimConfig(), mish: str = "torch", population: int = 1, chain: str = "autograd"
              ) -> Agent:
    """Discrete SAC on the factorised action (docs/system_model.md section 6): ``GdrsSACLoss`` with the
    diffusion (or MLP) actor of ``objectives.policies.make_policy``, ``num_critics`` per-option critics
    (``modules.networks.option_values``, with ``critic_pairs`` their pair tables) and a fixed or learned
    temperature; each option is documented in docs/options.md. Collection runs the chain on fresh noise, the loss
    on fresh noise or (``loss_noise`` 'fixed') the evaluation noise, evaluation on the noise seeded
    ``actor.eval_seed``; the three share the chain's parameters. ``chain`` 'fused' runs the diffusion chain by
    ``modules.fused_chain``."""
    policy = make_policy(env, actor, mish=mish, population=population, chain=chain)
    diffusion = isinstance(actor, DiffusionActorConfig)
    loss_actor = with_chain_noise(env, policy, loss_chain_noise(actor),
                                  saturation=diffusion and actor.saturation_penalty > 0)
    nvec = env.action_branches.nvec
    critic = option_values(env.observation_spec["observation"].shape[-1], nvec, mish=mish, population=population,
                           pairs=loss.critic_pairs).to(env.device)
    max_entropy = sum(math.log(n) for n in nvec)
    combination = CriticCombination(PairwiseLayout(nvec, loss.critic_pairs), loss.critic_combine)
    # torchrl's own critic path where it computes the same: the per-option minimum of a per-branch sum (the paper's)
    torchrl_path = loss.critic_pairs == "none" and (loss.critic_combine == "min" or loss.num_critics == 1)
    sac = GdrsSACLoss(
        loss_actor,
        critic,
        action_space=env.action_spec_unbatched,
        num_qvalue_nets=loss.num_critics,
        loss_function="l2",
        alpha_init=loss.alpha,
        fixed_alpha=not loss.learn_alpha,
        target_entropy=loss.target_entropy_fraction * max_entropy,
        delay_qvalue=True,
        reduction="none",
        scalar_output_mode="non_tensor",
        combination=None if torchrl_path else combination,
        member_temperatures=population if loss.learn_alpha and population > 1 else 0,
        prior_weight=loss.prior_weight,
    )
    sac.make_value_estimator(gamma=optim.gamma)
    optimizers = {
        "actor": torch.optim.Adam(sac.actor_network_params.flatten_keys().values(), lr=optim.lr_actor),
        "critic": torch.optim.Adam(sac.qvalue_network_params.flatten_keys().values(), lr=optim.lr_critic),
    }
    if loss.learn_alpha:
        optimizers["alpha"] = torch.optim.Adam([sac.log_alpha], lr=loss.lr_alpha)
    evaluation = EvaluationPolicy(env, policy, noise_seed=actor.eval_seed if diffusion else 0)
    return Agent(f"gdrs-{actor.name}", sac, policy, evaluation, optimizers, SoftUpdate(sac, tau=loss.tau),
                 population=population, actor_delay=optim.actor_delay, critic=SacCritics(sac, combination))
