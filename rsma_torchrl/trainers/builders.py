"""Build the env and the agent of a recipe's Hydra config, checking every training field first."""

from __future__ import annotations

import math
import random
from typing import Any

import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf

from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.physics.slot import GroundTerminals
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.envs.terminals import fixed_layouts, seeded_terminals
from rsma_torchrl.modules.activations import MISH_IMPLEMENTATIONS
from rsma_torchrl.modules.diffusion import BETA_MAX, BETA_MIN, DENOISING_STEPS
from rsma_torchrl.modules.pairwise import CRITIC_PAIRS
from rsma_torchrl.modules.population import with_member_state
from rsma_torchrl.objectives import ACTORS, Agent, make_dqn, make_gdrs, make_ppo
from rsma_torchrl.objectives.gdrs import CRITIC_COMBINE
from rsma_torchrl.path_names import check_path_name

LOSSES = ("sac", "dqn", "ppo")
MAX_SEED = 2**63 - 1
MAX_DENOISING_STEPS = 1000
MAX_POPULATION = 4096
MAX_MODE_DRAWS = 4096
LOSS_NOISE = ("fixed", "fresh")  # the diffusion chain's noise in the SAC loss (objectives.gdrs.make_gdrs)
EVAL_LAYOUTS = ("drawn", "fixed")  # env.layout=random's held-out layouts (make_eval_env)


def _fail(field: str, value: Any, allowed: str) -> None:
    raise ValueError(f"{field}={value!r} is invalid: {allowed}")


def _integer(cfg: DictConfig, field: str, low: int, high: int | None = None) -> None:
    value = OmegaConf.select(cfg, field)
    ok = isinstance(value, int) and not isinstance(value, bool) and value >= low and (high is None or value <= high)
    if not ok:
        _fail(field, value, f"must be an integer >= {low}" + ("" if high is None else f" and <= {high}"))


def _number(cfg: DictConfig, field: str, low: float, high: float = math.inf, low_open: bool = False) -> None:
    value = OmegaConf.select(cfg, field)
    ok = (isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
          and (value > low if low_open else value >= low) and value <= high)
    if not ok:
        bounds = f"{'(' if low_open else '['}{low:g}, {high:g}]"
        _fail(field, value, f"must be a finite number in {bounds}")


def _boolean(cfg: DictConfig, field: str) -> None:
    if not isinstance(OmegaConf.select(cfg, field), bool):
        _fail(field, OmegaConf.select(cfg, field), "must be true or false")


def _optional_string(cfg: DictConfig, field: str) -> None:
    value = OmegaConf.select(cfg, field)
    if value is not None and not isinstance(value, str):
        _fail(field, value, "must be null or a string")


