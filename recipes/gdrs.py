"""Train GDRS (discrete SAC with the diffusion actor) on the RSMA UAV-MEC env, or an off-policy baseline.

    python recipes/gdrs.py                                  # GDRS, default scenario, paper schedule
    python recipes/gdrs.py actor=mlp                        # SAC ablation without diffusion
    python recipes/gdrs.py env.decoding=random              # GDRS-Random (also env.access=fdma|noma)
    python recipes/gdrs.py loss=dqn                         # DQNRS (same as recipes/dqn.py)
    python recipes/gdrs.py loss=ppo                         # PPORS (runs recipes/ppo.py's loop)

Algorithm 1 of the paper: a torchrl Collector steps the batched env, transitions go to a
LazyTensorStorage replay buffer, and every collected transition is followed by
``optim.updates_per_transition`` gradient steps of the stock loss with soft target updates.
Writes CSV (always), an offline wandb run, checkpoint.pt and eval.json to the run directory.
"""

from __future__ import annotations

from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer
from torchrl.data.replay_buffers import RandomSampler

from rsma_torchrl.trainers.builders import make_agent, make_env, seed_everything, validate_training_config
from rsma_torchrl.trainers.run import TrainingRun


def train_off_policy(cfg: DictConfig, run_dir: Path) -> dict[str, float]:
    validate_training_config(cfg)
    seed_everything(cfg.seed)
    env = make_env(cfg, cfg.num_envs, cfg.seed)
    agent = make_agent(cfg, env)
    buffer = ReplayBuffer(storage=LazyTensorStorage(cfg.replay.size, device=cfg.device),
                          sampler=RandomSampler(), batch_size=cfg.replay.batch_size)
    run = TrainingRun(cfg, run_dir, agent, env, buffer)
    frames_per_batch = cfg.collector.steps_per_batch * cfg.num_envs
    random_frames = cfg.collector.init_random_steps * cfg.num_envs
    collector = Collector(
        env,
        agent.collect_policy,
        frames_per_batch=frames_per_batch,
        total_frames=max(run.remaining_frames(), frames_per_batch),
        init_random_frames=max(random_frames - run.counters["frames"], 0),
        auto_register_policy_transforms=False,
    )
    pending_updates = 0.0

    for batch in collector:
        buffer.extend(batch.reshape(-1))
        run.collected(batch)
        if agent.exploration is not None:
            agent.exploration.step(batch.numel())
        if len(buffer) >= cfg.replay.batch_size and run.counters["frames"] >= random_frames:
            pending_updates += cfg.optim.updates_per_transition * batch.numel()
            while pending_updates >= 1:
                pending_updates -= 1
                run.updated(agent.step_optimizers(agent.loss(buffer.sample())))
        if run.after_batch():
            break

    collector.shutdown()
    return run.finish()


@hydra.main(config_path="conf", config_name="gdrs", version_base=None)
def main(cfg: DictConfig) -> None:
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    if cfg.loss.name == "ppo":
        from ppo import train_on_policy

        train_on_policy(cfg, run_dir)
    else:
        train_off_policy(cfg, run_dir)


if __name__ == "__main__":
    main()
