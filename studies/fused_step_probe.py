"""How far torch.compile takes one env step on this CPU: the env's own step (decode, ``step_slot``, observation)
eager and compiled, against a probe of the same slot with K unrolled (every quantity a [B] tensor, the decoding
order by pairwise comparison, lookups as one-hot dot products), compiled, on the env's batch-first inputs and on
batch-last float32 copies of them (with the cost of making that copy of the action). Issue 36's item 3 asks 5x.

    OMP_NUM_THREADS=1 python studies/fused_step_probe.py [--batch 16384] [--rounds 3]

The probe is a measurement, not a second env: it covers the default scenario (rsma, priority order) only, and
its outputs are checked against ``step_slot`` (ints and bools equal, floats to 1e-5 relative) before timing.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import torch

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.envs.action_space import CLIMB_DELTA, MOVE_DELTA
from rsma_torchrl.envs.observation import observation
from rsma_torchrl.envs.physics.slot import step_slot


def env_slot(env: RsmaMecEnv):
    """The env's slot as one function of the one-hot action: decode, ``step_slot``, observation."""
    cfg, tables = env.config, env._tables

    def slot(onehot, terminals, state):
        new_state, outcome = step_slot(cfg, tables, terminals, state, env.action_branches.decode(onehot))
        return new_state, outcome, observation(cfg, tables, terminals, new_state)

    return slot


def unrolled_slot(env: RsmaMecEnv, batch_last: bool = False):
    """The same slot written over [B] tensors: reward, energy, GT rates [B, K] and new cell [B, 2]. With
    ``batch_last`` every input is stored batch-last ([sum(nvec), B] float one-hots, [K, 2, B] positions, ...), so
    that each [B] column is a contiguous load."""
    cfg, branches = env.config, env.action_branches
    k, subs = cfg.num_gts, cfg.num_submessages
    starts = [sum(branches.nvec[:b]) for b in range(branches.num_branches)]
    fractions = [[f[i] for f in branches.power_fractions] for i in range(subs)]
    weights = env._tables.priority_weights.tolist()
    a1 = cfg.zeta_los_db - cfg.zeta_nlos_db
    a2 = 20 * math.log10(4 * math.pi * cfg.carrier_hz / cfg.light_speed) + cfg.zeta_nlos_db

    def col(x, *index):  # x[:, index] of a batch-first input, x[index] of a batch-last one
        return x[index] if batch_last else x[(slice(None), *index)]

    def dot(onehot, branch, values):  # sum_j onehot[:, start + j] * values[j]: a table lookup of a one-hot
        return sum(col(onehot, starts[branch] + j) * v for j, v in enumerate(values) if v != 0)

    def slot(onehot, gt_position, task_cycles, task_data, cell, altitude):
        oh = onehot.to(torch.float32)
        cx, cy = col(cell, 0), col(cell, 1)
        tx = cx + dot(oh, 0, [d[0] for d in MOVE_DELTA]).to(torch.int64)
        ty = cy + dot(oh, 0, [d[1] for d in MOVE_DELTA]).to(torch.int64)
        inside = (tx >= 0) & (tx < cfg.n_cells[0]) & (ty >= 0) & (ty < cfg.n_cells[1])
        nx, ny = torch.where(inside, tx, cx), torch.where(inside, ty, cy)
        climbed = altitude + dot(oh, 1, CLIMB_DELTA).to(torch.int64)
        na = torch.where((climbed >= 0) & (climbed < cfg.n_altitudes), climbed, altitude)
        duration = dot(oh, 2, [(j + 1) * cfg.duration_step for j in range(cfg.n_duration)])
        x0, y0, h0 = cx.float() * cfg.grid_x, cy.float() * cfg.grid_y, cfg.h_min + altitude.float() * cfg.h_step
        x1, y1, h1 = nx.float() * cfg.grid_x, ny.float() * cfg.grid_y, cfg.h_min + na.float() * cfg.h_step
        v_h = torch.sqrt((x1 - x0) ** 2 + (y1 - y0) ** 2) / duration
        v_v = (h1 - h0).abs() / duration
        x = v_h * v_h / (2 * cfg.induced_velocity ** 2)
        power = (cfg.blade_power * (1 + 3 * v_h * v_h / cfg.tip_speed ** 2)
                 + 0.5 * cfg.fuselage_drag * cfg.air_density * cfg.rotor_solidity * cfg.rotor_area * v_h ** 3
                 + cfg.induced_power * torch.rsqrt(torch.hypot(torch.ones_like(x), x) + x) + cfg.climb_power * v_v)
        energy = duration * power
        offload, snr, keys = [], [], []
        for gt in range(k):
            offload.append(col(oh, starts[3 + gt] + 1) == 1)
            horizontal = torch.sqrt((col(gt_position, gt, 0) - x1) ** 2 + (col(gt_position, gt, 1) - y1) ** 2)
            p_los = torch.sigmoid(cfg.los_beta * (torch.rad2deg(torch.atan2(h1, horizontal)) - cfg.los_alpha)
                                  - math.log(cfg.los_alpha))
            gain = torch.pow(10.0, -(10 * torch.log10(h1 * h1 + horizontal * horizontal) + a1 * p_los + a2) / 10)
            for i in range(subs):
                share = dot(oh, 3 + k + gt, fractions[i])
                snr.append(gain * share * (offload[gt] * cfg.p_max_w) / cfg.noise_power_w)
                keys.append(gain * weights[i])
        rates = []
        for j in range(k * subs):  # message i is decoded after j: lower key, or an equal key and a later index
            later = sum(torch.where((keys[i] <= keys[j]) if i > j else (keys[i] < keys[j]), snr[i], 0.0)
                        for i in range(k * subs) if i != j)
            rates.append(cfg.bandwidth_hz * torch.log2(1 + snr[j] / (1 + later)))
        gt_rate = [sum(rates[gt * subs:(gt + 1) * subs]) for gt in range(k)]
        processed = 0
        for gt in range(k):
            r = gt_rate[gt] / cfg.rate_unit
            served = cfg.f_uav * col(task_data, gt)
            kappa = served / (r * col(task_cycles, gt) + served)
            processed = processed + torch.where(offload[gt], kappa * duration * r, duration * cfg.f_gt)
        violation = (v_h > cfg.v_h_max + 1e-6) | (v_v > cfg.v_v_max + 1e-6)
        for gt in range(k):
            violation = violation | (offload[gt] & (gt_rate[gt] / cfg.bandwidth_hz < cfg.r_min))
        reward = cfg.reward_scale * processed / energy - cfg.penalty_scale * cfg.penalty * violation
        dim = 0 if batch_last else -1
        return reward, energy, torch.stack(gt_rate, dim), torch.stack([nx, ny], dim)

    return slot


