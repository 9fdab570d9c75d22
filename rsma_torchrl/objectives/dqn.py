"""DQNRS: TorchRL's stock DQNLoss with branch-decomposed Q-values and epsilon-greedy exploration."""

from __future__ import annotations

import torch
from tensordict.nn import TensorDictSequential
from torchrl.modules import EGreedyModule
from torchrl.objectives import DQNLoss, SoftUpdate

from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.modules.networks import option_values
from rsma_torchrl.modules.qvalue import FirstMaxQValueModule
from rsma_torchrl.objectives.agent import Agent
from rsma_torchrl.objectives.configs import DqnLossConfig, OptimConfig
from rsma_torchrl.objectives.critics import DqnCritic
from rsma_torchrl.objectives.evaluation_policy import EvaluationPolicy


def make_dqn(env: RsmaMecEnv, loss: DqnLossConfig = DqnLossConfig(), optim: OptimConfig = OptimConfig(),
             mish: str = "torch", population: int = 1) -> Agent:
    """Q-network with one output per branch option; the greedy action is the per-branch argmax.

    ``QValueActor`` does not pass ``var_nums`` for MultiOneHot, so the actor is spelled out as qnet followed
    by ``QValueModule(var_nums=nvec)`` (as ``FirstMaxQValueModule``, which breaks ties to one option); DQNLoss
    then computes the branch-decomposed target. ``EGreedyModule`` resamples the whole joint action; its epsilon follows
    the same schedule for every member of a population.
    """
    spec = env.action_spec_unbatched
    qnet = option_values(env.observation_spec["observation"].shape[-1], env.action_branches.nvec, mish=mish,
                         population=population)
    greedy = TensorDictSequential(qnet, FirstMaxQValueModule(spec=spec, var_nums=list(env.action_branches.nvec)))
    greedy = greedy.to(env.device)
    exploration = EGreedyModule(spec, eps_init=loss.eps_init, eps_end=loss.eps_end,
                                annealing_num_steps=loss.eps_steps).to(env.device)
    collect = TensorDictSequential(greedy, exploration)
    dqn = DQNLoss(greedy, action_space=spec, delay_value=True, double_dqn=loss.double_dqn, loss_function="l2",
                  reduction="none")
    dqn.make_value_estimator(gamma=optim.gamma)
    optimizers = {"qvalue": torch.optim.Adam(dqn.value_network_params.flatten_keys().values(), lr=optim.lr_critic)}
    return Agent("dqnrs", dqn, collect, EvaluationPolicy(env, greedy), optimizers, SoftUpdate(dqn, tau=loss.tau),
                 exploration=exploration, population=population, critic=DqnCritic(dqn, env.action_branches.nvec))
