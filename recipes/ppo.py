"""Train PPORS: TorchRL's ClipPPOLoss + GAE with an MLP policy over the factorised action.

    python recipes/ppo.py [loss.epochs=10 loss.steps_per_batch=1000 ...]

On-policy: each collector batch (loss.steps_per_batch env steps per copy) gets loss.epochs
passes, each recomputing the GAE advantages and drawing minibatches without replacement.
Writes the same CSV, wandb run, checkpoint.pt and eval.json as recipes/gdrs.py.
"""

from __future__ import annotations

from pathlib import Path

import hydra
import torch
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer
from torchrl.data.replay_buffers import SamplerWithoutReplacement

from rsma_torchrl.trainers.builders import make_agent, make_env, seed_everything, validate_training_config
from rsma_torchrl.trainers.run import TrainingRun


def train_on_policy(cfg: DictConfig, run_dir: Path) -> dict[str, float]:
    validate_training_config(cfg)
    for field in ("steps_per_batch", "epochs", "minibatch_size"):
        if not (isinstance(cfg.loss[field], int) and cfg.loss[field] >= 1):
            raise ValueError(f"loss.{field}={cfg.loss[field]!r} is invalid: must be an integer >= 1")
    seed_everything(cfg.seed)
    env = make_env(cfg, cfg.num_envs, cfg.seed)
    agent = make_agent(cfg, env)
    advantage = agent.extras["advantage"]
    frames_per_batch = cfg.loss.steps_per_batch * cfg.num_envs
    buffer = ReplayBuffer(storage=LazyTensorStorage(frames_per_batch, device=cfg.device),
                          sampler=SamplerWithoutReplacement(), batch_size=cfg.loss.minibatch_size)
    run = TrainingRun(cfg, run_dir, agent, env)
    collector = Collector(env, agent.collect_policy, frames_per_batch=frames_per_batch,
                          total_frames=max(run.remaining_frames(), frames_per_batch),
                          auto_register_policy_transforms=False)

    for batch in collector:
        run.collected(batch)
        for _ in range(cfg.loss.epochs):
            with torch.no_grad():
                advantage(batch)
            buffer.empty()
            buffer.extend(batch.reshape(-1))
            for minibatch in buffer:
                run.updated(agent.step_optimizers(agent.loss(minibatch), cfg.loss.max_grad_norm))
        if run.after_batch():
            break

    collector.shutdown()
    return run.finish()


@hydra.main(config_path="conf", config_name="ppo", version_base=None)
def main(cfg: DictConfig) -> None:
    train_on_policy(cfg, Path(HydraConfig.get().runtime.output_dir))


if __name__ == "__main__":
    main()
