"""How far from optimal is each agent? The exact DP optimum and heuristic baselines for one scenario.

    python recipes/reference.py                          # default scenario, seed 0's layout
    python recipes/reference.py env.num_gts=5 out_dir=results/reference/k5

For layout=fixed the layout is the one RsmaMecEnv draws from ``seed`` (the training layout of a
recipe run with the same seed). Every policy is replayed in RsmaMecEnv, so its return and eta
come from the same evaluation code as the agents'.
"""

from __future__ import annotations

import csv
import json
import time
from pathlib import Path

import hydra
import matplotlib.pyplot as plt
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from rsma_torchrl.analysis.decoding_study import decoding_study
from rsma_torchrl.analysis.plotting import plot_trajectory, save_png
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.solvers import (
    CentroidPolicy,
    TablePolicy,
    allocation_table,
    follow,
    greedy_policy,
    solve,
    start_state,
)
from rsma_torchrl.trainers.evaluation import evaluate, trajectory
from rsma_torchrl.trainers.hydra_config import one_line_errors, refuse_unknown_keys, scenario


def plot_study(rows: list[dict], path: Path) -> None:
    ratios = sorted({r["split_ratios"] for r in rows})
    policies = [p for p in dict.fromkeys(r["policy"] for r in rows)]
    fig, ax = plt.subplots(figsize=(6, 3.5))
    width = 0.8 / len(ratios)
    for i, ratio in enumerate(ratios):
        sub = {r["policy"]: r for r in rows if r["split_ratios"] == ratio}
        xs = [j + i * width for j in range(len(policies))]
        ax.bar(xs, [sub[p]["mean_loss_pct"] for p in policies], width, label=f"mu = {ratio} (mean)")
        ax.scatter(xs, [sub[p]["worst_loss_pct"] for p in policies], marker="v", c="k", s=14)
    ax.set_xticks([j + width * (len(ratios) - 1) / 2 for j in range(len(policies))], policies)
    ax.set_ylabel("processed-data loss vs optimal order (%)")
    ax.set_title("SIC decoding orders (triangles: worst case)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    save_png(fig, path, dpi=120)
    plt.close(fig)


@hydra.main(config_path="conf", config_name="reference", version_base=None)
@one_line_errors
def main(cfg: DictConfig) -> None:
    refuse_unknown_keys()
    out = Path(cfg.out_dir or HydraConfig.get().runtime.output_dir)
    out.mkdir(parents=True, exist_ok=True)
    scen = scenario(cfg)
    env = RsmaMecEnv(scen, batch_size=1, seed=cfg.seed)
    terminals = env.terminals
    start = time.perf_counter()
    table = allocation_table(scen, terminals.gt_position[0], terminals.task_cycles[0], terminals.task_data[0])
    table_s = time.perf_counter() - start
    solution = solve(scen, table, cfg.discount)
    solve_s = time.perf_counter() - start
    path = follow(scen, table, solution)

    policies = {
        "dp_optimal": TablePolicy(scen, table, solution.model, solution.policy),
        "greedy": TablePolicy(scen, table, solution.model, greedy_policy(solution.model)),
        "centroid": CentroidPolicy(scen),
    }
    rows, rollouts = [], {}
    for name, policy in policies.items():
        metrics, rollouts[name] = evaluate(policy, env)
        rows.append({"policy": name, **{k: metrics[k] for k in ("return", "eta", "energy", "processed",
                                                                  "violations", "c2_satisfied")}})
    report = {
        "scenario": {k: v for k, v in vars(scen).items()},
        "seed": cfg.seed,
        "discount": cfg.discount,
        "allocation_exact": table.exact,
        "dp_value_from_start": float(solution.values[0, start_state(scen)]),
        "dp_trajectory_reward_sum": float(path["rewards"].sum()),
        "dp_trajectory_satisfies_c2": bool(rows[0]["c2_satisfied"] == 1.0),
        "wall_s": {"allocation_table": table_s, "allocation_and_dp": solve_s},
        "policies": rows,
    }
    study = []
    for ratios in cfg.study.split_ratios:
        study += decoding_study(scen.replace(split_ratios=tuple(ratios)), cfg.study.samples, cfg.seed)
    report["decoding_study"] = study

    (out / "reference.json").write_text(json.dumps(report, indent=2, default=list))
    for name, table_rows in (("reference.csv", rows), ("decoding_order.csv", study)):
        with open(out / name, "w", newline="") as f:
            writer = csv.DictWriter(f, fieldnames=list(table_rows[0]))
            writer.writeheader()
            writer.writerows(table_rows)
    plot_trajectory(trajectory(rollouts["dp_optimal"], env), out / "dp_trajectory.png",
                    title=f"DP optimum: return {rows[0]['return']:.1f}, eta {rows[0]['eta']:.3f} kbit/J")
    plot_study(study, out / "decoding_order.png")
    print(json.dumps({"out_dir": str(out), "wall_s": report["wall_s"], "policies": rows}))


if __name__ == "__main__":
    main()
