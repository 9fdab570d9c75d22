"""Learn one policy for every layout from the exact optimum: clone the DP's optimal episodes, then DAgger.

    python recipes/imitate.py                                   # MLP actor, 200 demonstration layouts, K = 3
    python recipes/imitate.py actor=diffusion                   # the diffusion actor (GDRS's), cloned the same way
    python recipes/imitate.py env.num_gts=5 imitation.layouts=30
    python recipes/imitate.py actor=set 'imitation.num_gts=[3,5,8]' processes=2   # one set actor over a mix of K

The demonstrations are the DP's optimal episodes on the fixed layouts of env seeds imitation.first_seed ..; each
DAgger round runs the policy there and labels every state it visits with the DP's optimal action. Writes to the
run directory: policy.pt (the weights and the configs that rebuild them; ``init=`` of recipes/gdrs.py starts RL
from it), eval.json (the held-out layouts, each in % of its optimum, and the costs), curve.csv (the held-out
evaluation after cloning and after each round, and with imitation.validation > 0 the validation layouts' score
that picks the stage kept) and config.yaml (the config and the commit).
"""

from __future__ import annotations

import csv
from pathlib import Path

import hydra
import torch
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from rsma_torchrl.imitation.cloning import imitate
from rsma_torchrl.imitation.config import ImitationConfig, ImitationRunOptions
from rsma_torchrl.objectives.configs import actor_config
from rsma_torchrl.objectives.policy_file import save_policy
from rsma_torchrl.trainers.hydra_config import one_line_errors, refuse_unknown_keys, scenario
from rsma_torchrl.trainers.provenance import git_state, write_run_config


@hydra.main(config_path="conf", config_name="imitate", version_base=None)
@one_line_errors
def main(cfg: DictConfig) -> None:
    refuse_unknown_keys()
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    config = ImitationConfig.from_dict(OmegaConf.to_container(cfg.imitation, resolve=True))
    actor, env = actor_config(OmegaConf.to_container(cfg.actor, resolve=True)), scenario(cfg)
    options = ImitationRunOptions(cfg.seed, cfg.mish, cfg.threads, cfg.processes, cfg.ray_address)
    if options.threads is not None:
        torch.set_num_threads(options.threads)
    write_run_config(run_dir, OmegaConf.to_container(cfg, resolve=True), 0)
    learned = imitate(env, actor, config, options.seed, options.mish, processes=options.processes,
                      ray_address=options.ray_address)
    save_policy(run_dir / "policy.pt", learned.policy, actor, env, {**git_state(), "seed": options.seed})
    with (run_dir / "curve.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(learned.curve[0]))
        writer.writeheader()
        writer.writerows(learned.curve)
    result = learned.result(f"imitation-{actor.name}")
    result.write(run_dir / "eval.json")
    print(f"held-out optimality {result['optimality']:.4f} (worst {result['optimality_worst']:.4f}); {run_dir}")


if __name__ == "__main__":
    main()
