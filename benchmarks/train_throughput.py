"""Member-updates per second of each agent trained as a population of P, the roofline of a GDRS update,
and the projected paper-schedule GDRS run.

    python benchmarks/train_throughput.py [--seconds 6] [--rounds 3] [--populations 1 2 5 10 20] [--processes 2]

Each agent's stock TorchRL loss is stepped on [P, 64] batches sampled from a replay buffer of its own rollouts
(PPO: minibatches of 64 per member with GAE), for every population size P; a step updates all P members, so
member-updates/s = P x steps/s. The main job (recipes/gdrs.py defaults: P = 1, torch's ``nn.Mish``, fresh chain
noise in every loss evaluation) comes first, then with the closed-form Mish of
``rsma_torchrl.modules.activations`` (mish=fast) and with the fused chain of ``modules.fused_chain``
(chain=fused); the rows named "GDRS T=20" keep the fixed loss noise they were first measured with. The
configurations are timed in interleaved rounds and the median round is reported, so a noisy machine slows every
configuration alike. The roofline divides the matmul FLOPs of one GDRS update (counted by
``torch.utils.flop_counter``: the reverse chain with gradients and the target chain, the critics, forward and
backward) by its time, next to a 2048^3 sgemm measured in the same run. The projection of a full GDRS run (500
episodes x 100 slots, T = 20, K = 3, one update per transition, recipes/gdrs.py defaults) adds the measured cost
of one collection step (policy forward + env step, through the torchrl Collector) to the cost of one update,
times 50,000 transitions, per member.

With ``--processes`` N > 1 (default: the CPUs this process may use), the GDRS populations are also timed
as N single-threaded processes stepping at the same time, as the experiments pipeline runs its jobs
(``hydra/launcher=joblib hydra.launcher.n_jobs=N threads=1``): the machine's member-updates/s, summed
over the processes, and its matmul GFLOP/s against the sgemm with all threads. The single run they are
divided by is timed again in rounds taken in turn with theirs, so the gain is of one stretch of time.
"""

from __future__ import annotations

import argparse
import itertools
import multiprocessing
import statistics
import time

import torch
from torch.utils._python_dispatch import TorchDispatchMode
from torch.utils.flop_counter import flop_registry
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.cpus import available_cpus
from rsma_torchrl.objectives import make_dqn, make_gdrs, make_ppo
from rsma_torchrl.objectives.configs import DiffusionActorConfig, MlpActorConfig, SacLossConfig
from rsma_torchrl.trainers.builders import seed_everything
from rsma_torchrl.trainers.loops import member_batch, member_rows

BATCH = 64
PAPER_CHAIN = DiffusionActorConfig(denoising_steps=20, loss_noise="fixed")  # as these rows were first measured
BUILDERS = {  # agent -> (env, P) -> its population
    "GDRS, the main job": lambda env, p: make_gdrs(env, DiffusionActorConfig(), population=p),  # recipes/gdrs.py
    "GDRS, the main job, mish=fast": lambda env, p: make_gdrs(env, DiffusionActorConfig(), mish="fast", population=p),
    "GDRS, the main job, chain=fused mish=fast": lambda env, p: make_gdrs(env, DiffusionActorConfig(), mish="fast",
                                                                          population=p, chain="fused"),
    "GDRS T=20": lambda env, p: make_gdrs(env, PAPER_CHAIN, population=p),
    "GDRS T=20, mish=fast": lambda env, p: make_gdrs(env, PAPER_CHAIN, mish="fast", population=p),
    "GDRS T=20, mish=fast, critic_pairs=flight": lambda env, p: make_gdrs(
        env, PAPER_CHAIN, SacLossConfig(critic_pairs="flight"), mish="fast", population=p),
    "GDRS T=20, mish=fast, critic_pairs=all": lambda env, p: make_gdrs(
        env, PAPER_CHAIN, SacLossConfig(critic_pairs="all"), mish="fast", population=p),
    "SAC, MLP actor": lambda env, p: make_gdrs(env, MlpActorConfig(), population=p),
    "PPORS": lambda env, p: make_ppo(env, population=p),
    "DQNRS": lambda env, p: make_dqn(env, population=p),
}
GDRS_ROWS = ("GDRS, the main job", "GDRS, the main job, mish=fast", "GDRS, the main job, chain=fused mish=fast")
BASE = "GDRS, the main job"  # what the other GDRS rows are divided by


def timed(fn, seconds: float) -> float:
    """Calls per second of ``fn`` over about ``seconds`` after two warm-up calls."""
    fn()
    fn()
    calls, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        fn()
        calls += 1
    return calls / (time.perf_counter() - start)


def update_step(agent):
    """One gradient step of the population ``agent`` on a [P, BATCH] batch sampled from a buffer of its
    own rollouts (8 env copies per member)."""
    env = RsmaMecEnv(ScenarioConfig(), batch_size=8 * agent.population)
    with torch.no_grad():
        data = env.rollout(env.config.num_slots, agent.collect_policy, break_when_any_done=False)
        if "advantage" in agent.extras:
            agent.extras["advantage"](data)
    rows = member_rows(data, agent.population)
    buffer = ReplayBuffer(storage=LazyTensorStorage(rows.shape[0]), batch_size=BATCH)
    buffer.extend(rows)
    return lambda: agent.step_optimizers(agent.loss(member_batch(buffer.sample())))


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
    """Collector batches per second, one env step of each member per batch (recipes/gdrs.py defaults)."""
    env = RsmaMecEnv(ScenarioConfig(), batch_size=agent.population)
    collector = Collector(env, agent.collect_policy, frames_per_batch=1, total_frames=-1,
                          auto_register_policy_transforms=False)
    stream = iter(collector)
    rate = timed(lambda: next(stream), seconds)
    collector.shutdown()
    return rate


