"""allocation=exact: the env solves each slot's offloading and powers where the agent's motion goes, so the agent
learns the motion alone; checked against ExactAllocationPolicy on the plain env, and through a run."""

import json

import pytest
import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase

from rsma_torchrl.envs.action_space import offload_branches
from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.solvers import ExactAllocationPolicy
from rsma_torchrl.solvers.exact_allocation import with_exact_allocation
from rsma_torchrl.trainers.builders import make_env
from rsma_torchrl.trainers.evaluation import evaluate, stepped_actions, trajectory
from rsma_torchrl.trainers.migration import upgrade_config
from rsma_torchrl.trainers.training_config import TrainingConfig
from tests.conftest import TINY, TINY_CHAIN, run_recipe

SMALL = ScenarioConfig(area_x=100.0, area_y=100.0, num_slots=8, r_min=2.0, penalty=2.0)


class SeededRandom(TensorDictModuleBase):
    """Random one-hot actions drawn from a generator of its own; ``keep_motion_of`` shares another's motions and
    draws the allocation branches afresh."""

    in_keys, out_keys = ["slot"], ["action"]

    def __init__(self, env: RsmaMecEnv, seed: int, keep_motion_of: "SeededRandom | None" = None) -> None:
        super().__init__()
        self.branches, self.batch, self.motion = env.action_branches, env.batch_size[0], keep_motion_of
        self.generator = torch.Generator().manual_seed(seed)

    def draw(self) -> torch.Tensor:
        return torch.stack([torch.randint(n, (self.batch,), generator=self.generator) for n in self.branches.nvec], -1)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        index = self.draw()
        if self.motion is not None:
            index[:, :3] = self.motion.draw()[:, :3]
        return tensordict.set("action", self.branches.encode(index))


def test_the_envs_allocation_is_exact_allocation_policys_and_the_agents_branches_do_nothing():
    """Stepping the transformed env with any actions earns what ExactAllocationPolicy earns on the plain env after
    the same motions, to the bit (the same function); the rollout keeps the agent's own actions, and
    ``stepped_actions`` gives the ones the env stepped with; other allocation branches change nothing."""
    plain, exact = (RsmaMecEnv(SMALL, batch_size=4, seed=3) for _ in range(2))
    exact = with_exact_allocation(exact)
    _, reference = evaluate(ExactAllocationPolicy(SMALL, SeededRandom(plain, 0)), plain, deterministic=False)
    _, rollout = evaluate(SeededRandom(exact, 0), exact, deterministic=False)
    assert torch.equal(rollout["next", "reward"], reference["next", "reward"])
    assert torch.equal(stepped_actions(exact, rollout), reference["action"])
    assert not torch.equal(rollout["action"], reference["action"])  # the agent's own, allocation branches and all
    _, other = evaluate(SeededRandom(exact, 1, keep_motion_of=SeededRandom(exact, 0)), exact, deterministic=False)
    assert not torch.equal(other["action"], rollout["action"])
    assert torch.equal(other["next", "reward"], rollout["next", "reward"])
    k = SMALL.num_gts
    offload = plain.action_branches.decode(reference["action"][0])[:, offload_branches(k)]
    assert trajectory(rollout, exact)["offload"] == offload.tolist()
    assert trajectory(rollout, exact)["offload"] != trajectory(rollout, plain)["offload"]


def test_allocation_is_checked_and_recorded_runs_without_it_read_as_agent(recipe_config):
    for bad, match in ((["allocation=solver"], r"allocation='solver' is invalid: must be one of \('agent', 'exact'\)"),
                       (["allocation=exact", "env.decoding=random"], r"allocation='exact' is invalid: .*decoding")):
        with pytest.raises(ValueError, match=match):
            TrainingConfig.of(recipe_config(*bad))
    config = TrainingConfig.of(recipe_config("allocation=exact"))
    assert make_env(config, 2, 0).transform.__class__.__name__ == "ExactAllocation"
    recorded = config.to_dict()
    del recorded["allocation"]
    assert TrainingConfig.from_dict(upgrade_config(recorded)).allocation == "agent"


@pytest.mark.long(20)
def test_a_run_with_exact_allocation_trains_evaluates_and_is_evaluated_again_the_same(tmp_path):
    """A short SAC run with allocation=exact: its evaluation is of the transformed env, and recipes/evaluate.py on
    its checkpoint (the env solving the allocation again) gives the same return."""
    run = tmp_path / "run"
    tiny = [option for option in TINY if option != TINY_CHAIN]
    proc = run_recipe("gdrs.py", run, *tiny, "actor=mlp", "allocation=exact", "episodes=4", "env.area_x=100",
                      "env.area_y=100", "eval.episodes=1")
    assert proc.returncode == 0, proc.stderr[-2000:]
    trained = json.loads((run / "eval.json").read_text())
    proc = run_recipe("evaluate.py", tmp_path / "evaluate", "policy=checkpoint", f"checkpoint={run / 'checkpoint.pt'}",
                      "episodes=1", "optimality=false")
    assert proc.returncode == 0, proc.stderr[-2000:]
    again = json.loads((tmp_path / "evaluate" / "metrics.json").read_text())["metrics"]
    assert again["return"] == pytest.approx(trained["return"], rel=1e-6)
