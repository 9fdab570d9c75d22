"""Env-steps per second of RsmaMecEnv (batched) and of ``gymnasium.make_vec`` (the batched VectorEnv)
against the gymnasium front in SyncVectorEnv.

    python benchmarks/env_throughput.py [--seconds 2] [--ks 3 10 20]

Random actions are drawn up front (a pool of 16 one-hot batches, cycled) so that the figure
is the env's own cost; episodes end and reset through ``step_and_maybe_reset`` as in a collector.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import torch

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.envs import GYM_ID

BATCHES = (1, 64, 1024, 4096, 16384)


def torchrl_rate(batch: int, seconds: float, k: int = 3) -> float:
    env = RsmaMecEnv(ScenarioConfig(num_gts=k), batch_size=batch)
    pool = [env.action_spec.rand() for _ in range(16)]
    td = env.reset()
    for i in range(5):
        td["action"] = pool[i % 16]
        _, td = env.step_and_maybe_reset(td)
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        td["action"] = pool[steps % 16]
        _, td = env.step_and_maybe_reset(td)
        steps += 1
    return steps * batch / (time.perf_counter() - start)


def gym_vector_rate(copies: int, seconds: float, batched: bool = False, k: int = 3) -> float:
    """SyncVectorEnv of single envs, or (``batched``) the vector_entry_point VectorEnv; NEXT_STEP autoreset."""
    if batched:
        envs = gym.make_vec(GYM_ID, num_envs=copies, vectorization_mode="vector_entry_point", num_gts=k)
    else:
        envs = gym.vector.SyncVectorEnv([lambda: gym.make(GYM_ID, num_gts=k) for _ in range(copies)])
    envs.reset(seed=0)
    envs.action_space.seed(0)
    actions = [envs.action_space.sample() for _ in range(16)]
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        envs.step(actions[steps % 16])
        steps += 1
    return steps * copies / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=2.0, help="timed seconds per row")
    parser.add_argument("--ks", type=int, nargs="+", default=[3], help="numbers of GTs, a table each")
    args = parser.parse_args()
    for k in args.ks:
        print(f"torch {torch.__version__}, {torch.get_num_threads()} threads, default scenario at K={k} "
              "(rsma, priority)")
        gym_rate = gym_vector_rate(64, args.seconds, k=k)
        print("| B | RsmaMecEnv steps/s | x SyncVectorEnv(64) |")
        print("|---|---|---|")
        for batch in BATCHES:
            rate = torchrl_rate(batch, args.seconds, k)
            print(f"| {batch} | {rate:,.0f} | {rate / gym_rate:,.0f}x |")
        print(f"| gymnasium SyncVectorEnv, 64 copies | {gym_rate:,.0f} | 1x |")
        for copies in (64, 4096):
            rate = gym_vector_rate(copies, args.seconds, batched=True, k=k)
            print(f"| gymnasium.make_vec(vector_entry_point), {copies} copies | {rate:,.0f} | "
                  f"{rate / gym_rate:,.0f}x |")


if __name__ == "__main__":
    main()
