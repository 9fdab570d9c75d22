"""Build the env and the agent of a recipe's Hydra config, checking every training field first."""

from __future__ import annotations

import dataclasses
import random
import warnings
from typing import Any

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf
from torchrl.objectives import LossModule

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.physics.slot import GroundTerminals
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.envs.terminals import fixed_layouts, seeded_terminals
from rsma_torchrl.imitation.policy_file import read_policy
from rsma_torchrl.modules.population import with_member_state
from rsma_torchrl.objectives import Agent, make_dqn, make_gdrs, make_ppo
from rsma_torchrl.objectives.configs import (
    SECTION_CONFIGS,
    ActorConfig,
    EvalConfig,
    LossConfig,
    OptimConfig,
    RunConfig,
    actor_config,
    loss_config,
)


def _fail(field: str, value: Any, allowed: str) -> None:
    raise ValueError(f"{field}={value!r} is invalid: {allowed}")


def _plain(node: DictConfig) -> dict:
    return OmegaConf.to_container(node, resolve=True)


def agent_configs(cfg: DictConfig) -> tuple[ActorConfig, LossConfig, OptimConfig]:
    """The run's actor, loss and optimisation as typed configs, each validated (``objectives.configs``)."""
    return actor_config(_plain(cfg.actor)), loss_config(_plain(cfg.loss)), OptimConfig.from_dict(_plain(cfg.optim))


def eval_config(cfg: DictConfig) -> EvalConfig:
    """The run's evaluation section as its typed config, validated."""
    return EvalConfig.from_dict(_plain(cfg.eval))


def validate_training_config(cfg: DictConfig) -> None:
    """Raise ValueError naming the first bad training field and its allowed range: each part's typed config
    checks its own fields (the env's ScenarioConfig, ``objectives.configs``: the run's own fields and every
    section), this the fields of different sections that constrain one another."""
    RunConfig.from_config(_plain(cfg))
    actor, loss, optim = agent_configs(cfg)
    evaluation = eval_config(cfg)
    for section in ("replay", "collector", "checkpoint", "logger"):
        SECTION_CONFIGS[section].from_dict(_plain(cfg[section]))
    if evaluation.ema_decay and loss.name != "sac":
        _fail("eval.ema_decay", evaluation.ema_decay, "must be 0 unless loss=sac (the SAC actor's weights are "
              "averaged for evaluation)")
    if evaluation.mode_draws > 1 and not (loss.name == "sac" and actor.name == "diffusion"):
        _fail("eval.mode_draws", evaluation.mode_draws, "must be 1 unless loss=sac and actor=diffusion: the mode of "
              "the other policies is exact and needs no draws")
    if loss.name == "ppo" and optim.n_steps != 1:
        _fail("optim.n_steps", optim.n_steps, "must be 1 with loss=ppo: PPORS's returns are GAE's (loss.gae_lambda)")
    _validate_held_out(cfg)
    _warn_budget(cfg, loss.steps_per_batch if loss.name == "ppo" else cfg.collector.steps_per_batch)
    if str(cfg.device).startswith("cuda") and not torch.cuda.is_available():
        _fail("device", cfg.device, "CUDA is not available on this machine; use device=cpu")


def held_out_seeds(cfg: DictConfig) -> list[int]:
    """The seeds of env.layout=random's held-out layouts: ``eval.layout_seed`` (drawn), or one per layout (fixed)."""
    if cfg.eval.layouts == "fixed":
        return list(range(cfg.eval.layout_seed, cfg.eval.layout_seed + cfg.eval.episodes))
    return [cfg.eval.layout_seed]


def training_seeds(cfg: DictConfig) -> list[int]:
    """The seeds of the generators the training envs draw their layouts from (one per member)."""
    return list(range(env_seed(cfg), env_seed(cfg) + cfg.population))