def validate_training_config(cfg: DictConfig) -> None:
    """Raise ValueError naming the first bad training field and its allowed range (the env's fields are
    checked by ScenarioConfig)."""
    if cfg.loss.name not in LOSSES:
        _fail("loss.name", cfg.loss.name, f"must be one of {LOSSES}")
    if cfg.actor.name not in ACTORS:
        _fail("actor.name", cfg.actor.name, f"must be one of {ACTORS}")
    if cfg.mish not in MISH_IMPLEMENTATIONS:
        _fail("mish", cfg.mish, f"must be one of {MISH_IMPLEMENTATIONS}")
    if cfg.loss.name == "sac" and cfg.actor.name == "diffusion":
        _integer(cfg, "actor.denoising_steps", 1, MAX_DENOISING_STEPS)
        _integer(cfg, "actor.eval_seed", 0, MAX_SEED)
        _number(cfg, "actor.beta_min", 0.0, 1e3, low_open=True)
        _number(cfg, "actor.beta_max", cfg.actor.beta_min, 1e3)
        _boolean(cfg, "actor.eps_tanh")
        _number(cfg, "actor.saturation_penalty", 0.0, 1e6)
        if cfg.actor.saturation_penalty > 0 and not cfg.actor.eps_tanh:
            _fail("actor.saturation_penalty", cfg.actor.saturation_penalty, "must be 0 with actor.eps_tanh=false "
                  "(it penalises the saturation of the chain's tanh)")
        if cfg.actor.loss_noise not in LOSS_NOISE:
            _fail("actor.loss_noise", cfg.actor.loss_noise, f"must be one of {LOSS_NOISE}")
    if cfg.loss.name in ("sac", "ppo") and cfg.actor.get("logit_bound") is not None:
        _number(cfg, "actor.logit_bound", 0.0, 1e3, low_open=True)
    if cfg.actor.name != "diffusion" and cfg.actor.get("saturation_penalty", 0):
        _fail("actor.saturation_penalty", cfg.actor.saturation_penalty, "must be 0 unless actor=diffusion")
    if cfg.loss.name == "sac" and cfg.actor.get("logit_scale") is not None:
        if cfg.actor.name != "diffusion":
            _fail("actor.logit_scale", cfg.actor.logit_scale, "must be null unless actor=diffusion")
        _number(cfg, "actor.logit_scale", 0.0, 1e3, low_open=True)
        _boolean(cfg, "actor.learn_logit_scale")
    if cfg.actor.get("ema_decay", 0.0) != 0.0:
        _number(cfg, "actor.ema_decay", 0.0, 1.0, low_open=True)
        if cfg.actor.ema_decay >= 1.0:
            _fail("actor.ema_decay", cfg.actor.ema_decay, "must be < 1 (1 would never move the average)")
        if cfg.loss.name != "sac":
            _fail("actor.ema_decay", cfg.actor.ema_decay, "must be 0 unless loss=sac (the SAC actor's weights "
                  "are averaged for evaluation)")
    _integer(cfg, "seed", 0, MAX_SEED)
    _integer(cfg, "population", 1, MAX_POPULATION)
    if cfg.seed + cfg.population - 1 > MAX_SEED:
        _fail("seed", cfg.seed, f"must be <= {MAX_SEED} - (population - 1): member i trains with seed + i")
    if cfg.get("env_seed") is not None:
        _integer(cfg, "env_seed", 0, MAX_SEED - (cfg.population - 1))
    _boolean(cfg, "flush_denormals")
    _boolean(cfg, "eval.optimality")
    _boolean(cfg, "checkpoint.snapshots")
    for field in ("optim.lr_actor", "optim.lr_critic"):
        _number(cfg, field, 0.0, low_open=True)
    _number(cfg, "optim.gamma", 0.0, 1.0)
    _number(cfg, "optim.updates_per_transition", 0.0, 1e4)
    _integer(cfg, "optim.n_steps", 1, 1000)
    if cfg.loss.name == "ppo" and cfg.optim.n_steps != 1:
        _fail("optim.n_steps", cfg.optim.n_steps,
              "must be 1 with loss=ppo: PPORS's returns are GAE's (loss.gae_lambda)")
    for field in ("episodes", "num_envs", "replay.batch_size", "replay.size", "collector.steps_per_batch",
                  "eval.episodes", "eval.every_episodes", "checkpoint.every_episodes", "logger.log_interval"):
        _integer(cfg, field, 1)
    _integer(cfg, "collector.init_random_steps", 0)
    _integer(cfg, "eval.layout_seed", 0, MAX_SEED)
    _validate_held_out(cfg)
    _integer(cfg, "eval.noise_seeds", 0, 1000)
    if "mode_draws" in cfg.eval:
        _integer(cfg, "eval.mode_draws", 1, MAX_MODE_DRAWS)
        if cfg.eval.mode_draws > 1 and not (cfg.loss.name == "sac" and cfg.actor.name == "diffusion"):
            _fail("eval.mode_draws", cfg.eval.mode_draws, "must be 1 unless loss=sac and actor=diffusion: the "
                  "mode of the other policies is exact and needs no draws")
    if cfg.replay.size < cfg.replay.batch_size:
        _fail("replay.size", cfg.replay.size, f"must be >= replay.batch_size={cfg.replay.batch_size}, or no "
              "minibatch can ever be drawn")
    _optional_string(cfg, "resume")
    _optional_string(cfg, "exp_name")
    if cfg.exp_name is not None:
        check_path_name("exp_name", cfg.exp_name)
    _validate_loss(cfg)
    if cfg.device not in ("cpu", "cuda") and not str(cfg.device).startswith("cuda:"):
        _fail("device", cfg.device, "must be 'cpu', 'cuda' or 'cuda:N'")
    if str(cfg.device).startswith("cuda") and not torch.cuda.is_available():
        _fail("device", cfg.device, "CUDA is not available on this machine; use device=cpu")


