"""PPORS: TorchRL's stock ClipPPOLoss + GAE with an MLP (or the set actor's) policy over the factorised action."""

from __future__ import annotations

import torch
from torchrl.objectives import ClipPPOLoss
from torchrl.objectives.value import GAE

from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.modules.networks import state_value
from rsma_torchrl.objectives.agent import Agent
from rsma_torchrl.objectives.configs import ActorConfig, MlpActorConfig, OptimConfig, PpoLossConfig, check_loss_actor
from rsma_torchrl.objectives.critics import StateValueCritic
from rsma_torchrl.objectives.evaluation_policy import EvaluationPolicy
from rsma_torchrl.objectives.policies import make_policy


def make_ppo(env: RsmaMecEnv, actor: ActorConfig = MlpActorConfig(), loss: PpoLossConfig = PpoLossConfig(),
             optim: OptimConfig = OptimConfig(), mish: str = "torch", population: int = 1) -> Agent:
    """Clipped PPO; the GAE module is returned in ``extras['advantage']`` for the recipe to apply per batch.

    A population's minibatches are [P, B] (P = ``population``); advantages are normalised over each
    member's row (``normalize_advantage_exclude_dims=(0,)``), never across members. The policy is ``actor``: the
    MLP or the set actor (``LOSS_ACTORS``; the diffusion actor is refused by name).
    """
    check_loss_actor("ppo", actor.name)
    policy = make_policy(env, actor, return_log_prob=True, mish=mish, population=population)
    value = state_value(env.observation_spec["observation"].shape[-1], mish=mish, population=population).to(env.device)
    ppo = ClipPPOLoss(policy, value, clip_epsilon=loss.clip_epsilon, entropy_coeff=loss.entropy_coeff,
                      critic_coeff=loss.critic_coeff, normalize_advantage=True,
                      normalize_advantage_exclude_dims=(0,) if population > 1 else (),
                      loss_critic_type="l2", reduction="none")
    advantage = GAE(gamma=optim.gamma, lmbda=loss.gae_lambda, value_network=value, average_gae=False)
    optimizers = {"actor_critic": torch.optim.Adam(ppo.parameters(), lr=optim.lr_actor)}
    return Agent("ppors", ppo, policy, EvaluationPolicy(env, policy), optimizers, extras={"advantage": advantage},
                 population=population, critic=StateValueCritic(ppo))
