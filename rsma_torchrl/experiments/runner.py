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
from rsma_torchrl.trainers.builders import make_eval_env, seed_everything
from rsma_torchrl.trainers.checkpoint import read_checkpoint
from rsma_torchrl.trainers.evaluation import eval_optima, evaluate, per_episode, trajectory
from rsma_torchrl.trainers.loops import train
from rsma_torchrl.trainers.member_outputs import member_dirs
from rsma_torchrl.trainers.provenance import git_state
from rsma_torchrl.trainers.run_result import LayoutValues, RunResult
from rsma_torchrl.trainers.training_config import TrainingConfig

METHOD_KINDS = ("train", "heuristic", "reference")
HEURISTICS = ("hover", "centroid")
REFERENCES = ("dp", "greedy")


def method_policy(config: TrainingConfig, env: RsmaMecEnv) -> TensorDictModuleBase:
    """The policy of a ``heuristic`` (hover, centroid) or ``reference`` (the exact DP optimum) method."""
    method = config.extra["method"]
    name = method["name"]
    allowed = HEURISTICS if method["kind"] == "heuristic" else REFERENCES
    if name not in allowed:
        raise ValueError(f"method.name={name!r} is invalid for method.kind={method['kind']!r}: must be one of "
                         f"{allowed}")
    return reference_policy(name, env, method.get("discount", 1.0))


def evaluate_reference(config: TrainingConfig, run_dir: Path) -> RunResult:
    """Evaluate a reference policy on the env of the run's seed; writes eval.json and trajectory.json."""
    seed_everything(config.seed)
    start = time.perf_counter()
    env = make_eval_env(config)
    optima = eval_optima(env) if config.eval.optimality else None
    metrics, rollout = evaluate(method_policy(config, env), env, optima=optima)
    held_out = None
    if config.env.random_layouts:  # each copy is a held-out layout: report each, as a training run does
        held_out = LayoutValues.from_dict({"layouts": config.eval.layouts, "seeds": config.held_out_seeds,
                                           **per_episode(rollout, optima)})
    result = RunResult(config.extra["method"]["name"], time.perf_counter() - start, metrics, held_out=held_out)
    result.write(run_dir / "eval.json")
    (run_dir / "trajectory.json").write_text(json.dumps(trajectory(rollout, env)))
    return result


def node_name() -> str:
    """The Ray node id of the worker running this job (hydra/launcher=ray, ray_cluster), else the host name."""
    ray = sys.modules.get("ray")
    if ray is not None and ray.is_initialized():
        return ray.get_runtime_context().get_node_id()
    return socket.gethostname()


def train_in_chunks(cfg: TrainingConfig | DictConfig, run_dir: Path) -> RunResult:
    """Train to ``episodes`` in processes of ``chunk_episodes`` (all at once for null), each resuming the last
    one's checkpoint, so a long job can be stopped and continued (resume is exact: the result is the
    uninterrupted run's). A job whose directory already holds a checkpoint of this configuration continues it;
    one whose eval.json is at the budget is done and returns it; results without a checkpoint are refused."""
    config = TrainingConfig.of(cfg)
    result = (run_dir if config.population == 1 else run_dir / "member_0") / "eval.json"
    if result.is_file() and (done_result := RunResult.read(result)).episodes >= config.episodes:
        return done_result
    checkpoint = run_dir / "checkpoint.pt"
    if checkpoint.is_file():
        done = read_checkpoint(checkpoint)["counters"]["episodes"]
    elif result.is_file():
        raise FileExistsError(f"{run_dir} holds results but no checkpoint to continue them from: delete it to "
                              f"train {config.extra['method']['name']} from the start")
    else:
        done = 0
    chunk = config.extra.get("chunk_episodes") or config.episodes
    if not (isinstance(chunk, int) and chunk >= 1):
        raise ValueError(f"chunk_episodes={chunk!r} is invalid: must be null or an integer >= 1")
    while True:
        target = min(done + chunk, config.episodes)
        resume = str(checkpoint) if done else config.resume
        metrics = train(config.replace(episodes=target, resume=resume), run_dir)
        done = target
        if done >= config.episodes:
            return metrics


def run_experiment(cfg: DictConfig, run_dir: Path) -> dict[str, float]:
    """Run the job ``method`` names in ``run_dir`` and write its experiment.json.

    With ``population`` = P > 1 the job is the P seeds ``seed``, ..., ``seed + P - 1`` of its grid point:
    one population training (``trainers.loops``), or P evaluations of a reference policy, each member
    writing a single run's files (experiment.json with its own seed) to ``member_<i>/``.
    """
    config = TrainingConfig.of(cfg)
    method, figure = config.extra["method"], config.extra["figure"]
    if method["kind"] not in METHOD_KINDS:
        raise ValueError(f"method.kind={method['kind']!r} is invalid: must be one of {METHOD_KINDS}")
    if config.threads is not None:
        torch.set_num_threads(config.threads)
    params = {}
    for key in figure["params"]:
        value = OmegaConf.select(cfg, key, throw_on_missing=True)
        if value is None:
            raise ValueError(f"figure.params names {key!r}, which is not a field of the config")
        params[key] = OmegaConf.to_container(value) if OmegaConf.is_config(value) else value
    members = member_dirs(run_dir, config.population)
    for member, directory in enumerate(members):
        directory.mkdir(parents=True, exist_ok=True)
        job = {"figure": figure["name"], "profile": config.extra["profile"]["name"], "method": method["name"],
               "kind": method["kind"], "seed": config.seed + member, "params": params, "node": node_name(),
               **git_state()}
        (directory / "experiment.json").write_text(json.dumps(job, indent=2))
    if method["kind"] == "train":
        return train_in_chunks(config, run_dir)
    results = [evaluate_reference(config.replace(seed=config.seed + member, population=1), directory)
               for member, directory in enumerate(members)]
    return results[0]
