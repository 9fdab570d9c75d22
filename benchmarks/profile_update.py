"""Where a GDRS update's time goes: torch.profiler over many updates of the main job's agent, op self times
summed by kind (matmuls, elementwise math with Adam's per-parameter updates, reductions and the distribution,
copies and allocation), and the rest of the wall time, which no torch op accounts for: Python, TensorDict
plumbing, the autograd engine.

    python benchmarks/profile_update.py [--updates 200] [--top 15] [--mish fast] [--chain fused]

The agent is recipes/gdrs.py's defaults (T = 20, fresh chain noise in every loss evaluation, two critics, P = 1,
one thread; ``--mish`` and ``--chain`` as the recipe's options), stepped on batches of 64 sampled from a buffer of
its own rollouts, as benchmarks/train_throughput.py steps it. Profiling slows every op alike; the shares, not the
absolute times, are the result.
"""

from __future__ import annotations

import argparse
import time
from collections import defaultdict

import torch
from torch.profiler import ProfilerActivity, profile
from train_throughput import update_step

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.modules.activations import MISH_IMPLEMENTATIONS
from rsma_torchrl.modules.fused_chain import CHAIN_IMPLEMENTATIONS
from rsma_torchrl.objectives import make_gdrs
from rsma_torchrl.objectives.configs import DiffusionActorConfig
from rsma_torchrl.trainers.builders import seed_everything

KINDS = {  # op kind -> the aten op names (without "aten::") counted in it by self time
    "matmul": ("mm", "addmm", "bmm", "baddbmm", "addmv", "mv", "dot"),
    "elementwise": ("mul", "add", "sub", "div", "neg", "exp", "log", "tanh", "tanh_backward", "sigmoid", "softplus",
                    "mish", "mish_backward", "pow", "sqrt", "rsqrt", "clamp", "clamp_min", "where", "abs", "sign",
                    "relu", "threshold_backward", "lerp", "reciprocal", "log1p", "expm1", "square", "maximum",
                    "minimum", "gt", "lt", "ge", "le", "eq", "ne", "logical_not", "bitwise_and", "bitwise_or",
                    "fill_", "zero_", "softplus_backward", "sigmoid_backward", "addcmul", "addcdiv", "mul_",
                    "add_", "sub_", "div_", "clamp_", "lerp_", "sqrt_"),
    "reductions and the distribution": ("sum", "mean", "max", "min", "amax", "amin", "logsumexp", "log_softmax",
                                        "_log_softmax", "_log_softmax_backward_data", "softmax", "_softmax",
                                        "_softmax_backward_data", "gather", "scatter", "scatter_add", "argmax",
                                        "multinomial", "cumsum", "norm", "linalg_vector_norm", "std", "var"),
    "copies and allocation": ("copy_", "cat", "stack", "empty", "empty_like", "empty_strided", "zeros", "zeros_like",
                              "ones", "ones_like", "full", "clone", "contiguous", "index", "index_select",
                              "index_put_", "masked_fill", "to", "_to_copy", "resize_", "randn", "normal_",
                              "uniform_", "randint", "random_", "split_with_sizes", "narrow", "unbind", "repeat",
                              "expand_as", "select_backward", "slice_backward", "embedding"),
}


def kind_of(name: str) -> str:
    op = name.removeprefix("aten::")
    return next((kind for kind, ops in KINDS.items() if op in ops), "other ops (views, shape, dispatch)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--updates", type=int, default=200)
    parser.add_argument("--top", type=int, default=15, help="the ops with the largest self time to list")
    parser.add_argument("--mish", choices=MISH_IMPLEMENTATIONS, default="torch", help="recipes/gdrs.py's mish=")
    parser.add_argument("--chain", choices=CHAIN_IMPLEMENTATIONS, default="autograd", help="recipes/gdrs.py's chain=")
    args = parser.parse_args()
    torch.set_num_threads(1)
    seed_everything(0)
    agent = make_gdrs(RsmaMecEnv(ScenarioConfig()), DiffusionActorConfig(), mish=args.mish, chain=args.chain)
    step = update_step(agent)
    for _ in range(20):  # warm-up
        step()
    start = time.perf_counter()
    for _ in range(args.updates):
        step()
    plain = (time.perf_counter() - start) / args.updates
    with profile(activities=[ProfilerActivity.CPU]) as prof:
        start = time.perf_counter()
        for _ in range(args.updates):
            step()
        profiled = (time.perf_counter() - start) / args.updates
    events = [e for e in prof.key_averages() if e.key.startswith("aten::")]
    by_kind, calls = defaultdict(float), defaultdict(int)
    for event in events:
        by_kind[kind_of(event.key)] += event.self_cpu_time_total / 1e6 / args.updates
        calls[kind_of(event.key)] += event.count // args.updates
    ops = sum(by_kind.values())
    print(f"GDRS update (recipes/gdrs.py defaults, mish={args.mish} chain={args.chain}, P = 1, one thread): "
          f"{1e3 * plain:.1f} ms unprofiled, "
          f"{1e3 * profiled:.1f} ms profiled, {sum(calls.values())} aten ops an update")
    print("| part | ms an update (profiled) | share of the wall | aten calls an update |\n|---|---|---|---|")
    for kind, seconds in sorted(by_kind.items(), key=lambda item: -item[1]):
        print(f"| {kind} | {1e3 * seconds:.2f} | {100 * seconds / profiled:.1f} % | {calls[kind]} |")
    rest = profiled - ops
    print(f"| no aten op (Python, TensorDict, autograd engine, profiler) | {1e3 * rest:.2f} | "
          f"{100 * rest / profiled:.1f} % | |")
    print(f"\nthe {args.top} aten ops with the largest self time, ms an update (calls):")
    for event in sorted(events, key=lambda e: -e.self_cpu_time_total)[:args.top]:
        print(f"  {event.key:40s} {event.self_cpu_time_total / 1e3 / args.updates:7.3f} "
              f"({event.count // args.updates})")


if __name__ == "__main__":
    main()
