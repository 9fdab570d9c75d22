"""One experiment job: train an agent, or evaluate a reference policy, and record what the job was.

Every job leaves in its run directory ``eval.json`` (final deterministic evaluation), ``trajectory.json``
(the first evaluation episode's path) and ``experiment.json`` (figure, profile, method, seed, the
figure's swept parameters and the node that ran it), which is all that ``rsma_torchrl.experiments.aggregate``
reads, with the run's curves.csv.
"""

from __future__ import annotations

import json
import socket
import sys
import time
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf
from tensordict.nn import TensorDictModuleBase

from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.solvers import reference_policy
from rsma_torchrl.trainers.builders import held_out_seeds, make_eval_env, scenario, seed_everything
from rsma_torchrl.trainers.checkpoint import read_checkpoint
from rsma_torchrl.trainers.evaluation import eval_optima, evaluate, per_episode, trajectory
from rsma_torchrl.trainers.loops import train
from rsma_torchrl.trainers.provenance import git_state
from rsma_torchrl.trainers.run import member_dirs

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
    optima = eval_optima(env) if cfg.eval.optimality else None
    metrics, rollout = evaluate(method_policy(cfg, env), env, optima=optima)
    result = {"agent": cfg.method.name, "wall_s": time.perf_counter() - start, **metrics}
    if cfg.env.layout == "random":  # each copy is a held-out layout: report each, as a training run does
        result["held_out"] = {"layouts": cfg.eval.layouts, "seeds": held_out_seeds(cfg), **per_episode(rollout, optima)}
    (run_dir / "eval.json").write_text(json.dumps(result, indent=2))
    (run_dir / "trajectory.json").write_text(json.dumps(trajectory(rollout, env)))
    return result


def node_name() -> str:
    """The Ray node id of the worker running this job (hydra/launcher=ray, ray_cluster), else the host name."""
    ray = sys.modules.get("ray")
    if ray is not None and ray.is_initialized():
        return ray.get_runtime_context().get_node_id()
    return socket.gethostname()


def train_in_chunks(cfg: DictConfig, run_dir: Path) -> dict[str, float]:
    """Train to ``episodes`` in processes of ``chunk_episodes`` (all at once for null), each resuming the last
    one's checkpoint, so a long job can be stopped and continued (resume is exact: the result is the
    uninterrupted run's). A job whose directory already holds a checkpoint of this configuration continues it;
    one whose eval.json is at the budget is done and returns it; results without a checkpoint are refused."""
    result = (run_dir if cfg.population == 1 else run_dir / "member_0") / "eval.json"
    if result.is_file() and json.loads(result.read_text())["episodes"] >= cfg.episodes:
        return json.loads(result.read_text())
    checkpoint = run_dir / "checkpoint.pt"
    if checkpoint.is_file():
        done = read_checkpoint(checkpoint)["counters"]["episodes"]
    elif result.is_file():
        raise FileExistsError(f"{run_dir} holds results but no checkpoint to continue them from: delete it to "
                              f"train {cfg.method.name} from the start")
    else:
        done = 0
    chunk = cfg.get("chunk_episodes") or cfg.episodes
    if not (isinstance(chunk, int) and chunk >= 1):
        raise ValueError(f"chunk_episodes={chunk!r} is invalid: must be null or an integer >= 1")
    while True:
        target = min(done + chunk, cfg.episodes)
        resume = str(checkpoint) if done else cfg.resume
        metrics = train(OmegaConf.merge(cfg, {"episodes": target, "resume": resume}), run_dir)
        done = target
        if done >= cfg.episodes:
            return metrics


def run_experiment(cfg: DictConfig, run_dir: Path) -> dict[str, float]:
    """Run the job ``cfg.method`` names in ``run_dir`` and write its experiment.json.

    With ``population`` = P > 1 the job is the P seeds ``seed``, ..., ``seed + P - 1`` of its grid point:
    one population training (``trainers.loops``), or P evaluations of a reference policy, each member
    writing a single run's files (experiment.json with its own seed) to ``member_<i>/``.
    """
    if cfg.method.kind not in METHOD_KINDS:
        raise ValueError(f"method.kind={cfg.method.kind!r} is invalid: must be one of {METHOD_KINDS}")
    population = cfg.population
    if not (isinstance(population, int) and not isinstance(population, bool) and population >= 1):
        raise ValueError(f"population={population!r} is invalid: must be an integer >= 1")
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
    members = member_dirs(run_dir, population)
    for member, directory in enumerate(members):
        directory.mkdir(parents=True, exist_ok=True)
        record = {"figure": cfg.figure.name, "profile": cfg.profile.name, "method": cfg.method.name,
                  "kind": cfg.method.kind, "seed": cfg.seed + member, "params": params, "node": node_name(),
                  **git_state()}
        (directory / "experiment.json").write_text(json.dumps(record, indent=2))
    if cfg.method.kind == "train":
        return train_in_chunks(cfg, run_dir)
    results = [evaluate_reference(OmegaConf.merge(cfg, {"seed": cfg.seed + member, "population": 1}), directory)
               for member, directory in enumerate(members)]
    return results[0]
