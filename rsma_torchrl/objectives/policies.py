"""Probabilistic policies over the factorised one-hot action: the diffusion actor or a plain MLP."""

from __future__ import annotations

import dataclasses

from tensordict.nn import TensorDictModule
from torchrl.envs.utils import ExplorationType
from torchrl.modules import ProbabilisticActor

from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.modules.diffusion import DiffusionActor, NoiseMarginalLogits, ReverseDiffusion
from rsma_torchrl.modules.distribution import FactorizedCategorical
from rsma_torchrl.modules.networks import mlp_logits
from rsma_torchrl.objectives.agent import Agent
from rsma_torchrl.objectives.configs import ActorConfig, DiffusionActorConfig


def make_policy(env: RsmaMecEnv, actor: ActorConfig = DiffusionActorConfig(), return_log_prob: bool = False,
                mish: str = "torch", population: int = 1) -> ProbabilisticActor:
    """ProbabilisticActor: logits from the DiffusionActor (GDRS) or an MLP, as ``actor`` says, then
    FactorizedCategorical; ``population`` independent actors on member-major batches (``modules.population``)."""
    obs_dim = env.observation_spec["observation"].shape[-1]
    nvec = env.action_branches.nvec
    if isinstance(actor, DiffusionActorConfig):
        logits = DiffusionActor(obs_dim, nvec, actor.denoising_steps, actor.beta_min, actor.beta_max,
                                actor.eval_seed, mish=mish, population=population, x0_bound=actor.logit_bound,
                                logit_scale=actor.logit_scale, learn_logit_scale=actor.learn_logit_scale,
                                eps_tanh=actor.eps_tanh, saturation_penalty=actor.saturation_penalty)
    else:
        logits = mlp_logits(obs_dim, nvec, mish=mish, population=population, logit_bound=actor.logit_bound)
    return _categorical_actor(env, logits, return_log_prob)


def noise_marginal_policy(env: RsmaMecEnv, policy: ProbabilisticActor, draws: int) -> ProbabilisticActor:
    """The diffusion ``policy`` whose logits are its branch probabilities averaged over ``draws`` runs of its
    chain (``NoiseMarginalLogits``), so its deterministic action is the mode of the policy over the chain's
    noise; it shares ``policy``'s parameters."""
    chains = [m for m in policy.modules() if isinstance(m, ReverseDiffusion)]
    if not chains:
        raise ValueError(f"mode_draws={draws} is invalid for a policy without a diffusion chain: its mode is "
                         "exact, must be 1")
    logits = TensorDictModule(NoiseMarginalLogits(chains[0], env.action_branches.nvec, draws),
                              in_keys=["observation"], out_keys=["logits"])
    return _categorical_actor(env, logits, False)


def with_mode_over_draws(agent: Agent, env: RsmaMecEnv, draws: int) -> Agent:
    """The agent whose evaluation policies (the averaged and the online one) act by the policy's mode over
    ``draws`` chain runs (``noise_marginal_policy``); collection and the loss are unchanged; 1: the agent."""
    if draws == 1:
        return agent
    online = agent.online_eval_policy
    return dataclasses.replace(agent, eval_policy=noise_marginal_policy(env, agent.eval_policy, draws),
                               online_eval_policy=None if online is None else noise_marginal_policy(env, online, draws))


def _categorical_actor(env: RsmaMecEnv, logits: TensorDictModule, return_log_prob: bool) -> ProbabilisticActor:
    """ProbabilisticActor of FactorizedCategorical over the ``logits`` the module writes."""
    return ProbabilisticActor(
        logits,
        in_keys=["logits"],
        out_keys=["action"],
        spec=env.action_spec_unbatched,
        distribution_class=FactorizedCategorical,
        distribution_kwargs={"nvec": env.action_branches.nvec},
        default_interaction_type=ExplorationType.RANDOM,
        return_log_prob=return_log_prob,
    ).to(env.device)
