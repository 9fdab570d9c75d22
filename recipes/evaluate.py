"""Evaluate a checkpoint, a policy file, or a reference policy, on deterministic episodes; write metrics.json and
trajectory.png.

    python recipes/evaluate.py checkpoint=runs/gdrs/<date>/checkpoint.pt
    python recipes/evaluate.py checkpoint=results/demonstrations/imitation-mlp-500/seed_0/policy.pt \
        layouts=fixed layout_seed=0 episodes=20                            # an imitation run's policy file
    python recipes/evaluate.py checkpoint=<policy.pt> exact_allocation=true ...  # its motions, the exact allocation
    python recipes/evaluate.py checkpoint=runs/gdrs/<date>/checkpoint.pt mode_draws=16   # GDRS: the policy's mode
    python recipes/evaluate.py policy=random          # uniform random policy on the default scenario
    python recipes/evaluate.py policy=hover env.num_gts=5
    python recipes/evaluate.py policy=centroid        # also policy=greedy / policy=dp (solved for the layout)

With a checkpoint, the scenario and agent come from the checkpoint's own config (the env group
of this recipe is then ignored); its layout is the training one for layout=fixed and held-out
layouts from ``layout_seed`` for layout=random: one draw of ``episodes`` layouts (layouts=drawn), or the
fixed layout of each seed layout_seed .. layout_seed + episodes - 1 (layouts=fixed). A policy file (what
recipes/imitate.py writes: one policy for every layout) is judged on held-out layouts the same way, on the scenario
it was cloned on. ``exact_allocation=true`` keeps any policy's motion and solves each slot's offloading and powers
exactly where it leads (``ExactAllocationPolicy``):

    python recipes/evaluate.py checkpoint=<cross-layout run>/checkpoint.pt layouts=fixed layout_seed=0 episodes=20
    python recipes/evaluate.py policy=centroid env.layout=random layouts=fixed layout_seed=0 episodes=20
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from rsma_torchrl.analysis.plotting import plot_trajectory
from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.metrics import episode_metrics
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.envs.terminals import fixed_layouts
from rsma_torchrl.objectives.policy_file import acting_policy, is_policy_file, read_policy
from rsma_torchrl.solvers import REFERENCE_POLICIES, ExactAllocationPolicy, reference_policy
from rsma_torchrl.solvers.exact_allocation import with_exact_allocation
from rsma_torchrl.trainers.builders import make_agent, seed_everything
from rsma_torchrl.trainers.checkpoint import read_checkpoint
from rsma_torchrl.trainers.evaluation import eval_optima, evaluate, trajectory
from rsma_torchrl.trainers.hydra_config import one_line_errors, refuse_unknown_keys, scenario
from rsma_torchrl.trainers.sections import MAX_MODE_DRAWS
from rsma_torchrl.trainers.training_config import TrainingConfig

POLICIES = ("checkpoint", *REFERENCE_POLICIES)
LAYOUTS = ("drawn", "fixed")


def held_out_env(cfg: DictConfig, scenario: ScenarioConfig, seed: int) -> RsmaMecEnv:
    """The env of ``cfg.episodes`` copies of ``scenario``: the layout of ``seed`` for a scenario with one layout;
    for layout=random the held-out layouts of ``cfg.layout_seed`` (``cfg.layouts``), pinned."""
    if cfg.layouts not in LAYOUTS:
        raise ValueError(f"layouts={cfg.layouts!r} is invalid: must be one of {LAYOUTS}")
    if not scenario.random_layouts:
        if cfg.layouts != "drawn":
            raise ValueError("layouts='fixed' is invalid unless the scenario has env.layout=random")
        return RsmaMecEnv(scenario, batch_size=cfg.episodes, device=cfg.device, seed=seed)
    env = RsmaMecEnv(scenario, batch_size=cfg.episodes, device=cfg.device, seed=cfg.layout_seed)
    if cfg.layouts == "fixed":
        env.pin_terminals(fixed_layouts(env.config, list(range(cfg.layout_seed, cfg.layout_seed + cfg.episodes)),
                                        env.device))
    else:
        env.pin_terminals(env.terminals)
    return env


def build(cfg: DictConfig):
    """The eval env and the policy named by ``cfg.policy``."""
    if cfg.policy not in POLICIES:
        raise ValueError(f"policy={cfg.policy!r} is invalid: must be one of {POLICIES}")
    if cfg.policy != "checkpoint":
        env = held_out_env(cfg, scenario(cfg), cfg.seed)
        return env, reference_policy(cfg.policy, env), cfg.policy
    if cfg.checkpoint is None:
        raise ValueError("checkpoint=None is invalid with policy=checkpoint: give checkpoint=PATH")
    if is_policy_file(cfg.checkpoint):  # one policy for every layout: judged on held-out layouts
        stored = read_policy(cfg.checkpoint)
        env = held_out_env(cfg, stored["scenario"].replace(layout="random"), cfg.seed)
        return env, acting_policy(stored, env), "/".join(Path(cfg.checkpoint).resolve().parts[-3:-1])
    state = read_checkpoint(cfg.checkpoint)
    trained = TrainingConfig.of(state["config"]).replace(device=cfg.device)
    draws = cfg.mode_draws
    if draws is not None:
        if isinstance(draws, bool) or not isinstance(draws, int) or not 1 <= draws <= MAX_MODE_DRAWS:
            raise ValueError(f"mode_draws={draws!r} is invalid: must be null or an integer in [1, {MAX_MODE_DRAWS}]")
        trained = trained.replace(eval=dataclasses.replace(trained.eval, mode_draws=draws))
    env = held_out_env(cfg, trained.env, trained.effective_env_seed)
    if trained.allocation == "exact":  # as the run was trained and evaluated: the env solves the allocation
        env = with_exact_allocation(env)
    agent = make_agent(trained, env)
    agent.load_weights(state["agent_state"])
    return env, agent.eval_policy, agent.name


@hydra.main(config_path="conf", config_name="evaluate", version_base=None)
@one_line_errors
def main(cfg: DictConfig) -> None:
    refuse_unknown_keys()
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    seed_everything(cfg.seed)
    env, policy, name = build(cfg)
    if not isinstance(cfg.exact_allocation, bool):
        raise ValueError(f"exact_allocation={cfg.exact_allocation!r} is invalid: must be true or false")
    if cfg.exact_allocation:
        policy, name = ExactAllocationPolicy(env.config, policy), f"{name} + exact allocation"
    optima = eval_optima(env) if cfg.optimality else None
    metrics, rollout = evaluate(policy, env, deterministic=cfg.deterministic, optima=optima)
    per_episode = {k: v.float().tolist() for k, v in episode_metrics(rollout).items()}
    if optima is not None:
        per_episode["optimality"] = (episode_metrics(rollout)["return"].double() / optima).tolist()
    path = trajectory(rollout, env)
    report = {"policy": name, "checkpoint": cfg.checkpoint, "scenario": env.config.__dict__, "metrics": metrics,
              "episodes": per_episode, "trajectory": path}
    (run_dir / "metrics.json").write_text(json.dumps(report, indent=2, default=list))
    plot_trajectory(path, run_dir / "trajectory.png", title=f"{name}: eta = {metrics['eta']:.3f} kbit/J")
    print(json.dumps({"policy": name, **metrics}))


if __name__ == "__main__":
    main()
