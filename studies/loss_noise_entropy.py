"""The policy entropy a trained GDRS agent's SAC loss sees, against the entropy its collector samples.

    python studies/loss_noise_entropy.py results/learning/final/gdrs-learned-alpha/member_2 [--states 1024]

With ``actor.loss_noise=fixed`` the loss runs the diffusion chain on its evaluation noise (seeded ``eval_seed`` at
every call), so row j of every training batch gets the same noise draw. On states of the agent's replay rows,
cut into batches of the training batch size and of other sizes, this prints the mean entropy (nats) of the
policy with the noise the loss gives that batch and with fresh noise (what collection samples). An actor that
has learned the pool of noise draws of its batch size has a much higher entropy there than anywhere else.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import torch
from tensordict import TensorDictBase

from rsma_torchrl.analysis.diagnosis import evenly_spaced, member_runs
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.modules.diffusion import ChainNoise
from rsma_torchrl.objectives.agent import Agent
from rsma_torchrl.objectives.gdrs import loss_chain_noise
from rsma_torchrl.objectives.policies import with_chain_noise
from rsma_torchrl.trainers.builders import make_agent, make_env
from rsma_torchrl.trainers.training_config import TrainingConfig


def batch_entropies(env: RsmaMecEnv, agent: Agent, states: TensorDictBase, size: int,
                    loss_noise: ChainNoise) -> dict[str, float]:
    """Mean policy entropy over ``states`` cut into consecutive batches of ``size``: with the noise the SAC
    loss draws for such a batch (``loss_noise``) and with fresh noise (collection's)."""
    batches = states[: states.shape[0] // size * size].reshape(-1, size)
    result = {}
    for name, noise in (("loss noise", loss_noise), ("fresh noise", ChainNoise())):
        policy = with_chain_noise(env, agent.collect_policy, noise)
        with torch.no_grad():
            values = [policy.get_dist(batch.select("observation").clone()).entropy().mean() for batch in batches]
        result[name] = float(torch.stack(values).mean())
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run", type=Path, help="a GDRS run directory, or a population's member_<i>/")
    parser.add_argument("--states", type=int, default=1024, help="replay states, evenly spaced over the buffer")
    args = parser.parse_args()
    torch.set_num_threads(1)
    member = member_runs(args.run)[0]
    config = TrainingConfig.of(member.checkpoint["config"])
    env = make_env(config, 1, config.seed)
    agent = make_agent(config, env)
    agent.load_weights(member.checkpoint["agent_state"])
    rows = evenly_spaced(member.replay, args.states)
    size = config.replay.batch_size
    print(f"{args.run}: {member.checkpoint['counters']['updates']} updates, batch size {size}, "
          f"actor.loss_noise={config.actor.loss_noise}")
    loss_noise = loss_chain_noise(config.actor)
    print("| batch size | entropy, the loss's noise | entropy, fresh noise |")
    print("|---|---|---|")
    for n in sorted({size, size // 2, 2 * size, 4 * size, 100}):
        entropy = batch_entropies(env, agent, rows, n, loss_noise)
        label = f"{n} (training)" if n == size else str(n)
        print(f"| {label} | {entropy['loss noise']:.2f} | {entropy['fresh noise']:.2f} |")


if __name__ == "__main__":
    main()
