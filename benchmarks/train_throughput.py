"""Updates per second of each agent on the default scenario, and the projected paper-schedule GDRS run.

    python benchmarks/train_throughput.py [--seconds 5]

Each agent's stock TorchRL loss is stepped on batches of 64 sampled from a replay buffer of
random transitions (PPO: minibatches of 64 with GAE). The projection of a full GDRS run (500
episodes x 100 slots, T = 20, K = 3, one update per transition, recipes/gdrs.py defaults) adds
the measured cost of one collection step (policy forward + env step at B = 1, through the
torchrl Collector) to the cost of one update, times 50,000 transitions.
"""

from __future__ import annotations

import argparse
import time

import torch
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.objectives import make_dqn, make_gdrs, make_ppo
from rsma_torchrl.trainers.builders import seed_everything

BATCH = 64


def timed(fn, seconds: float) -> float:
    """Calls per second of ``fn`` over about ``seconds`` after two warm-up calls."""
    fn()
    fn()
    calls, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        fn()
        calls += 1
    return calls / (time.perf_counter() - start)


def update_rate(agent, env: RsmaMecEnv, seconds: float) -> float:
    with torch.no_grad():
        data = env.rollout(env.config.num_slots, agent.collect_policy, break_when_any_done=False)
        if "advantage" in agent.extras:
            agent.extras["advantage"](data)
    buffer = ReplayBuffer(storage=LazyTensorStorage(data.numel()), batch_size=BATCH)
    buffer.extend(data.reshape(-1))
    return timed(lambda: agent.step_optimizers(agent.loss(buffer.sample())), seconds)


def collection_rate(agent, seconds: float) -> float:
    """Env steps per second of a Collector at B = 1 with one step per batch (recipes/gdrs.py defaults)."""
    env = RsmaMecEnv(ScenarioConfig(), batch_size=1)
    collector = Collector(env, agent.collect_policy, frames_per_batch=1, total_frames=-1,
                          auto_register_policy_transforms=False)
    stream = iter(collector)
    rate = timed(lambda: next(stream), seconds)
    collector.shutdown()
    return rate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=5.0, help="timed seconds per row")
    args = parser.parse_args()
    seed_everything(0)
    env = RsmaMecEnv(ScenarioConfig(), batch_size=8)
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads, default scenario, batch {BATCH}")
    rows = [(f"GDRS T={t}", make_gdrs(env, denoising_steps=t)) for t in (10, 20, 30)]
    rows += [("SAC, MLP actor", make_gdrs(env, actor="mlp")), ("PPORS", make_ppo(env)), ("DQNRS", make_dqn(env))]
    print("| agent | updates/s | ms/update |")
    print("|---|---|---|")
    rates = {}
    for name, agent in rows:
        rates[name] = update_rate(agent, env, args.seconds)
        print(f"| {name} | {rates[name]:.1f} | {1e3 / rates[name]:.1f} |")
    gdrs = dict(rows)["GDRS T=20"]
    steps = collection_rate(gdrs, args.seconds)
    transitions = 500 * 100
    seconds = transitions * (1 / rates["GDRS T=20"] + 1 / steps)
    print(f"\nGDRS T=20 collection: {steps:.0f} env steps/s at B=1 through the Collector")
    print(f"projected paper-schedule GDRS run (500 x 100 transitions, 1 update each): "
          f"{seconds / 60:.1f} min ({transitions / rates['GDRS T=20'] / 60:.1f} min of updates)")


if __name__ == "__main__":
    main()
