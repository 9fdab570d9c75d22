"""Train PPORS: TorchRL's ClipPPOLoss + GAE with an MLP policy over the factorised action.

    python recipes/ppo.py [loss.epochs=10 loss.steps_per_batch=1000 ...]

On-policy: each collector batch (loss.steps_per_batch env steps per copy) gets GAE advantages,
then loss.epochs passes of minibatches drawn without replacement. Writes the same CSV, wandb
run, checkpoint.pt and eval.json as recipes/gdrs.py.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import hydra
import torch
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer
from torchrl.data.replay_buffers import SamplerWithoutReplacement
from tqdm import tqdm

from rsma_torchrl.trainers.builders import (
    make_agent,
    make_env,
    make_eval_env,
    seed_everything,
    validate_training_config,
)
from rsma_torchrl.trainers.checkpoint import load_checkpoint, read_checkpoint, save_checkpoint
from rsma_torchrl.trainers.episodes import EpisodeTracker
from rsma_torchrl.trainers.evaluation import evaluate
from rsma_torchrl.trainers.loggers import RunLogger


def train_on_policy(cfg: DictConfig, run_dir: Path) -> dict[str, float]:
    validate_training_config(cfg)
    for field in ("steps_per_batch", "epochs", "minibatch_size"):
        if not (isinstance(cfg.loss[field], int) and cfg.loss[field] >= 1):
            raise ValueError(f"loss.{field}={cfg.loss[field]!r} is invalid: must be an integer >= 1")
    seed_everything(cfg.seed)
    env = make_env(cfg, cfg.num_envs, cfg.seed)
    eval_env = make_eval_env(cfg)
    agent = make_agent(cfg, env)
    advantage = agent.extras["advantage"]
    frames_per_batch = cfg.loss.steps_per_batch * cfg.num_envs
    buffer = ReplayBuffer(storage=LazyTensorStorage(frames_per_batch, device=cfg.device),
                          sampler=SamplerWithoutReplacement(), batch_size=cfg.loss.minibatch_size)
    counters = {"frames": 0, "updates": 0, "episodes": 0}
    if cfg.resume:
        counters = load_checkpoint(read_checkpoint(cfg.resume), agent, env)
    config = OmegaConf.to_container(cfg, resolve=True)
    exp_name = cfg.exp_name or agent.name
    logger = RunLogger(run_dir, exp_name, cfg.logger.mode, cfg.logger.project, config)

    total_frames = cfg.episodes * env.config.num_slots
    collector = Collector(env, agent.collect_policy, frames_per_batch=frames_per_batch,
                          total_frames=max(total_frames - counters["frames"], frames_per_batch),
                          auto_register_policy_transforms=False)
    tracker = EpisodeTracker(cfg.num_envs)
    progress = tqdm(total=cfg.episodes, initial=counters["episodes"], desc=exp_name, unit="ep")
    last_eval, last_ckpt, start = counters["episodes"], counters["episodes"], time.perf_counter()
    start_frames, start_updates, metrics = counters["frames"], counters["updates"], {}

    for batch in collector:
        counters["frames"] += batch.numel()
        for episode in tracker.update(batch):
            counters["episodes"] += 1
            logger.log({f"train/{k}": v for k, v in episode.items()}, step=counters["episodes"])
            progress.update(1)
            progress.set_postfix(ret=f"{episode['return']:.1f}", eta=f"{episode['eta']:.3f}")
        update_sums, update_count = {}, 0
        for _ in range(cfg.loss.epochs):
            with torch.no_grad():
                advantage(batch)
            buffer.empty()
            buffer.extend(batch.reshape(-1))
            for minibatch in buffer:
                scalars = agent.step_optimizers(agent.loss(minibatch), cfg.loss.max_grad_norm)
                counters["updates"] += 1
                update_count += 1
                for key, value in scalars.items():
                    update_sums[key] = update_sums.get(key, 0.0) + value
        elapsed = time.perf_counter() - start
        logger.log({f"update/{k}": v / update_count for k, v in update_sums.items()}
                   | {"speed/env_steps_per_s": (counters["frames"] - start_frames) / elapsed,
                      "speed/updates_per_s": (counters["updates"] - start_updates) / elapsed},
                   step=counters["updates"])

        if counters["episodes"] - last_eval >= cfg.eval.every_episodes:
            last_eval = counters["episodes"]
            metrics, _ = evaluate(agent.eval_policy, eval_env)
            logger.log({f"eval/{k}": v for k, v in metrics.items()}, step=counters["episodes"])
        if counters["episodes"] - last_ckpt >= cfg.checkpoint.every_episodes:
            last_ckpt = counters["episodes"]
            save_checkpoint(run_dir / "checkpoint.pt", agent, counters, config, env)
        if counters["episodes"] >= cfg.episodes:
            break

    collector.shutdown()
    progress.close()
    if last_eval != counters["episodes"] or not metrics:
        metrics, _ = evaluate(agent.eval_policy, eval_env)
        logger.log({f"eval/{k}": v for k, v in metrics.items()}, step=counters["episodes"])
    save_checkpoint(run_dir / "checkpoint.pt", agent, counters, config, env)
    result = {"agent": agent.name, **counters, "wall_s": time.perf_counter() - start, **metrics}
    (run_dir / "eval.json").write_text(json.dumps(result, indent=2))
    logger.close()
    print(json.dumps(result))
    return result


@hydra.main(config_path="conf", config_name="ppo", version_base=None)
def main(cfg: DictConfig) -> None:
    train_on_policy(cfg, Path(HydraConfig.get().runtime.output_dir))


if __name__ == "__main__":
    main()