def held_out_seeds(cfg: DictConfig) -> list[int]:
    """The seeds of env.layout=random's held-out layouts: ``eval.layout_seed`` (drawn), or one per layout (fixed)."""
    if cfg.eval.get("layouts", "drawn") == "fixed":
        return list(range(cfg.eval.layout_seed, cfg.eval.layout_seed + cfg.eval.episodes))
    return [cfg.eval.layout_seed]


def training_seeds(cfg: DictConfig) -> list[int]:
    """The seeds of the generators the training envs draw their layouts from (one per member)."""
    return list(range(env_seed(cfg), env_seed(cfg) + cfg.population))


def _validate_held_out(cfg: DictConfig) -> None:
    """eval.layouts, and with env.layout=random held-out layouts whose seeds the training never uses."""
    layouts = cfg.eval.get("layouts", "drawn")
    if layouts not in EVAL_LAYOUTS:
        _fail("eval.layouts", layouts, f"must be one of {EVAL_LAYOUTS}")
    if cfg.env.layout != "random":
        if layouts != "drawn":
            _fail("eval.layouts", layouts, "must be 'drawn' unless env.layout=random: a run on one layout is "
                  "evaluated on it")
        return
    if cfg.eval.layout_seed + cfg.eval.episodes - 1 > MAX_SEED:
        _fail("eval.layout_seed", cfg.eval.layout_seed, f"must be <= {MAX_SEED} - (eval.episodes - 1)")
    shared = sorted(set(held_out_seeds(cfg)) & set(training_seeds(cfg)))
    if shared:
        train = training_seeds(cfg)
        _fail("env_seed", env_seed(cfg), f"draws training layouts from seeds {train[0]}..{train[-1]}, which the "
              f"held-out layouts (eval.layout_seed={cfg.eval.layout_seed}, eval.layouts={layouts}) use too "
              f"({shared[:5]}): give an env_seed whose seeds env_seed .. env_seed + population - 1 are not theirs")


def _validate_loss(cfg: DictConfig) -> None:
    """The options of the loss group ``cfg.loss.name`` selects."""
    name = cfg.loss.name
    if name in ("sac", "dqn"):
        _number(cfg, "loss.tau", 0.0, 1.0, low_open=True)
    if name == "sac":
        _number(cfg, "loss.alpha", 0.0, 1e6, low_open=True)
        _boolean(cfg, "loss.learn_alpha")
        _number(cfg, "loss.lr_alpha", 0.0, low_open=True)
        _number(cfg, "loss.target_entropy_fraction", 0.0, 1.0)
        _integer(cfg, "loss.num_critics", 1, 10)
        if cfg.loss.get("critic_pairs", "none") not in CRITIC_PAIRS:  # absent: a checkpoint from before the option
            _fail("loss.critic_pairs", cfg.loss.get("critic_pairs"), f"must be one of {CRITIC_PAIRS}")
        if cfg.loss.get("critic_combine", "min") not in CRITIC_COMBINE:
            _fail("loss.critic_combine", cfg.loss.get("critic_combine"), f"must be one of {CRITIC_COMBINE}")
    elif name == "dqn":
        _boolean(cfg, "loss.double_dqn")
        _number(cfg, "loss.eps_init", 0.0, 1.0)
        _number(cfg, "loss.eps_end", 0.0, 1.0)
        _integer(cfg, "loss.eps_steps", 1)
    else:
        for field in ("loss.steps_per_batch", "loss.epochs", "loss.minibatch_size"):
            _integer(cfg, field, 1)
        _number(cfg, "loss.clip_epsilon", 0.0, 1.0, low_open=True)
        _number(cfg, "loss.entropy_coeff", 0.0, 1e6)
        _number(cfg, "loss.critic_coeff", 0.0, 1e6)
        _number(cfg, "loss.gae_lambda", 0.0, 1.0)
        _number(cfg, "loss.max_grad_norm", 0.0, low_open=True)


