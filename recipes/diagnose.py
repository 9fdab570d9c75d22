"""Diagnose trained agents against the exact DP optimum of their layout.

    python recipes/diagnose.py run=runs/gdrs/<date>        # a single run, a population's run dir, or member_<i>/
    python recipes/diagnose.py run=<run> mode_draws=16     # GDRS acting by its mode over 16 chain runs

For each agent it writes diagnosis.json and diagnosis.png next to its checkpoint: (a) the critic's bias and
RMSE against the exact Q* (PPO: V*) with the agent's discount, (b) how often the policy's mode takes the
optimum's option in each branch, (c) the policy entropy, (e) for the diffusion actor, how much of the tanh
of its noise estimate is saturated, on states from the optimum's own path and from the replay buffer (over
training when the run kept snapshots, ``checkpoint.snapshots=true``), and (d) the return the agent's
evaluation episodes (the run's own, so its return is eval.json's) gain when one branch follows the optimum.
Needs a fixed or explicit layout and a deterministic decoding order; the DP's allocation table is cached on
disk (minutes on first use). With ``mode_draws=N`` the diffusion actor's deterministic action is its mode over
N chain runs (``eval.mode_draws``), and the files are diagnosis_mode<N>.json / .png.
"""

from __future__ import annotations

import json
from pathlib import Path

import hydra
from omegaconf import DictConfig

from rsma_torchrl.analysis.diagnosis import diagnose_member, member_runs
from rsma_torchrl.analysis.plotting import plot_diagnosis
from rsma_torchrl.trainers.hydra_config import one_line_errors, refuse_unknown_keys


@hydra.main(config_path="conf", config_name="diagnose", version_base=None)
@one_line_errors
def main(cfg: DictConfig) -> None:
    refuse_unknown_keys()
    if cfg.run is None:
        raise ValueError("run=None is invalid: give run=<a run directory holding checkpoint.pt>")
    name = "diagnosis" if cfg.mode_draws is None else f"diagnosis_mode{cfg.mode_draws}"
    for member in member_runs(Path(cfg.run)):
        report = diagnose_member(member, cfg.replay_states, cfg.mode_draws)
        (member.directory / f"{name}.json").write_text(json.dumps(report, indent=2))
        plot_diagnosis(report, member.directory / f"{name}.png")
        final = report["final"]
        print(json.dumps({"dir": str(member.directory), "optimality": report["optimality"],
                          "return_lost": report["return_lost"],
                          **{name: final[name] for name in ("dp_path", "replay") if name in final}}))


if __name__ == "__main__":
    main()
