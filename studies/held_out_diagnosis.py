"""Where a cross-layout policy loses against the optimum on held-out layouts: its episode beside the DP optimum's.

    python studies/held_out_diagnosis.py results/generalisation/generalise/sac_mlp/member_0/checkpoint.pt \\
        --layouts 0 4 13

For each held-out layout (the fixed layout of that seed) the policy's deterministic episode and the exact DP
optimum's, side by side: return, energy (J), data processed (kbit), the mean slot duration (s), the mean
altitude (m), the share of GT-slots offloading, the smallest final task progress over the GTs (C2 needs 1) and
the constraint violations. Prints a markdown table (one row per layout and policy).
"""

from __future__ import annotations

import argparse

import torch
from torchrl.envs.utils import ExplorationType, set_exploration_type

from rsma_torchrl.envs.action_space import offload_branches
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.envs.terminals import fixed_layouts
from rsma_torchrl.solvers import reference_policy
from rsma_torchrl.trainers.builders import make_agent
from rsma_torchrl.trainers.checkpoint import read_checkpoint
from rsma_torchrl.trainers.training_config import TrainingConfig

COLUMNS = ("layout", "policy", "return", "energy", "processed", "duration", "altitude", "offloading", "progress_min",
           "violations")


def episode(env: RsmaMecEnv, policy) -> dict[str, float]:
    """One deterministic episode of ``policy`` on ``env`` (one copy), summarised."""
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        rollout = env.rollout(env.config.num_slots, policy, break_when_any_done=False)[0]
    nxt = rollout["next"]
    offload = env.action_branches.decode(rollout["action"])[:, offload_branches(env.config.num_gts)]
    return {"return": float(nxt["reward"].sum()), "energy": float(nxt["energy"].sum()),
            "processed": float(nxt["processed"].sum()), "duration": float(nxt["duration"].mean()),
            "altitude": float(nxt["uav_position"][:, 2].mean()), "offloading": float((offload > 0).float().mean()),
            "progress_min": float(nxt["task_progress"][-1].min()), "violations": float(nxt["violation"].sum())}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("checkpoint", help="a cross-layout member's checkpoint.pt")
    parser.add_argument("--layouts", type=int, nargs="+", required=True, help="held-out layout seeds")
    args = parser.parse_args()
    state = read_checkpoint(args.checkpoint)
    trained = TrainingConfig.of(state["config"])
    config = trained.env
    print("| " + " | ".join(COLUMNS) + " |")
    print("|" + "---|" * len(COLUMNS))
    for seed in args.layouts:
        terminals = fixed_layouts(config, [seed], "cpu")
        env = RsmaMecEnv(config, batch_size=1, seed=seed)
        env.pin_terminals(terminals)
        agent = make_agent(trained, env)
        agent.load_weights(state["agent_state"])
        optimum_env = RsmaMecEnv(config.replace(layout="fixed"), batch_size=1, seed=seed)  # the same layout
        rows = {"policy": episode(env, agent.eval_policy), "optimum": episode(optimum_env, reference_policy(
            "dp", optimum_env))}
        for name, row in rows.items():
            cells = [str(seed), name] + [f"{row[key]:.3g}" for key in COLUMNS[2:]]
            print("| " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
