"""A learned policy's time per decision against one exact DP solve of a new layout, measured in the same run.

    python benchmarks/imitation_inference.py results/demonstrations/imitation-mlp/seed_0/policy.pt [--layouts 3]
    python benchmarks/imitation_inference.py results/any_k/set-k3-5-8/seed_0/policy.pt --num-gts 3 10 20 --layouts 0

The policy (an imitation run's policy.pt) acts on one env copy at a time (B = 1, the deployed case) and on a batch
of 20 held-out layouts, alone and wrapped in ExactAllocationPolicy (its motion, each slot's allocation solved where
the motion leads); the DP solves the allocation table and the backward induction of layouts it has not seen
(an empty cache directory), each as ``dp_optimum`` would on a miss. One thread. ``--num-gts`` times a set actor's
policy file at other K (one line each); ``--layouts 0`` skips the DP.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time

import torch
from tensordict import TensorDict

from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.imitation.demonstrations import layouts_env
from rsma_torchrl.objectives.configs import DiffusionActorConfig
from rsma_torchrl.objectives.evaluation_policy import EvaluationPolicy
from rsma_torchrl.objectives.policies import make_policy
from rsma_torchrl.objectives.policy_file import read_policy
from rsma_torchrl.solvers.policies import ExactAllocationPolicy


def per_call(function, repeats: int) -> float:
    """The median seconds of one call over ``repeats`` calls (after 10 warm-up calls)."""
    for _ in range(10):
        function()
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def decision_times(stored: dict, cfg, repeats: int) -> tuple[float, float, float]:
    """Seconds of one decision of the stored policy on scenario ``cfg``: at B = 1, for a batch of 20 layouts, and
    wrapped in ExactAllocationPolicy at B = 1."""
    actor = stored["actor"]
    env = layouts_env(cfg, range(20))
    policy = make_policy(env, actor, mish="fast")
    policy.load_state_dict(stored["weights"])
    acting = EvaluationPolicy(env, policy, actor.eval_seed if isinstance(actor, DiffusionActorConfig) else 0).policy
    state = env.reset()
    observation = state["observation"]
    with torch.no_grad():
        one = per_call(lambda: acting(TensorDict({"observation": observation[:1]}, [1])), repeats)
        batch = per_call(lambda: acting(TensorDict({"observation": observation}, [20])), repeats)
        hybrid = ExactAllocationPolicy(cfg, acting)
        exact = per_call(lambda: hybrid(state[:1].clone()), max(10, repeats // 10))
    return one, batch, exact


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("policy")
    parser.add_argument("--layouts", type=int, default=3, help="new layouts the DP solves (seeds 900000 ..)")
    parser.add_argument("--repeats", type=int, default=300)
    parser.add_argument("--num-gts", type=int, nargs="+", default=[], help="time the policy at these K (set actor)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    stored = read_policy(args.policy)
    actor = stored["actor"]
    for k in args.num_gts or [stored["scenario"].num_gts]:
        cfg = stored["scenario"].replace(num_gts=k)
        one, batch, exact = decision_times(stored, cfg, args.repeats)
        print(f"K = {k}: policy ({actor.name} actor), one decision at B = 1: {1e3 * one:.3f} ms; a batch of 20 "
              f"layouts: {1e3 * batch:.3f} ms ({1e3 * batch / 20:.3f} ms a decision); with ExactAllocationPolicy at "
              f"B = 1: {1e3 * exact:.3f} ms")
    if not args.layouts:
        return
    os.environ["RSMA_TORCHRL_CACHE"] = tempfile.mkdtemp(prefix="rsma-torchrl-benchmark-cache-")
    from rsma_torchrl.solvers.references import reference_policy  # noqa: E402 (after the cache is pointed away)

    solves = []
    for seed in range(900_000, 900_000 + args.layouts):
        layout = RsmaMecEnv(cfg.replace(layout="fixed"), batch_size=1, seed=seed)
        start = time.perf_counter()
        reference_policy("dp", layout)
        solves.append(time.perf_counter() - start)
    solve = statistics.median(solves)
    print(f"DP solve of a new layout (allocation table + induction), median of {args.layouts}: {solve:.2f} s "
          f"({', '.join(f'{s:.2f}' for s in solves)})")
    print(f"a whole episode of {cfg.num_slots} decisions at B = 1: {1e3 * cfg.num_slots * one:.1f} ms, "
          f"{solve / (cfg.num_slots * one):.0f}x faster than one DP solve")


if __name__ == "__main__":
    main()
