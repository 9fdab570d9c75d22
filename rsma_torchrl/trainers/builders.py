"""Build the env and the agent of a recipe's Hydra config, checking every training field first."""

from __future__ import annotations

import random
from typing import Any

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.objectives import ACTORS, Agent, make_dqn, make_gdrs, make_ppo

LOSSES = ("sac", "dqn", "ppo")


def _fail(field: str, value: Any, allowed: str) -> None:
    raise ValueError(f"{field}={value!r} is invalid: {allowed}")


def validate_training_config(cfg: DictConfig) -> None:
    """Raise ValueError naming the first bad training field (the env's fields are checked by ScenarioConfig)."""
    if cfg.loss.name not in LOSSES:
        _fail("loss.name", cfg.loss.name, f"must be one of {LOSSES}")
    if cfg.actor.name not in ACTORS:
        _fail("actor.name", cfg.actor.name, f"must be one of {ACTORS}")
    if cfg.actor.name == "diffusion" and not (isinstance(cfg.actor.denoising_steps, int)
                                              and cfg.actor.denoising_steps >= 1):
        _fail("actor.denoising_steps", cfg.actor.denoising_steps, "must be an integer >= 1")
    for field in ("lr_actor", "lr_critic"):
        if not cfg.optim[field] > 0:
            _fail(f"optim.{field}", cfg.optim[field], "must be > 0")
    if not 0 <= cfg.optim.gamma <= 1:
        _fail("optim.gamma", cfg.optim.gamma, "must be in [0, 1]")
    if not cfg.optim.updates_per_transition >= 0:
        _fail("optim.updates_per_transition", cfg.optim.updates_per_transition, "must be >= 0")
    for field, value in (("episodes", cfg.episodes), ("num_envs", cfg.num_envs),
                         ("replay.batch_size", cfg.replay.batch_size), ("replay.size", cfg.replay.size),
                         ("collector.steps_per_batch", cfg.collector.steps_per_batch),
                         ("eval.episodes", cfg.eval.episodes)):
        if not (isinstance(value, int) and value >= 1):
            _fail(field, value, "must be an integer >= 1")
    if cfg.device not in ("cpu", "cuda") and not str(cfg.device).startswith("cuda:"):
        _fail("device", cfg.device, "must be 'cpu', 'cuda' or 'cuda:N'")
    if str(cfg.device).startswith("cuda") and not torch.cuda.is_available():
        _fail("device", cfg.device, "CUDA is not available on this machine; use device=cpu")


def seed_everything(seed: int) -> None:
    """Seed python, numpy and torch; also flush denormal floats to zero on the CPU, which trained
    networks produce in the diffusion chain and which cost about 20 % of a GDRS update when kept."""
    torch.set_flush_denormal(True)
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


def scenario(cfg: DictConfig) -> ScenarioConfig:
    return ScenarioConfig.from_dict(OmegaConf.to_container(cfg.env, resolve=True))


def make_env(cfg: DictConfig, batch_size: int, seed: int) -> RsmaMecEnv:
    return RsmaMecEnv(scenario(cfg), batch_size=batch_size, device=cfg.device, seed=seed)


def make_eval_env(cfg: DictConfig) -> RsmaMecEnv:
    """Training layout for layout='fixed'/'explicit' (same seed); held-out layouts (eval.layout_seed) for 'random'."""
    seed = cfg.eval.layout_seed if cfg.env.layout == "random" else cfg.seed
    return make_env(cfg, cfg.eval.episodes, seed)


def make_agent(cfg: DictConfig, env: RsmaMecEnv) -> Agent:
    """GDRS (loss=sac, actor=diffusion|mlp), DQNRS (loss=dqn) or PPORS (loss=ppo) on this env."""
    optim, loss = cfg.optim, cfg.loss
    if loss.name == "sac":
        return make_gdrs(env, actor=cfg.actor.name, denoising_steps=cfg.actor.get("denoising_steps", 20),
                         lr_actor=optim.lr_actor, lr_critic=optim.lr_critic, gamma=optim.gamma, tau=loss.tau,
                         alpha=loss.alpha, learn_alpha=loss.learn_alpha, lr_alpha=loss.lr_alpha,
                         target_entropy_fraction=loss.target_entropy_fraction,
                         eval_seed=cfg.actor.get("eval_seed", 0))
    if loss.name == "dqn":
        return make_dqn(env, lr=optim.lr_critic, gamma=optim.gamma, tau=loss.tau, double_dqn=loss.double_dqn,
                        eps_init=loss.eps_init, eps_end=loss.eps_end, eps_steps=loss.eps_steps)
    return make_ppo(env, lr=optim.lr_actor, gamma=optim.gamma, gae_lambda=loss.gae_lambda,
                    clip_epsilon=loss.clip_epsilon, entropy_coeff=loss.entropy_coeff, critic_coeff=loss.critic_coeff)
