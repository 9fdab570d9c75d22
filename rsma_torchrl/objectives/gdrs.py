"""GDRS: TorchRL's DiscreteSACLoss with the diffusion (or MLP) actor and per-option (or pairwise) critics."""

from __future__ import annotations

import math

import torch
from torch.optim.swa_utils import AveragedModel, get_ema_multi_avg_fn
from torchrl.envs.utils import ExplorationType
from torchrl.objectives import SoftUpdate
from torchrl.objectives.utils import distance_loss

from rsma_torchrl._torchrl_compat import DiscreteSACHooks
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.modules.diffusion import BETA_MAX, BETA_MIN, DENOISING_STEPS, ReverseDiffusion
from rsma_torchrl.modules.networks import option_values
from rsma_torchrl.modules.pairwise import PairwiseLayout
from rsma_torchrl.objectives.agent import Agent
from rsma_torchrl.objectives.policies import make_policy, noise_marginal_policy

# how SAC's critics combine in the targets and the actor's loss: torchrl's minimum, or their average
CRITIC_COMBINE = ("min", "mean")


class SaturationPenaltySACLoss(DiscreteSACHooks):
    """DiscreteSACLoss plus ``loss_saturation``, per sample, when the diffusion actor has a saturation penalty.

    torchrl's loss has no place for a regulariser of the actor's network, so this adds the penalty that the
    chain's pass in ``actor_loss`` (the last one with gradients; the targets' runs without) left in its
    ``saturation_loss`` (``modules.diffusion.ReverseDiffusion``); with no penalty the output is torchrl's.
    """

    def forward(self, tensordict):
        out = super().forward(tensordict)
        for chain in self.actor_network.modules():
            if isinstance(chain, ReverseDiffusion) and chain.saturation_loss is not None:
                out.set("loss_saturation", chain.saturation_loss.reshape(out.batch_size))
        return out


class MemberTemperatureSACLoss(SaturationPenaltySACLoss):
    """DiscreteSACLoss with one learned temperature per member of a population: ``log_alpha`` [P].

    torchrl's loss learns one scalar, which the members would share; here member i's alpha scales member i's
    [B, options] log-probabilities and its loss term -log_alpha_i (log pi_i + target entropy) is member
    i's own, so each temperature follows its own member's entropy.
    """

    def stack_temperature(self, population: int) -> None:
        value = self.log_alpha.detach().expand(population).clone()
        del self.log_alpha
        self.log_alpha = torch.nn.Parameter(value)

    def temperature(self) -> torch.Tensor:
        with torch.no_grad():
            return self.log_alpha.exp()[:, None, None]

    def temperature_loss(self, log_prob: torch.Tensor) -> torch.Tensor:
        return -self.log_alpha[:, None] * (log_prob + self.target_entropy)


class PairwiseCriticSACLoss(SaturationPenaltySACLoss):
    """DiscreteSACLoss whose critics may see the joint action, Q(s, a) with a value for each pair of options of
    interacting branches (``modules.pairwise``; ``layout`` says which pairs and where their tables lie in the
    critics' outputs), and whose critics may be averaged instead of taking their minimum.

    torchrl's loss reads Q(s, a) as a sum of per-option values in its three places (the target's expectation,
    the critic's chosen value, the actor's expectation), and takes the minimum over critics per option; so
    these three are overridden with the layout's ``joint_value`` (exact over the factorised policy; for the
    layout without pairs, the per-branch sum) and ``combine``: 'min', the minimum over critics of the
    expectation (there is no per-option value to take it of), or 'mean', their average, an ensemble without
    the minimum's pessimism. Everything else (temperature, targets, TD(0)) is torchrl's.
    """

    def __init__(self, *args, layout: PairwiseLayout, combine: str = "min", **kwargs) -> None:
        super().__init__(*args, **kwargs)
        if combine not in CRITIC_COMBINE:
            raise ValueError(f"critic combine {combine!r} is invalid: must be one of {CRITIC_COMBINE}")
        self.layout = layout
        self.combine = combine

    def _soft_value(self, values: torch.Tensor, probs: torch.Tensor) -> torch.Tensor:
        """The critics' min or mean of E_pi Q minus alpha E_pi log pi, [...], of critic outputs [C, ..., outputs]."""
        log_prob = torch.log(torch.where(probs == 0, 1e-8, probs))
        expected = self.layout.joint_value(values, probs)
        expected = expected.min(0).values if self.combine == "min" else expected.mean(0)
        return expected - (self.temperature() * probs * log_prob).sum(-1)

    def target_value(self, tensordict):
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
        weights = self.priority_weight(tensordict)
        target_value = self.target_value(tensordict)
        values = self.critic_values(tensordict, self.qvalue_network_params)
        chosen = self.layout.joint_value(values, tensordict.get(self.tensor_keys.action))
        loss = distance_loss(chosen, target_value.expand_as(chosen), loss_function=self.loss_function).sum(0)
        loss = self.reduce(loss, tensordict, weights)
        return loss, {"td_error": (chosen - target_value).abs().detach().max(0)[0]}

    def actor_loss(self, tensordict):
        weights = self.priority_weight(tensordict)
        with self.actor_network_params.to_module(self.actor_network, preserve_module_state=False):
            dist = self.actor_network.get_dist(tensordict.clone(False))
        probs = dist.probs
        values = self.critic_values(tensordict, None, detached=True)
        loss = self.reduce(-self._soft_value(values, probs), tensordict, weights)
        return loss, {"log_prob": (dist.logits * probs).sum(-1).detach()}


