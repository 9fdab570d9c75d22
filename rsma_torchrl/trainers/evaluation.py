"""Deterministic evaluation episodes and the 3D trajectory they trace."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.envs import EnvBase, TransformedEnv
from torchrl.envs.utils import ExplorationType, set_exploration_type

from rsma_torchrl.envs.action_space import offload_branches
from rsma_torchrl.envs.metrics import episode_metrics, summarize
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.solvers.optimum import episode_optima
from rsma_torchrl.solvers.solvability import solvable


def rollout_metrics(rollout: TensorDictBase, optima: torch.Tensor | None = None) -> dict[str, float]:
    """The mean episode metrics of a rollout [B, N], and the spread of eta over its B episodes; with the DP
    optimum of each episode's placement (``optima`` [B]), ``optimality``: the mean of return / optimum,
    paired by placement, ``optimality_worst``: its smallest, and ``optimum``: the mean optimum."""
    episodes = episode_metrics(rollout)
    metrics = summarize(episodes)
    metrics["eta_std"] = float(episodes["eta"].std()) if rollout.shape[0] > 1 else 0.0
    if optima is not None:
        ratio = episodes["return"].double() / optima
        metrics["optimality"] = float(ratio.mean())
        metrics["optimality_worst"] = float(ratio.min())
        metrics["optimum"] = float(optima.mean())
    return metrics


def per_episode(rollout: TensorDictBase, optima: torch.Tensor | None = None) -> dict[str, list[float]]:
    """Each of the B episodes' return and eta, and with ``optima`` [B] its optimum and return / optimum: the
    per-layout results of an evaluation on B held-out layouts."""
    episodes = episode_metrics(rollout)
    out = {"return": episodes["return"].double().tolist(), "eta": episodes["eta"].double().tolist()}
    if optima is not None:
        out["optimum"] = optima.double().tolist()
        out["optimality"] = (episodes["return"].double() / optima).tolist()
    return out


def eval_optima(env: RsmaMecEnv) -> torch.Tensor | None:
    """The DP optimum's return for each copy of an env whose placements stay fixed ([B]), or None where the
    DP has no optimum (a random decoding order) or the placements change every episode."""
    cfg = env.config
    if not solvable(cfg) or (cfg.random_layouts and not env.terminals_pinned):
        return None
    return episode_optima(cfg, env.terminals)


def evaluate_members(policy: TensorDictModuleBase, env: RsmaMecEnv, population: int = 1, deterministic: bool = True,
                     optima: torch.Tensor | None = None
                     ) -> list[tuple[dict[str, float], TensorDictBase, torch.Tensor | None]]:
    """One episode in each of the env's copies, whose batch is ``population`` member-major blocks; each
    member's mean metrics (with ``optimality`` where the copies' DP optima [B] are given), [B / population, N]
    rollout and optima [B / population] (or None)."""
    mode = ExplorationType.DETERMINISTIC if deterministic else ExplorationType.RANDOM
    with torch.no_grad(), set_exploration_type(mode):
        rollout = env.rollout(env.config.num_slots, policy, break_when_any_done=False)
    members = rollout.reshape(population, -1, rollout.shape[-1]).unbind(0)
    optima = [None] * population if optima is None else optima.reshape(population, -1).unbind(0)
    return [(rollout_metrics(member, optimum), member, optimum) for member, optimum in zip(members, optima)]


def evaluate(policy: TensorDictModuleBase, env: RsmaMecEnv, deterministic: bool = True,
             optima: torch.Tensor | None = None) -> tuple[dict[str, float], TensorDictBase]:
    """One episode in each of the env's B copies; returns mean metrics and the [B, N] rollout."""
    metrics, rollout, _ = evaluate_members(policy, env, 1, deterministic, optima)[0]
    return metrics, rollout


def stepped_actions(env: EnvBase, rollout: TensorDictBase) -> torch.Tensor:
    """The actions the RsmaMecEnv stepped with in ``rollout``: its own, through a transformed env's inverse
    transforms (allocation=exact's allocation, which the rollout's actions do not hold)."""
    return env.transform.inv(rollout.clone(False))["action"] if isinstance(env, TransformedEnv) else rollout["action"]


def trajectory(rollout: TensorDictBase, env: RsmaMecEnv, index: int = 0) -> dict[str, list]:
    """Env ``index``'s path: start and every slot's UAV position (m), GT positions, offload decisions."""
    ep = rollout[index]
    k = env.config.num_gts
    actions = env.action_branches.decode(stepped_actions(env, ep))
    path = torch.cat([ep["uav_position"][:1], ep["next", "uav_position"]], dim=0)
    return {
        "uav_position": path.tolist(),
        "gt_position": ep["gt_position"][0].tolist(),
        "offload": actions[:, offload_branches(k)].tolist(),
        "duration": ep["next", "duration"].squeeze(-1).tolist(),
        "area": [env.config.area_x, env.config.area_y, env.config.h_max],
    }
