"""Write the DP's optimal episodes on many layouts (and the centroid's and a random policy's) as a Minari dataset.

    python recipes/demonstrations.py                                  # 100 layouts of the default scenario
    python recipes/demonstrations.py layouts=20 dataset_id=rsma-torchrl/k5-optimal-v0 env.num_gts=5
    python recipes/demonstrations.py family=scarce            # rsma-torchrl/scarce-optimal-v0: a benchmark family's

Every layout is solved by the exact DP (its allocation table cached on disk) and each policy's episode there stored
with the layout's seed and optimum in the dataset's metadata (rsma_torchrl.imitation.minari_dataset). Writes
timing.json (the solve and write times) to the run directory.
"""

from __future__ import annotations

import json
import time
from pathlib import Path

import hydra
import torch
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from rsma_torchrl.benchmark import family, gym_id
from rsma_torchrl.envs import GYM_ID
from rsma_torchrl.imitation.config import DemonstrationsConfig
from rsma_torchrl.imitation.demonstrations import episodes, layout_policies, layouts_env
from rsma_torchrl.imitation.minari_dataset import check_new_dataset, write_dataset
from rsma_torchrl.trainers.hydra_config import one_line_errors, refuse_unknown_keys, scenario
from rsma_torchrl.trainers.provenance import git_state, write_run_config

FAMILY_GROUP_KEYS = ("env", "env_seed", "results_dir")  # the env, and what a family group sets for the study alone


@hydra.main(config_path="conf", config_name="demonstrations", version_base=None)
@one_line_errors
def main(cfg: DictConfig) -> None:
    refuse_unknown_keys()
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    env_cfg = scenario(cfg)
    given = OmegaConf.to_container(cfg, resolve=True)
    chosen = given.pop("family", None)  # family=<name>: its group set env.* to the family's scenario
    options = DemonstrationsConfig.from_dict({**{k: v for k, v in given.items() if k not in FAMILY_GROUP_KEYS},
                                              "family": chosen["name"] if chosen else None})
    if options.family is not None:  # the family's scenario, as its gym id observes it (each GT's task)
        if env_cfg != family(options.family).scenario.replace(observe_tasks=True):
            raise ValueError(f"family={options.family!r} is invalid with env.* overrides: a family's dataset is its "
                             "scenario as named (drop the env options, or the family)")
    check_new_dataset(options.dataset_id)
    if options.threads is not None:
        torch.set_num_threads(options.threads)
    write_run_config(run_dir, OmegaConf.to_container(cfg, resolve=True), 0)
    torch.manual_seed(options.seed)
    seeds = list(options.seeds)
    start = time.perf_counter()
    env = layouts_env(env_cfg, seeds)
    optimal = episodes(env, layout_policies("dp", env_cfg, seeds))  # each layout's optimum is the DP's episode
    optima = optimal["next", "reward"].sum((-2, -1)).double()
    solved = time.perf_counter()
    rollouts = {name: optimal if name == "dp" else episodes(env, layout_policies(name, env_cfg, seeds))
                for name in options.policies}
    dataset = write_dataset(options.dataset_id, env_cfg, rollouts, seeds, optima.tolist(),
                            {**git_state(), "command": "python recipes/demonstrations.py", "seed": options.seed,
                             "family": options.family},
                            env_id=gym_id(options.family) if options.family else GYM_ID)
    timing = {"layouts": options.layouts, "dp_solve_s": solved - start,
              "policies_episodes_write_s": time.perf_counter() - solved, "total_s": time.perf_counter() - start,
              "episodes": dataset.total_episodes, "steps": dataset.total_steps}
    (run_dir / "timing.json").write_text(json.dumps(timing, indent=2))
    print(f"{options.dataset_id}: {dataset.total_episodes} episodes, {dataset.total_steps} steps in "
          f"{timing['total_s']:.0f} s ({timing['dp_solve_s']:.0f} s of DP solves)")


if __name__ == "__main__":
    main()
