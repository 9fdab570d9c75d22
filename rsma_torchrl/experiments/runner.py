"""One experiment job: train an agent, or evaluate a reference policy, and record what the job was.

Every job leaves in its run directory ``eval.json`` (final deterministic evaluation), ``trajectory.json``
(the first evaluation episode's path) and ``experiment.json`` (figure, profile, method, seed and the
figure's swept parameters), which is all that ``rsma_torchrl.experiments.aggregate`` reads, with the
training CSVs.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf
from tensordict.nn import TensorDictModuleBase

from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.solvers import reference_policy
from rsma_torchrl.trainers.builders import make_eval_env, scenario, seed_everything
from rsma_torchrl.trainers.evaluation import evaluate, trajectory
from rsma_torchrl.trainers.loops import train

METHOD_KINDS = ("train", "heuristic", "reference")
HEURISTICS = ("hover", "centroid")
REFERENCES = ("dp", "greedy")


def method_policy(cfg: DictConfig, env: RsmaMecEnv) -> TensorDictModuleBase:
    """The policy of a ``heuristic`` (hover, centroid) or ``reference`` (the exact DP optimum) method."""
    name = cfg.method.name
    allowed = HEURISTICS if cfg.method.kind == "heuristic" else REFERENCES
    if name not in allowed:
        raise ValueError(f"method.name={name!r} is invalid for method.kind={cfg.method.kind!r}: must be one of "
                         f"{allowed}")
    return reference_policy(name, env, cfg.method.get("discount", 1.0))


def evaluate_reference(cfg: DictConfig, run_dir: Path) -> dict[str, float]:
    """Evaluate a reference policy on the env of the run's seed; writes eval.json and trajectory.json."""
    seed_everything(cfg.seed)
    start = time.perf_counter()
    env = make_eval_env(cfg)
    metrics, rollout = evaluate(method_policy(cfg, env), env)
    result = {"agent": cfg.method.name, "wall_s": time.perf_counter() - start, **metrics}
    (run_dir / "eval.json").write_text(json.dumps(result, indent=2))
    (run_dir / "trajectory.json").write_text(json.dumps(trajectory(rollout, env)))
    return result


def run_experiment(cfg: DictConfig, run_dir: Path) -> dict[str, float]:
    """Run the job ``cfg.method`` names in ``run_dir`` and write its experiment.json."""
    if cfg.method.kind not in METHOD_KINDS:
        raise ValueError(f"method.kind={cfg.method.kind!r} is invalid: must be one of {METHOD_KINDS}")
    scenario(cfg)
    if cfg.threads is not None:
        if not (isinstance(cfg.threads, int) and cfg.threads >= 1):
            raise ValueError(f"threads={cfg.threads!r} is invalid: must be null or an integer >= 1")
        torch.set_num_threads(cfg.threads)
    params = {}
    for key in cfg.figure.params:
        value = OmegaConf.select(cfg, key, throw_on_missing=True)
        if value is None:
            raise ValueError(f"figure.params names {key!r}, which is not a field of the config")
        params[key] = OmegaConf.to_container(value) if OmegaConf.is_config(value) else value
    run_dir.mkdir(parents=True, exist_ok=True)
    record = {"figure": cfg.figure.name, "profile": cfg.profile.name, "method": cfg.method.name,
              "kind": cfg.method.kind, "seed": cfg.seed, "params": params}
    (run_dir / "experiment.json").write_text(json.dumps(record, indent=2))
    if cfg.method.kind == "train":
        return train(cfg, run_dir)
    return evaluate_reference(cfg, run_dir)
