"""PPORS: TorchRL's stock ClipPPOLoss + GAE with an MLP policy over the factorised action."""

from __future__ import annotations

import torch
from torchrl.objectives import ClipPPOLoss
from torchrl.objectives.value import GAE

from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.modules.networks import state_value
from rsma_torchrl.objectives.agent import Agent
from rsma_torchrl.objectives.policies import make_policy


def make_ppo(env: RsmaMecEnv, lr: float = 5e-4, gamma: float = 0.95, gae_lambda: float = 0.95,
             clip_epsilon: float = 0.2, entropy_coeff: float = 0.01, critic_coeff: float = 0.5,
             mish: str = "torch", population: int = 1, logit_bound: float | None = None) -> Agent:
    """Clipped PPO; the GAE module is returned in ``extras['advantage']`` for the recipe to apply per batch.

    A population's minibatches are [P, B] (P = ``population``); advantages are normalised over each
    member's row (``normalize_advantage_exclude_dims=(0,)``), never across members. ``logit_bound``
    bounds the policy's logits (``objectives.policies.make_policy``).
    """
    policy = make_policy(env, "mlp", return_log_prob=True, mish=mish, population=population,
                         logit_bound=logit_bound)
    value = state_value(env.observation_spec["observation"].shape[-1], mish=mish, population=population).to(env.device)
    loss = ClipPPOLoss(policy, value, clip_epsilon=clip_epsilon, entropy_coeff=entropy_coeff,
                       critic_coeff=critic_coeff, normalize_advantage=True,
                       normalize_advantage_exclude_dims=(0,) if population > 1 else (),
                       loss_critic_type="l2", reduction="none")
    advantage = GAE(gamma=gamma, lmbda=gae_lambda, value_network=value, average_gae=False)
    optimizers = {"actor_critic": torch.optim.Adam(loss.parameters(), lr=lr)}
    return Agent("ppors", loss, policy, policy, optimizers, extras={"advantage": advantage},
                 population=population)