def timed(fn, args, repeats: int) -> float:
    start = time.perf_counter()
    for _ in range(repeats):
        fn(*args)
    return (time.perf_counter() - start) / repeats * 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--batch", type=int, default=16384)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--repeats", type=int, default=30)
    args = parser.parse_args()
    env = RsmaMecEnv(ScenarioConfig(), batch_size=args.batch)
    td = env.reset()
    onehot = env.action_spec.rand()
    terminals, state = env.terminals, env._state
    eager = env_slot(env)
    compiled = torch.compile(eager, dynamic=False)
    unrolled = unrolled_slot(env)
    probe = torch.compile(unrolled, dynamic=False)
    probe_args = (onehot, terminals.gt_position, terminals.task_cycles, terminals.task_data, state.cell,
                  state.altitude)
    probe_last = torch.compile(unrolled_slot(env, batch_last=True), dynamic=False)
    to_batch_last = torch.compile(lambda x: x.t().to(torch.float32).contiguous(), dynamic=False)
    last_args = (to_batch_last(onehot), terminals.gt_position.permute(1, 2, 0).contiguous(),
                 terminals.task_cycles.t().contiguous(), terminals.task_data.t().contiguous(),
                 state.cell.t().contiguous(), state.altitude)
    reference_state, reference, _ = eager(onehot, terminals, state)
    for fn, fn_args, last in ((probe, probe_args, False), (probe_last, last_args, True)):
        reward, energy, rate, cell = fn(*fn_args)
        rate, cell = (rate.t(), cell.t()) if last else (rate, cell)
        assert torch.equal(cell, reference_state.cell)
        for name, got, want in (("reward", reward, reference.reward), ("energy", energy, reference.energy),
                                ("rate", rate, reference.rate)):
            torch.testing.assert_close(got, want, rtol=1e-5, atol=0, msg=lambda m, n=name: f"{n}: {m}")
    compiled(onehot, terminals, state)

    def full_step():
        nonlocal td
        td["action"] = onehot
        _, td = env.step_and_maybe_reset(td)

    figures = {"env.step_and_maybe_reset": [], "decode + step_slot + observation, eager": [],
               "the same, torch.compile": [], "K-unrolled probe, eager": [], "K-unrolled probe, torch.compile": [],
               "K-unrolled probe, batch-last float32 inputs, torch.compile": [],
               "the bool action to batch-last float32 (what the last one needs first)": []}
    for _ in range(args.rounds):
        figures["env.step_and_maybe_reset"].append(timed(full_step, (), args.repeats))
        figures["decode + step_slot + observation, eager"].append(timed(eager, (onehot, terminals, state),
                                                                        args.repeats))
        figures["the same, torch.compile"].append(timed(compiled, (onehot, terminals, state), args.repeats))
        figures["K-unrolled probe, eager"].append(timed(unrolled, probe_args, args.repeats))
        figures["K-unrolled probe, torch.compile"].append(timed(probe, probe_args, args.repeats))
        figures["K-unrolled probe, batch-last float32 inputs, torch.compile"].append(
            timed(probe_last, last_args, args.repeats))
        figures["the bool action to batch-last float32 (what the last one needs first)"].append(
            timed(to_batch_last, (onehot,), args.repeats))
    base = statistics.median(figures["decode + step_slot + observation, eager"])
    print(f"torch {torch.__version__}, {torch.backends.cpu.get_cpu_capability()}, {torch.get_num_threads()} "
          f"thread(s), B = {args.batch}, median of {args.rounds} rounds of {args.repeats} calls")
    print("| what | ms per call | x eager slot |")
    print("|---|---|---|")
    for name, values in figures.items():
        median = statistics.median(values)
        print(f"| {name} | {median:.2f} | {base / median:.2f}x |")


if __name__ == "__main__":
    main()