class PairwiseMemberTemperatureSACLoss(PairwiseCriticSACLoss, MemberTemperatureSACLoss):
    """The pairwise critics with one learned temperature per member of a population."""


def make_gdrs(env: RsmaMecEnv, actor: str = "diffusion", denoising_steps: int = DENOISING_STEPS,
              beta_min: float = BETA_MIN, beta_max: float = BETA_MAX, lr_actor: float = 5e-4,
              lr_critic: float = 5e-4, gamma: float = 0.95, tau: float = 0.005, alpha: float = 0.05,
              learn_alpha: bool = False, lr_alpha: float = 3e-4, target_entropy_fraction: float = 0.2,
              eval_seed: int = 0, mish: str = "torch", population: int = 1,
              logit_bound: float | None = None, num_critics: int = 2, logit_scale: float | None = None,
              learn_logit_scale: bool = True, eps_tanh: bool = True, loss_noise: str = "fixed",
              saturation_penalty: float = 0.0, mode_draws: int = 1, ema_decay: float = 0.0,
              critic_pairs: str = "none", critic_combine: str = "min") -> Agent:
    """Discrete SAC on the factorised action (docs/system_model.md section 6).

    Q(s, a) = sum over branches of the chosen options' critic outputs, the policy entropy is the
    sum of the branch entropies. DiscreteSACLoss takes the minimum of the ``num_critics`` critics per
    option before the expectation over the policy, a more pessimistic variant of the paper's min over
    the two Q(s, a): the per-option minima of the 9 branches add up, and bootstrapping compounds
    them. ``num_critics=1`` (an option; the paper has 2) drops the minimum. The temperature is fixed
    at ``alpha`` unless ``learn_alpha``; the target entropy is ``target_entropy_fraction`` * sum_b log n_b.
    ``mish`` picks the activation's implementation ('fast' or 'torch', the same function) in the actor and the critics.
    ``population`` > 1 trains that many independent agents at once; a learned temperature is then one per
    member (``MemberTemperatureSACLoss``). ``logit_bound``
    (``objectives.policies.make_policy``) bounds the actor's logits and ``logit_scale`` gives the diffusion
    actor's logits a gain, learned unless ``learn_logit_scale`` is False; None is the paper's actor, as is
    ``eps_tanh`` True (False: the chain's noise estimate without the paper's tanh), as is ``saturation_penalty``
    0 (lambda > 0: the loss's term ``loss_saturation`` keeps that tanh out of saturation).

    torchrl's losses run their networks in DETERMINISTIC exploration, where the diffusion chain takes the
    evaluation noise (``eval_seed``), so with ``loss_noise`` "fixed" every update feeds row j of a batch the
    same noise draw: the actor and the critic's targets learn the policy for a pool of batch-size noise
    draws only, not the chain's distribution, which is what collection samples. "fresh" sets the loss's
    ``deterministic_sampling_mode`` to RANDOM, so each update draws new noise, as the paper's sampling does.

    The evaluation policy's deterministic action is the argmax of one chain run from ``eval_seed``'s noise for
    ``mode_draws`` 1, and for N > 1 the per-branch mode of the policy over N runs of the chain
    (``objectives.policies.noise_marginal_policy``); collection and the loss are the same either way.

    ``critic_pairs`` 'flight' (the pairs of branches with move, altitude or duration) or 'all' (every pair) gives
    the critics a value for each pair of options of those branches (``PairwiseCriticSACLoss``): Q(s, a) is no
    longer a sum over branches. 'none' is the paper's critic.

    ``critic_combine`` 'mean' averages the ``num_critics`` critics in the targets and the actor's loss instead of
    taking their minimum ('min', the paper's double critics; ``PairwiseCriticSACLoss``). One critic is its own
    minimum and mean, so with ``num_critics`` 1 the two are one loss: torchrl's, unless ``critic_pairs`` is set.

    ``ema_decay`` d in (0, 1) evaluates an exponential moving average of the actor's weights instead of the
    trained ones (w_avg <- d w_avg + (1 - d) w after every update; torch's ``AveragedModel``), as diffusion
    models are sampled with; the average lives in the loss's state dict (``policy_average``), so checkpoints
    and a population's member checkpoints hold it. Training does not see it: 0, the paper's, is no average.
    """
    policy = make_policy(env, actor, denoising_steps, beta_min, beta_max, eval_seed=eval_seed, mish=mish,
                         population=population, logit_bound=logit_bound, logit_scale=logit_scale,
                         learn_logit_scale=learn_logit_scale, eps_tanh=eps_tanh,
                         saturation_penalty=saturation_penalty)
    nvec = env.action_branches.nvec
    critic = option_values(env.observation_spec["observation"].shape[-1], nvec, mish=mish, population=population,
                           pairs=critic_pairs).to(env.device)
    max_entropy = sum(math.log(n) for n in nvec)
    member_temperature = learn_alpha and population > 1
    loss_class = MemberTemperatureSACLoss if member_temperature else SaturationPenaltySACLoss
    pairwise = {}
    if critic_pairs != "none" or (critic_combine == "mean" and num_critics > 1):
        loss_class = PairwiseMemberTemperatureSACLoss if member_temperature else PairwiseCriticSACLoss
        pairwise = {"layout": PairwiseLayout(nvec, critic_pairs), "combine": critic_combine}
    loss = loss_class(
        policy,
        critic,
        action_space=env.action_spec_unbatched,
        num_qvalue_nets=num_critics,
        loss_function="l2",
        alpha_init=alpha,
        fixed_alpha=not learn_alpha,
        target_entropy=target_entropy_fraction * max_entropy,
        delay_qvalue=True,
        reduction="none",
        scalar_output_mode="non_tensor",
        **pairwise,
    )
    if actor == "diffusion" and loss_noise == "fresh":
        loss.deterministic_sampling_mode = ExplorationType.RANDOM
    if member_temperature:
        loss.stack_temperature(population)
    loss.make_value_estimator(gamma=gamma)
    optimizers = {
        "actor": torch.optim.Adam(loss.actor_network_params.flatten_keys().values(), lr=lr_actor),
        "critic": torch.optim.Adam(loss.qvalue_network_params.flatten_keys().values(), lr=lr_critic),
    }
    if learn_alpha:
        optimizers["alpha"] = torch.optim.Adam([loss.log_alpha], lr=lr_alpha)
    def evaluated(actor_policy):
        return noise_marginal_policy(env, actor_policy, mode_draws) if mode_draws > 1 else actor_policy

    target_updater = SoftUpdate(loss, tau=tau)
    if ema_decay == 0:
        return Agent(f"gdrs-{actor}", loss, policy, evaluated(policy), optimizers, target_updater,
                     population=population)
    average = AveragedModel(policy, multi_avg_fn=get_ema_multi_avg_fn(ema_decay), use_buffers=False)
    average.requires_grad_(False)
    loss.policy_average = average
    return Agent(f"gdrs-{actor}", loss, policy, evaluated(average.module), optimizers, target_updater,
                 population=population, policy_average=average, online_eval_policy=evaluated(policy))
