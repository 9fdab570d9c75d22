"""Updates per second of each agent on the default scenario, the roofline of a GDRS update, and the
projected paper-schedule GDRS run.

    python benchmarks/train_throughput.py [--seconds 6] [--rounds 3]

Each agent's stock TorchRL loss is stepped on batches of 64 sampled from a replay buffer of
random transitions (PPO: minibatches of 64 with GAE), once with torch's ``nn.Mish`` (mish=torch) and
once with the closed form of ``rsma_torchrl.modules.activations`` (mish=fast, the default). The
configurations are timed in interleaved rounds and the median round is reported, so a noisy machine
slows every configuration alike. The roofline divides the matmul FLOPs of one GDRS update (counted by
``torch.utils.flop_counter``: the reverse chain with gradients and the target chain, the critics,
forward and backward) by its time, next to a 2048^3 sgemm measured in the same run. The projection
of a full GDRS run (500 episodes x 100 slots, T = 20, K = 3, one update per transition,
recipes/gdrs.py defaults) adds the measured cost of one collection step (policy forward + env step
at B = 1, through the torchrl Collector) to the cost of one update, times 50,000 transitions.
"""

from __future__ import annotations

import argparse
import statistics
import time

import torch
from torch.utils._python_dispatch import TorchDispatchMode
from torch.utils.flop_counter import flop_registry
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


def update_step(agent, env: RsmaMecEnv):
    """One gradient step of ``agent`` on a batch sampled from a buffer of its own rollouts."""
    with torch.no_grad():
        data = env.rollout(env.config.num_slots, agent.collect_policy, break_when_any_done=False)
        if "advantage" in agent.extras:
            agent.extras["advantage"](data)
    buffer = ReplayBuffer(storage=LazyTensorStorage(data.numel()), batch_size=BATCH)
    buffer.extend(data.reshape(-1))
    return lambda: agent.step_optimizers(agent.loss(buffer.sample()))


def interleaved_rates(steps: dict, seconds: float, rounds: int) -> dict[str, float]:
    """Calls per second of every step, timed ``rounds`` times in turn; the median round of each."""
    rates = {name: [] for name in steps}
    for _ in range(rounds):
        for name, step in steps.items():
            rates[name].append(timed(step, seconds / rounds))
    return {name: statistics.median(values) for name, values in rates.items()}


class MatmulFlops(TorchDispatchMode):
    """Adds up the FLOPs of every op torch's flop counter has a formula for (here: mm, addmm, bmm).

    torch's own FlopCounterMode cannot be used: its module tracker fails on TensorDict arguments.
    """

    def __init__(self) -> None:
        super().__init__()
        self.flops = 0

    def __torch_dispatch__(self, func, types, args=(), kwargs=None):
        kwargs = kwargs or {}
        out = func(*args, **kwargs)
        if func._overloadpacket in flop_registry:
            self.flops += flop_registry[func._overloadpacket](*args, **kwargs, out_val=out)
        return out


def matmul_flops(step) -> int:
    """FLOPs of the matrix products of one call of ``step``, forward and backward."""
    with MatmulFlops() as counter:
        step()
    return counter.flops


def sgemm_gflops(seconds: float, size: int = 2048) -> float:
    a, b = torch.randn(size, size), torch.randn(size, size)
    return timed(lambda: a @ b, seconds) * 2 * size**3 / 1e9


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
    parser.add_argument("--seconds", type=float, default=6.0, help="timed seconds per configuration")
    parser.add_argument("--rounds", type=int, default=3, help="interleaved timing rounds")
    args = parser.parse_args()
    seed_everything(0)
    env = RsmaMecEnv(ScenarioConfig(), batch_size=8)
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads, default scenario, batch {BATCH}")
    builders = {f"GDRS T={t}": (lambda m, t=t: make_gdrs(env, denoising_steps=t, mish=m)) for t in (10, 20, 30)}
    builders |= {"SAC, MLP actor": lambda m: make_gdrs(env, actor="mlp", mish=m),
                 "PPORS": lambda m: make_ppo(env, mish=m), "DQNRS": lambda m: make_dqn(env, mish=m)}
    agents = {(name, mish): build(mish) for name, build in builders.items() for mish in ("torch", "fast")}
    steps = {key: update_step(agent, env) for key, agent in agents.items()}
    rates = interleaved_rates(steps, args.seconds, args.rounds)
    print("| agent | updates/s, mish=torch | updates/s, mish=fast | ms/update, fast | speed-up |")
    print("|---|---|---|---|---|")
    for name in builders:
        slow, fast = rates[(name, "torch")], rates[(name, "fast")]
        print(f"| {name} | {slow:.1f} | {fast:.1f} | {1e3 / fast:.1f} | {fast / slow:.2f}x |")

    flops = matmul_flops(steps[("GDRS T=20", "fast")])
    peak = sgemm_gflops(args.seconds / 2)
    achieved = flops * rates[("GDRS T=20", "fast")] / 1e9
    print(f"\nroofline, GDRS T=20 update (mish=fast): {flops / 1e9:.3f} GFLOP of matmuls per update x "
          f"{rates[('GDRS T=20', 'fast')]:.1f} updates/s = {achieved:.1f} GFLOP/s; 2048^3 sgemm {peak:.1f} GFLOP/s; "
          f"{100 * achieved / peak:.0f} % of it")

    gdrs = agents[("GDRS T=20", "fast")]
    collect = collection_rate(gdrs, args.seconds / 2)
    transitions = 500 * 100
    seconds = transitions * (1 / rates[("GDRS T=20", "fast")] + 1 / collect)
    print(f"GDRS T=20 collection: {collect:.0f} env steps/s at B=1 through the Collector")
    print(f"projected paper-schedule GDRS run (500 x 100 transitions, 1 update each, mish=fast): "
          f"{seconds / 60:.1f} min ({transitions / rates[('GDRS T=20', 'fast')] / 60:.1f} min of updates)")


if __name__ == "__main__":
    main()