def seed_everything(seed: int) -> None:
    """Seed python, numpy and torch."""
    random.seed(seed)
    np.random.seed(seed)
    torch.manual_seed(seed)


def env_seed(cfg: DictConfig) -> int:
    """The seed of a run's env (its layout and tasks, the random decoding order): ``env_seed``, or ``seed``
    when that is null (or absent, in configs written before it existed). A second training seed of the same
    layouts keeps ``env_seed`` and changes ``seed``, which seeds the agent's weights and exploration."""
    value = cfg.get("env_seed")
    return cfg.seed if value is None else value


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
    if cfg.eval.get("layouts", "drawn") == "fixed":
        one = fixed_layouts(env.config, held_out_seeds(cfg), env.device)
        env.pin_terminals(GroundTerminals(*(x.repeat(population, *([1] * (x.dim() - 1))) for x in one)))
    else:
        env.pin_terminals(seeded_terminals(env.config, cfg.eval.episodes, [cfg.eval.layout_seed] * population,
                                           env.device))
    return env


def make_agent(cfg: DictConfig, env: RsmaMecEnv, population: int = 1) -> Agent:
    """GDRS (loss=sac, actor=diffusion|mlp), DQNRS (loss=dqn) or PPORS (loss=ppo) on this env, as
    ``population`` independent agents; member i starts from the weights of a single run seeded
    ``cfg.seed + i`` (and the global RNGs are left seeded with ``cfg.seed``)."""
    agent = _build_agent(cfg, env, population)
    if population > 1:
        member_env = RsmaMecEnv(env.config, batch_size=1, device=env.device)
        for member in range(population):
            seed_everything(cfg.seed + member)
            single = _build_agent(cfg, member_env, 1).loss.state_dict()
            agent.loss.load_state_dict(with_member_state(agent.loss.state_dict(), single, member, population))
        seed_everything(cfg.seed)
    return agent


def _build_agent(cfg: DictConfig, env: RsmaMecEnv, population: int) -> Agent:
    optim, loss = cfg.optim, cfg.loss
    if loss.name == "sac":
        return make_gdrs(env, actor=cfg.actor.name, denoising_steps=cfg.actor.get("denoising_steps", DENOISING_STEPS),
                         beta_min=cfg.actor.get("beta_min", BETA_MIN), beta_max=cfg.actor.get("beta_max", BETA_MAX),
                         lr_actor=optim.lr_actor, lr_critic=optim.lr_critic, gamma=optim.gamma, tau=loss.tau,
                         alpha=loss.alpha, learn_alpha=loss.learn_alpha, lr_alpha=loss.lr_alpha,
                         target_entropy_fraction=loss.target_entropy_fraction,
                         eval_seed=cfg.actor.get("eval_seed", 0), mish=cfg.mish, population=population,
                         logit_bound=cfg.actor.get("logit_bound"), num_critics=loss.get("num_critics", 2),
                         logit_scale=cfg.actor.get("logit_scale"),
                         learn_logit_scale=cfg.actor.get("learn_logit_scale", True),
                         eps_tanh=cfg.actor.get("eps_tanh", True), loss_noise=cfg.actor.get("loss_noise", "fixed"),
                         saturation_penalty=cfg.actor.get("saturation_penalty", 0.0),
                         mode_draws=cfg.eval.get("mode_draws", 1), ema_decay=cfg.actor.get("ema_decay", 0.0),
                         critic_pairs=loss.get("critic_pairs", "none"),
                         critic_combine=loss.get("critic_combine", "min"))
    if loss.name == "dqn":
        return make_dqn(env, lr=optim.lr_critic, gamma=optim.gamma, tau=loss.tau, double_dqn=loss.double_dqn,
                        eps_init=loss.eps_init, eps_end=loss.eps_end, eps_steps=loss.eps_steps, mish=cfg.mish,
                        population=population)
    return make_ppo(env, lr=optim.lr_actor, gamma=optim.gamma, gae_lambda=loss.gae_lambda,
                    clip_epsilon=loss.clip_epsilon, entropy_coeff=loss.entropy_coeff, critic_coeff=loss.critic_coeff,
                    mish=cfg.mish, population=population, logit_bound=cfg.actor.get("logit_bound"))
