"""Build the env and the agent of a training run from its typed config (``TrainingConfig``; a Hydra config is
read into one first), checking every training field before anything is built."""

from __future__ import annotations

import dataclasses
import random
import warnings

import numpy as np
import torch
from omegaconf import DictConfig
from torchrl.envs import EnvBase
from torchrl.objectives import LossModule

from rsma_torchrl.checked import fail
from rsma_torchrl.envs.physics.slot import GroundTerminals
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.envs.terminals import fixed_layouts, seeded_terminals
from rsma_torchrl.modules.population import with_member_state
from rsma_torchrl.objectives import Agent, make_dqn, make_gdrs, make_ppo
from rsma_torchrl.objectives.policy_file import read_policy
from rsma_torchrl.solvers.exact_allocation import with_exact_allocation
from rsma_torchrl.trainers.training_config import TrainingConfig


def validate_training_config(cfg: TrainingConfig | DictConfig) -> TrainingConfig:
    """The run's typed config (every field checked: ``TrainingConfig``), after the checks that depend on this
    machine (CUDA) and the warning of a budget that trains another number of episodes than it asks for; a bad field
    raises ValueError naming it and its allowed range."""
    config = TrainingConfig.of(cfg)
    _warn_budget(config, config.loss.steps_per_batch if config.loss.name == "ppo" else config.collector.steps_per_batch)
    if config.device.startswith("cuda") and not torch.cuda.is_available():
        fail("device", config.device, "CUDA is not available on this machine; use device=cpu")
    return config