def _validate_held_out(cfg: DictConfig) -> None:
    """eval.layouts against env.layout, and with env.layout=random held-out layouts whose seeds the training never
    uses."""
    layouts = cfg.eval.layouts
    if cfg.env.layout != "random":
        if layouts != "drawn":
            _fail("eval.layouts", layouts, "must be 'drawn' unless env.layout=random: a run on one layout is "
                  "evaluated on it")
        return
    shared = sorted(set(held_out_seeds(cfg)) & set(training_seeds(cfg)))
    if shared:
        train = training_seeds(cfg)
        _fail("env_seed", env_seed(cfg), f"draws training layouts from seeds {train[0]}..{train[-1]}, which the "
              f"held-out layouts (eval.layout_seed={cfg.eval.layout_seed}, eval.layouts={layouts}) use too "
              f"({shared[:5]}): give an env_seed whose seeds env_seed .. env_seed + population - 1 are not theirs")


def trained_episodes(episodes: int, num_envs: int, num_slots: int, steps_per_batch: int) -> int:
    """The whole episodes a run of ``episodes`` trains: the collector takes whole batches of steps_per_batch steps
    of each of the num_envs copies, which finish their episodes together, until ``episodes`` are done or its
    ``episodes x num_slots`` frames are spent (rounded up to whole batches)."""
    per_copy = -(-episodes * num_slots // (num_envs * steps_per_batch)) * steps_per_batch
    return num_envs * (per_copy // num_slots)  # no earlier batch reaches the budget: it would have fewer frames


def _warn_budget(cfg: DictConfig, steps_per_batch: int) -> None:
    """Say, naming ``episodes``, when the run will train another number of whole episodes than it asks for (a
    budget that is no multiple of num_envs, or collector batches that end mid-episode). A warning, not an error:
    the committed cross-layout runs (num_envs=8, episodes=500) were made so, at their budget of env steps."""
    trained = trained_episodes(cfg.episodes, cfg.num_envs, cfg.env.num_slots, steps_per_batch)
    if trained != cfg.episodes:
        warnings.warn(f"episodes={cfg.episodes} with num_envs={cfg.num_envs}, steps_per_batch={steps_per_batch} and "
                      f"env.num_slots={cfg.env.num_slots}: this run trains {trained} whole episodes "
                      f"({cfg.episodes * cfg.env.num_slots} env steps per member, whole collector batches of copies "
                      f"that finish their episodes together); for exactly {cfg.episodes}, give episodes a multiple "
                      f"of num_envs (and of steps_per_batch / num_slots episodes per copy)", stacklevel=3)


def seed_everything(seed: int) -> None:
    """Seed python, numpy and torch."""
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


def env_seed(cfg: DictConfig) -> int:
    """The seed of a run's env (its layout and tasks, the random decoding order): ``env_seed``, or ``seed``
    when that is null. A second training seed of the same layouts keeps ``env_seed`` and changes ``seed``, which
    seeds the agent's weights and exploration."""
    return cfg.seed if cfg.env_seed is None else cfg.env_seed


def scenario(cfg: DictConfig) -> ScenarioConfig:
    return ScenarioConfig.from_dict(OmegaConf.to_container(cfg.env, resolve=True))


def make_env(cfg: DictConfig, copies: int, seed: int, population: int = 1) -> RsmaMecEnv:
    """``copies`` copies of the scenario for each of ``population`` members, member-major. Member i's copies
    start from the layout of a single run seeded ``seed + i`` and, for layout='fixed'/'explicit', keep it;
    with layout='random' the members draw their layouts from the env's one generator."""
    config = scenario(cfg)
    env = RsmaMecEnv(config, batch_size=copies * population, device=cfg.device, seed=seed)
    if population > 1:
        env.set_terminals(seeded_terminals(config, copies, [seed + i for i in range(population)], env.device))
    return env


def make_eval_env(cfg: DictConfig, population: int = 1) -> RsmaMecEnv:
    """``eval.episodes`` copies per member: its training layout for layout='fixed'/'explicit'; for 'random'
    the held-out layouts, the same for every member and every evaluation (pinned): ``eval.layouts=drawn``, one
    draw of eval.episodes layouts seeded ``eval.layout_seed``; ``fixed``, the fixed layout of each seed of
    ``held_out_seeds`` (the layouts per-layout runs with those env seeds train on)."""
    if cfg.env.layout != "random":
        return make_env(cfg, cfg.eval.episodes, env_seed(cfg), population)
    env = make_env(cfg, cfg.eval.episodes * population, cfg.eval.layout_seed)
    if cfg.eval.layouts == "fixed":
        one = fixed_layouts(env.config, held_out_seeds(cfg), env.device)
        env.pin_terminals(GroundTerminals(*(x.repeat(population, *([1] * (x.dim() - 1))) for x in one)))
    else:
        env.pin_terminals(seeded_terminals(env.config, cfg.eval.episodes, [cfg.eval.layout_seed] * population,
                                           env.device))
    return env


def make_agent(cfg: DictConfig, env: RsmaMecEnv, population: int = 1) -> Agent:
    """GDRS (loss=sac, actor=diffusion|mlp), DQNRS (loss=dqn) or PPORS (loss=ppo) on this env, as
    ``population`` independent agents, evaluated as the eval section says (its weight average starting from the
    initial weights); member i starts from the weights of a single run seeded ``cfg.seed + i`` (and the global
    RNGs are left seeded with ``cfg.seed``)."""
    agent = _build_agent(cfg, env, population)
    init = initial_actor(cfg)
    if population > 1:
        member_env = RsmaMecEnv(env.config, batch_size=1, device=env.device)
        for member in range(population):
            seed_everything(cfg.seed + member)
            single = _build_agent(cfg, member_env, 1).loss
            if init is not None:
                load_actor(single, init, cfg.init)
            agent.loss.load_state_dict(with_member_state(agent.loss.state_dict(), single.state_dict(), member,
                                                         population))
        seed_everything(cfg.seed)
    elif init is not None:
        load_actor(agent.loss, init, cfg.init)
    evaluation = eval_config(cfg)
    return dataclasses.replace(agent, evaluation=agent.evaluation.configured(evaluation.mode_draws,
                                                                              evaluation.ema_decay))


def initial_actor(cfg: DictConfig) -> dict | None:
    """The imitation policy file ``init`` names (its weights checked against this run's actor config), or None."""
    if cfg.get("init") is None:
        return None
    stored = read_policy(cfg.init)
    actor, loss, _ = agent_configs(cfg)
    if loss.name == "dqn":
        _fail("init", cfg.init, "starts an actor, and loss=dqn has none: use loss=sac or loss=ppo")
    if stored["actor"] != actor:
        _fail("init", cfg.init, f"holds a policy of actor config {stored['actor']}, this run's is {actor}: give the "
              "run the actor it was cloned with")
    return stored["weights"]


def load_actor(loss: LossModule, weights: dict, source: str) -> None:
    """Load a single agent's actor parameters (``actor_network_params`` of torchrl's SAC and PPO losses) from an
    imitation policy's state dict, every parameter and no other, or fail naming ``init``."""
    params = loss.actor_network_params
    names = {".".join(key) for key in params.keys(True, True)}
    if names != set(weights) or any(params.get(tuple(k.split("."))).shape != v.shape for k, v in weights.items()):
        _fail("init", source, "holds a policy whose parameters do not fit this run's actor (another scenario's "
              "observation or action size?)")
    for key, value in weights.items():
        params.get(tuple(key.split("."))).data.copy_(value)


def _build_agent(cfg: DictConfig, env: RsmaMecEnv, population: int) -> Agent:
    actor, loss, optim = agent_configs(cfg)
    if loss.name == "sac":
        return make_gdrs(env, actor, loss, optim, mish=cfg.mish, population=population)
    if loss.name == "dqn":
        return make_dqn(env, loss, optim, mish=cfg.mish, population=population)
    return make_ppo(env, actor, loss, optim, mish=cfg.mish, population=population)
