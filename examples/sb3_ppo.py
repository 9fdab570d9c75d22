"""Stable-Baselines3's PPO on a benchmark family's gymnasium id, scored on the family's held-out layouts.

    python examples/sb3_ppo.py --family scarce --total-timesteps 200000
    python examples/sb3_ppo.py --family scarce --save sb3-ppo-200k     # -> results/benchmark/scores/scarce/

What an outsider's agent looks like: SB3 as it comes (``MlpPolicy``, its PPO defaults but for the discount),
trained on ``RsmaMec-<family>-v0`` (the family's scenario, a new layout every episode, never a held-out one),
then its deterministic policy scored by ``rsma_torchrl.benchmark.score_gym``. ``--save NAME`` writes the rows as a
leaderboard entry (from a clean checkout: they name its commit), its training cost the wall time of ``learn``.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import PPO
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.logger import Logger

from rsma_torchrl.benchmark import FAMILIES, gym_id, save_scores, score_gym


def parse_args() -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--family", required=True, choices=sorted(FAMILIES))
    p.add_argument("--total-timesteps", type=int, default=200_000, help="env steps (slots) of training")
    p.add_argument("--num-envs", type=int, default=8, help="copies of the env SB3 steps side by side")
    p.add_argument("--gamma", type=float, default=0.95, help="the discount of the project's own agents")
    p.add_argument("--seed", type=int, default=0, help="SB3's seed; the envs' layouts draw from seeds 0..num-envs-1")
    p.add_argument("--save", metavar="NAME", help="save the scores as leaderboard entry NAME")
    return p.parse_args()


def main() -> list[dict]:
    args = parse_args()
    torch.set_num_threads(1)
    envs = make_vec_env(lambda: gym.make(gym_id(args.family)), n_envs=args.num_envs, seed=args.seed)
    model = PPO("MlpPolicy", envs, gamma=args.gamma, seed=args.seed, device="cpu", verbose=0)
    model.set_logger(Logger(None, []))  # SB3's own would leave an empty SB3-<date> folder in the temp dir each run
    start = time.perf_counter()
    model.learn(args.total_timesteps)
    minutes = (time.perf_counter() - start) / 60
    rows = score_gym(lambda obs: model.predict(obs, deterministic=True)[0], args.family)
    for row in rows:
        print(f"{row['layout']}: {100 * row['optimality']:.1f} % of the optimum")
    print(f"{args.family}: {100 * np.mean([r['optimality'] for r in rows]):.1f} % of the optimum on {len(rows)} "
          f"held-out layouts after {args.total_timesteps} steps ({minutes:.1f} min)")
    if args.save:
        policy = f"SB3 PPO MlpPolicy on {gym_id(args.family)}, {args.total_timesteps} steps, seed {args.seed}"
        print(save_scores([r | {"policy": policy} for r in rows], args.family, args.save, "one policy (RL)", minutes))
    return rows


if __name__ == "__main__":
    main()
