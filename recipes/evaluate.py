"""Evaluate a checkpoint, or a reference policy, on deterministic episodes; write metrics.json and trajectory.png.

    python recipes/evaluate.py checkpoint=runs/gdrs/<date>/checkpoint.pt
    python recipes/evaluate.py checkpoint=runs/gdrs/<date>/checkpoint.pt mode_draws=16   # GDRS: the policy's mode
    python recipes/evaluate.py policy=random          # uniform random policy on the default scenario
    python recipes/evaluate.py policy=hover env.num_gts=5
    python recipes/evaluate.py policy=centroid        # also policy=greedy / policy=dp (solved for the layout)

With a checkpoint, the scenario and agent come from the checkpoint's own config (the env group
of this recipe is then ignored); its layout is the training one for layout=fixed and held-out
layouts from ``layout_seed`` for layout=random.
"""

from __future__ import annotations

import json
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from rsma_torchrl.envs.metrics import episode_metrics
from rsma_torchrl.plotting import plot_trajectory
from rsma_torchrl.solvers import REFERENCE_POLICIES, reference_policy
from rsma_torchrl.trainers.builders import MAX_MODE_DRAWS, env_seed, make_agent, make_env, seed_everything
from rsma_torchrl.trainers.checkpoint import read_checkpoint
from rsma_torchrl.trainers.evaluation import eval_optima, evaluate, trajectory
from rsma_torchrl.trainers.hydra_config import refuse_unknown_keys

POLICIES = ("checkpoint", *REFERENCE_POLICIES)


def build(cfg: DictConfig):
    """The eval env and the policy named by ``cfg.policy``."""
    if cfg.policy not in POLICIES:
        raise ValueError(f"policy={cfg.policy!r} is invalid: must be one of {POLICIES}")
    if cfg.policy != "checkpoint":
        seed = cfg.layout_seed if cfg.env.layout == "random" else cfg.seed
        env = make_env(cfg, cfg.episodes, seed)
        return env, reference_policy(cfg.policy, env), cfg.policy
    if cfg.checkpoint is None:
        raise ValueError("checkpoint=None is invalid with policy=checkpoint: give checkpoint=PATH")
    state = read_checkpoint(cfg.checkpoint)
    train_cfg = OmegaConf.create(state["config"])
    train_cfg.device = cfg.device
    draws = cfg.mode_draws
    if draws is not None:
        if isinstance(draws, bool) or not isinstance(draws, int) or not 1 <= draws <= MAX_MODE_DRAWS:
            raise ValueError(f"mode_draws={draws!r} is invalid: must be null or an integer in [1, {MAX_MODE_DRAWS}]")
        train_cfg.eval.mode_draws = draws
    seed = cfg.layout_seed if train_cfg.env.layout == "random" else env_seed(train_cfg)
    env = make_env(train_cfg, cfg.episodes, seed)
    agent = make_agent(train_cfg, env)
    agent.loss.load_state_dict(state["agent_state"]["loss"])
    return env, agent.eval_policy, agent.name


@hydra.main(config_path="conf", config_name="evaluate", version_base=None)
def main(cfg: DictConfig) -> None:
    refuse_unknown_keys()
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    seed_everything(cfg.seed)
    env, policy, name = build(cfg)
    optima = eval_optima(env) if cfg.optimality else None
    metrics, rollout = evaluate(policy, env, deterministic=cfg.deterministic, optima=optima)
    per_episode = {k: v.float().tolist() for k, v in episode_metrics(rollout).items()}
    path = trajectory(rollout, env)
    report = {"policy": name, "checkpoint": cfg.checkpoint, "scenario": env.config.__dict__, "metrics": metrics,
              "episodes": per_episode, "trajectory": path}
    (run_dir / "metrics.json").write_text(json.dumps(report, indent=2, default=list))
    plot_trajectory(path, run_dir / "trajectory.png", title=f"{name}: eta = {metrics['eta']:.3f} kbit/J")
    print(json.dumps({"policy": name, **metrics}))


if __name__ == "__main__":
    main()
