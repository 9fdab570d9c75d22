"""Where a cloned policy loses to the optimum: its motions, or its offloading and power choices.

    python studies/allocation_probe.py <policy.pt> [--layouts 20] [--out probe.csv]

On each held-out layout (the fixed layout of env seeds 0 ..), one deterministic episode of the policy as it is, and
one in which the policy picks the motion (move, climb, duration) and every GT's offloading and power are solved
exactly at the position that motion reaches (``ExactAllocationPolicy``, the DP policy's choice after that motion).
Both in % of the layout's DP optimum (from the disk cache, solved once per layout otherwise); ``--out`` writes them
one row per layout. One thread.
"""

from __future__ import annotations

import argparse
import csv
import statistics

import torch

from rsma_torchrl.envs.physics.slot import GroundTerminals
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.objectives.configs import DiffusionActorConfig
from rsma_torchrl.objectives.evaluation_policy import EvaluationPolicy
from rsma_torchrl.objectives.policies import make_policy
from rsma_torchrl.objectives.policy_file import read_policy
from rsma_torchrl.solvers.optimum import dp_optimum
from rsma_torchrl.solvers.policies import ExactAllocationPolicy
from rsma_torchrl.trainers.evaluation import evaluate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("policy")
    parser.add_argument("--layouts", type=int, default=20, help="held-out layouts: env seeds 0 .. layouts - 1")
    parser.add_argument("--out", help="a CSV of layout_seed, policy, exact_allocation (fractions of the optimum)")
    args = parser.parse_args()
    torch.set_num_threads(1)
    stored = read_policy(args.policy)
    cfg, actor = stored["scenario"].replace(layout="fixed"), stored["actor"]
    rows = []
    for seed in range(args.layouts):
        env = RsmaMecEnv(cfg, batch_size=1, seed=seed)
        policy = make_policy(env, actor, mish="fast")
        policy.load_state_dict(stored["weights"])
        acting = EvaluationPolicy(env, policy, actor.eval_seed if isinstance(actor, DiffusionActorConfig) else 0).policy
        optimum = dp_optimum(cfg, GroundTerminals(*(value[0] for value in env.terminals)))["return"]
        alone = evaluate(acting, env)[0]["return"] / optimum
        exact = evaluate(ExactAllocationPolicy(cfg, acting), env)[0]["return"] / optimum
        rows.append((seed, alone, exact))
        print(f"layout {seed}: policy {100 * alone:.1f} %, its motions with the exact allocation {100 * exact:.1f} %",
              flush=True)
    if args.out:
        with open(args.out, "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["layout_seed", "policy", "exact_allocation"])
            writer.writerows(rows)
    for name, column in (("policy", 1), ("its motions + exact allocation", 2)):
        values = [100 * row[column] for row in rows]
        print(f"{name}: mean {statistics.mean(values):.1f} %, worst {min(values):.1f} % over {len(rows)} layouts")


if __name__ == "__main__":
    main()