def concurrent_worker(name: str, population: int, seconds: float, rounds: int, idle, go, results) -> None:
    """One single-threaded process of ``concurrent_rates``: builds its own population of ``name`` (seeded
    as the main process seeds its own), then times its update in ``rounds`` rounds, each begun together with
    the other processes' once the main process has timed its round of the single run."""
    torch.set_num_threads(1)
    seed_everything(0)
    step = update_step(BUILDERS[name](RsmaMecEnv(ScenarioConfig()), population))
    rates = []
    for _ in range(rounds):
        idle.wait()
        go.wait()
        rates.append(timed(step, seconds / rounds))
    results.put(rates)


def concurrent_rates(name: str, population: int, processes: int, seconds: float, rounds: int,
                     single_run) -> tuple[float, float]:
    """Member-updates/s of ``processes`` single-threaded processes, each updating its own population of
    ``population`` at the same time (the sum over the processes of the median round), and updates/s of
    ``single_run`` (the main process, all threads) timed in turn with them, in rounds between theirs while
    the workers wait, so that both figures of the gain see the same machine."""
    context = multiprocessing.get_context("spawn")
    idle, go, results = context.Barrier(processes + 1), context.Barrier(processes + 1), context.Queue()
    workers = [context.Process(target=concurrent_worker,
                               args=(name, population, seconds, rounds, idle, go, results))
               for _ in range(processes)]
    for worker in workers:
        worker.start()
    single = []
    for _ in range(rounds):
        idle.wait()
        single.append(timed(single_run, seconds / rounds))
        go.wait()
    rates = [results.get() for _ in workers]
    for worker in workers:
        worker.join()
    return population * sum(statistics.median(round_rates) for round_rates in rates), statistics.median(single)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--seconds", type=float, default=6.0, help="timed seconds per configuration")
    parser.add_argument("--rounds", type=int, default=3, help="interleaved timing rounds")
    parser.add_argument("--populations", type=int, nargs="+", default=[1, 2, 5, 10, 20], help="population sizes P")
    parser.add_argument("--processes", type=int, default=available_cpus(),
                        help="single-threaded processes timed at once (default: the CPUs this process may use, "
                             "rsma_torchrl.cpus.available_cpus; 1: skip; needs P=1 in --populations)")
    args = parser.parse_args()
    seed_everything(0)
    spec_env = RsmaMecEnv(ScenarioConfig())
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads, default scenario, batch {BATCH} per member")
    agents = {(name, p): build(spec_env, p) for name, build in BUILDERS.items() for p in args.populations}
    steps = {key: update_step(agent) for key, agent in agents.items()}
    rates = {key: rate * key[1] for key, rate in interleaved_rates(steps, args.seconds, args.rounds).items()}
    base = rates[(BASE, 1)] if 1 in args.populations else None
    print("\nmember-updates/s (P x updates/s); in brackets: the gain over P = 1 of the same agent")
    print("| agent | " + " | ".join(f"P={p}" for p in args.populations) + " |")
    print("|---|" + "---|" * len(args.populations))
    for name in BUILDERS:
        one = rates.get((name, 1))
        cells = [f"{rates[(name, p)]:.1f}" + (f" ({rates[(name, p)] / one:.2f}x)" if one else "")
                 for p in args.populations]
        print(f"| {name} | " + " | ".join(cells) + " |")
    if base is not None:
        print(f"\nGDRS against a single run of the main job (P=1, {base:.1f} updates/s):")
        for name in GDRS_ROWS:
            best = max(args.populations, key=lambda p: rates[(name, p)])
            print(f"  {name}: " + ", ".join(f"P={p} {rates[(name, p)] / base:.2f}x" for p in args.populations)
                  + f"; best P={best}")

    peak = sgemm_gflops(args.seconds / 2)
    print(f"\n2048^3 sgemm: {peak:.1f} GFLOP/s")
    flops = {key: matmul_flops(steps[key]) for key in itertools.product(GDRS_ROWS, args.populations)}
    for (name, p), update_flops in flops.items():
        achieved = update_flops * rates[(name, p)] / p / 1e9
        print(f"roofline, {name} update at P={p}: {update_flops / 1e9:.3f} GFLOP of matmuls per update x "
              f"{rates[(name, p)] / p:.2f} updates/s = {achieved:.1f} GFLOP/s, "
              f"{100 * achieved / peak:.0f} % of the sgemm")

    if args.processes > 1 and base is not None:
        print(f"\n{args.processes} single-threaded processes at once, each updating its own population of P, "
              "timed in turn with the main job's single run (P=1, all threads): member-updates/s summed over "
              "the processes, x the single run of the same rounds, and matmul GFLOP/s against the sgemm")
        for (name, p), update_flops in flops.items():
            together, single = concurrent_rates(name, p, args.processes, args.seconds, args.rounds,
                                                steps[(BASE, 1)])
            achieved = update_flops / p * together / 1e9
            print(f"  {name}, {args.processes} x P={p}: {together:.1f} ({together / single:.2f}x the single run "
                  f"at {single:.1f}), {achieved:.1f} GFLOP/s, {100 * achieved / peak:.0f} % of the sgemm")

    for name, p in itertools.product((*GDRS_ROWS, "GDRS T=20"), args.populations):
        collect = collection_rate(agents[(name, p)], args.seconds / 4)
        transitions = 500 * 100
        seconds = transitions * (1 / (rates[(name, p)] / p) + 1 / collect)
        print(f"paper-schedule run of {name} (500 x 100 transitions, 1 update each) at P={p}: {seconds / 60:.1f} "
              f"min for {p} member(s), {seconds / 60 / p:.1f} min per member (collection {collect:.0f} batches/s)")


if __name__ == "__main__":
    main()