def trained_episodes(episodes: int, num_envs: int, num_slots: int, steps_per_batch: int) -> int:
    """The whole episodes a run of ``episodes`` trains: the collector takes whole batches of steps_per_batch steps
    of each of the num_envs copies, which finish their episodes together, until ``episodes`` are done or its
    ``episodes x num_slots`` frames are spent (rounded up to whole batches)."""
    per_copy = -(-episodes * num_slots // (num_envs * steps_per_batch)) * steps_per_batch
    return num_envs * (per_copy // num_slots)  # no earlier batch reaches the budget: it would have fewer frames


def _warn_budget(config: TrainingConfig, steps_per_batch: int) -> None:
    """Say, naming ``episodes``, when the run will train another number of whole episodes than it asks for (a
    budget that is no multiple of num_envs, or collector batches that end mid-episode). A warning, not an error:
    the committed cross-layout runs (num_envs=8, episodes=500) were made so, at their budget of env steps."""
    episodes, num_envs, num_slots = config.episodes, config.num_envs, config.env.num_slots
    trained = trained_episodes(episodes, num_envs, num_slots, steps_per_batch)
    if trained != episodes:
        warnings.warn(f"episodes={episodes} with num_envs={num_envs}, steps_per_batch={steps_per_batch} and "
                      f"env.num_slots={num_slots}: this run trains {trained} whole episodes "
                      f"({episodes * num_slots} env steps per member, whole collector batches of copies "
                      f"that finish their episodes together); for exactly {episodes}, give episodes a multiple "
                      f"of num_envs (and of steps_per_batch / num_slots episodes per copy)", stacklevel=3)


def seed_everything(seed: int) -> None:
    """Seed python, numpy and torch."""
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


def make_env(cfg: TrainingConfig | DictConfig, copies: int, seed: int, population: int = 1) -> EnvBase:
    """``copies`` copies of the scenario for each of ``population`` members, member-major. Member i's copies
    start from the layout of a single run seeded ``seed + i`` and, for layout='fixed'/'explicit', keep it;
    with layout='random' the members draw their layouts from the env's one generator. With allocation=exact the
    RsmaMecEnv is wrapped in the ``ExactAllocation`` transform (its attributes reach through)."""
    config = TrainingConfig.of(cfg)
    env = RsmaMecEnv(config.env, batch_size=copies * population, device=config.device, seed=seed)
    if population > 1:
        env.set_terminals(seeded_terminals(config.env, copies, [seed + i for i in range(population)], env.device))
    return with_exact_allocation(env) if config.allocation == "exact" else env


def make_eval_env(cfg: TrainingConfig | DictConfig, population: int = 1) -> EnvBase:
    """``eval.episodes`` copies per member: its training layout for layout='fixed'/'explicit'; for 'random'
    the held-out layouts, the same for every member and every evaluation (pinned): ``eval.layouts=drawn``, one
    draw of eval.episodes layouts seeded ``eval.layout_seed``; ``fixed``, the fixed layout of each seed of
    ``held_out_seeds`` (the layouts per-layout runs with those env seeds train on)."""
    config = TrainingConfig.of(cfg)
    evaluation = config.eval
    if not config.env.random_layouts:
        return make_env(config, evaluation.episodes, config.effective_env_seed, population)
    env = make_env(config, evaluation.episodes * population, evaluation.layout_seed)
    if evaluation.layouts == "fixed":
        one = fixed_layouts(env.config, config.held_out_seeds, env.device)
        env.pin_terminals(GroundTerminals(*(x.repeat(population, *([1] * (x.dim() - 1))) for x in one)))
    else:
        env.pin_terminals(seeded_terminals(env.config, evaluation.episodes, [evaluation.layout_seed] * population,
                                           env.device))
    return env


def make_agent(cfg: TrainingConfig | DictConfig, env: RsmaMecEnv, population: int = 1) -> Agent:
    """GDRS (loss=sac, actor=diffusion|mlp), DQNRS (loss=dqn) or PPORS (loss=ppo) on this env, as
    ``population`` independent agents, evaluated as the eval section says (its weight average starting from the
    initial weights); member i starts from the weights of a single run seeded ``seed + i`` (and the global RNGs
    are left seeded with ``seed``)."""
    config = TrainingConfig.of(cfg)
    agent = _build_agent(config, env, population)
    init = initial_actor(config)
    if population > 1:
        member_env = RsmaMecEnv(env.config, batch_size=1, device=env.device)
        for member in range(population):
            seed_everything(config.seed + member)
            single = _build_agent(config, member_env, 1).loss
            if init is not None:
                load_actor(single, init, config.init)
            agent.loss.load_state_dict(with_member_state(agent.loss.state_dict(), single.state_dict(), member,
                                                         population))
        seed_everything(config.seed)
    elif init is not None:
        load_actor(agent.loss, init, config.init)
    if init is not None and hasattr(agent.loss, "hold_prior"):
        agent.loss.hold_prior()  # loss.prior_weight's pi_prior: the policy the run starts from
    evaluation = config.eval
    return dataclasses.replace(agent, evaluation=agent.evaluation.configured(evaluation.mode_draws,
                                                                              evaluation.ema_decay))


def initial_actor(config: TrainingConfig) -> dict | None:
    """The imitation policy file ``init`` names (its weights checked against this run's actor config), or None."""
    if config.init is None:
        return None
    stored = read_policy(config.init)
    if config.loss.name == "dqn":
        fail("init", config.init, "starts an actor, and loss=dqn has none: use loss=sac or loss=ppo")
    if stored["actor"] != config.actor:
        fail("init", config.init, f"holds a policy of actor config {stored['actor']}, this run's is {config.actor}: "
             "give the run the actor it was cloned with")
    return stored["weights"]


def load_actor(loss: LossModule, weights: dict, source: str) -> None:
    """Load a single agent's actor parameters (``actor_network_params`` of torchrl's SAC and PPO losses) from an
    imitation policy's state dict, every parameter and no other, or fail naming ``init``."""
    params = loss.actor_network_params
    names = {".".join(key) for key in params.keys(True, True)}
    if names != set(weights) or any(params.get(tuple(k.split("."))).shape != v.shape for k, v in weights.items()):
        fail("init", source, "holds a policy whose parameters do not fit this run's actor (another scenario's "
             "observation or action size?)")
    for key, value in weights.items():
        params.get(tuple(key.split("."))).data.copy_(value)


def _build_agent(config: TrainingConfig, env: RsmaMecEnv, population: int) -> Agent:
    actor, loss, optim = config.actor, config.loss, config.optim
    if loss.name == "sac":
        return make_gdrs(env, actor, loss, optim, mish=config.mish, population=population, chain=config.chain)
    if loss.name == "dqn":
        return make_dqn(env, loss, optim, mish=config.mish, population=population)
    return make_ppo(env, actor, loss, optim, mish=config.mish, population=population)
