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

import json
import time
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer
from torchrl.data.replay_buffers import RandomSampler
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


def train_off_policy(cfg: DictConfig, run_dir: Path) -> dict[str, float]:
    validate_training_config(cfg)
    seed_everything(cfg.seed)
    env = make_env(cfg, cfg.num_envs, cfg.seed)
    eval_env = make_eval_env(cfg)
    agent = make_agent(cfg, env)
    buffer = ReplayBuffer(storage=LazyTensorStorage(cfg.replay.size, device=cfg.device),
                          sampler=RandomSampler(), batch_size=cfg.replay.batch_size)
    counters = {"frames": 0, "updates": 0, "episodes": 0}
    if cfg.resume:
        counters = load_checkpoint(read_checkpoint(cfg.resume), agent, env, buffer)
    config = OmegaConf.to_container(cfg, resolve=True)
    exp_name = cfg.exp_name or agent.name
    logger = RunLogger(run_dir, exp_name, cfg.logger.mode, cfg.logger.project, config)

    total_frames = cfg.episodes * env.config.num_slots
    frames_per_batch = cfg.collector.steps_per_batch * cfg.num_envs
    collector = Collector(
        env,
        agent.collect_policy,
        frames_per_batch=frames_per_batch,
        total_frames=max(total_frames - counters["frames"], frames_per_batch),
        init_random_frames=max(cfg.collector.init_random_steps * cfg.num_envs - counters["frames"], 0),
        auto_register_policy_transforms=False,
    )
    tracker = EpisodeTracker(cfg.num_envs)
    progress = tqdm(total=cfg.episodes, initial=counters["episodes"], desc=exp_name, unit="ep")
    pending_updates, update_sums, update_count = 0.0, {}, 0
    last_eval, last_ckpt, start = counters["episodes"], counters["episodes"], time.perf_counter()
    start_frames, start_updates, metrics = counters["frames"], counters["updates"], {}

    for batch in collector:
        buffer.extend(batch.reshape(-1))
        counters["frames"] += batch.numel()
        if agent.exploration is not None:
            agent.exploration.step(batch.numel())
        for episode in tracker.update(batch):
            counters["episodes"] += 1
            logger.log({f"train/{k}": v for k, v in episode.items()}, step=counters["episodes"])
            progress.update(1)
            progress.set_postfix(ret=f"{episode['return']:.1f}", eta=f"{episode['eta']:.3f}")

        warm = counters["frames"] >= cfg.collector.init_random_steps * cfg.num_envs
        if len(buffer) >= cfg.replay.batch_size and warm:
            pending_updates += cfg.optim.updates_per_transition * batch.numel()
            while pending_updates >= 1:
                pending_updates -= 1
                scalars = agent.step_optimizers(agent.loss(buffer.sample()))
                counters["updates"] += 1
                update_count += 1
                for key, value in scalars.items():
                    update_sums[key] = update_sums.get(key, 0.0) + value
                if update_count == cfg.logger.log_interval:
                    elapsed = time.perf_counter() - start
                    logger.log({f"update/{k}": v / update_count for k, v in update_sums.items()}
                               | {"speed/env_steps_per_s": (counters["frames"] - start_frames) / elapsed,
                                  "speed/updates_per_s": (counters["updates"] - start_updates) / elapsed},
                               step=counters["updates"])
                    update_sums, update_count = {}, 0

        if counters["episodes"] - last_eval >= cfg.eval.every_episodes:
            last_eval = counters["episodes"]
            metrics, _ = evaluate(agent.eval_policy, eval_env)
            logger.log({f"eval/{k}": v for k, v in metrics.items()}, step=counters["episodes"])
        if counters["episodes"] - last_ckpt >= cfg.checkpoint.every_episodes:
            last_ckpt = counters["episodes"]
            save_checkpoint(run_dir / "checkpoint.pt", agent, counters, config, env, buffer)
        if counters["episodes"] >= cfg.episodes:
            break

    collector.shutdown()
    progress.close()
    if last_eval != counters["episodes"] or not metrics:
        metrics, _ = evaluate(agent.eval_policy, eval_env)
        logger.log({f"eval/{k}": v for k, v in metrics.items()}, step=counters["episodes"])
    save_checkpoint(run_dir / "checkpoint.pt", agent, counters, config, env, buffer)
    result = {"agent": agent.name, **counters, "wall_s": time.perf_counter() - start, **metrics}
    (run_dir / "eval.json").write_text(json.dumps(result, indent=2))
    logger.close()
    print(json.dumps(result))
    return result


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
