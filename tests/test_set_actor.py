"""The permutation-equivariant set actor (actor=set): relabelling the GTs permutes its per-GT logits and leaves the
motion's, one set of weights acts at any K, and SAC, PPO and imitation train it."""

import pytest
import torch
from conftest import TINY

from rsma_torchrl.envs import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.imitation.cloning import imitate
from rsma_torchrl.imitation.config import ImitationConfig
from rsma_torchrl.imitation.demonstrations import layouts_env
from rsma_torchrl.objectives.configs import SetActorConfig
from rsma_torchrl.objectives.policies import make_policy
from rsma_torchrl.trainers.evaluation import eval_optima, evaluate
from rsma_torchrl.trainers.loops import train


def permuted(observation: torch.Tensor, order: torch.Tensor, k: int, context: int) -> torch.Tensor:
    """The flat observation of the same state with the GTs relabelled: GT i is the old GT order[i] (``context``: the
    features after the positions that are no GT's, 5 or 10 with the scenario's)."""
    positions = observation[..., :2 * k].unflatten(-1, (k, 2))[..., order, :].flatten(-2)
    shared = observation[..., 2 * k:2 * k + context]
    blocks = observation[..., 2 * k + context:].unflatten(-1, (-1, k))[..., order].flatten(-2)
    return torch.cat([positions, shared, blocks], dim=-1)


@pytest.mark.parametrize(("observe_tasks", "observe_scenario"), [(False, False), (True, False), (True, True)])
def test_relabelling_the_gts_permutes_their_logits_and_leaves_the_motion(observe_tasks, observe_scenario):
    torch.manual_seed(0)
    k = 4
    env = RsmaMecEnv(ScenarioConfig(num_gts=k, observe_tasks=observe_tasks, observe_scenario=observe_scenario),
                     batch_size=6, seed=1)
    net = make_policy(env, SetActorConfig()).module[0].module
    observation = torch.rand(6, env.observation_spec["observation"].shape[-1])
    order = torch.tensor([2, 0, 3, 1])
    context = 10 if observe_scenario else 5
    logits, relabelled = net(observation), net(permuted(observation, order, k, context))
    motion = sum(env.action_branches.nvec[:3])
    torch.testing.assert_close(relabelled[..., :motion], logits[..., :motion], rtol=1e-5, atol=1e-6)
    offload = logits[..., motion:motion + 2 * k].unflatten(-1, (k, 2))
    power = logits[..., motion + 2 * k:].unflatten(-1, (k, -1))
    torch.testing.assert_close(relabelled[..., motion:motion + 2 * k].unflatten(-1, (k, 2)), offload[..., order, :],
                               rtol=1e-5, atol=1e-6)
    torch.testing.assert_close(relabelled[..., motion + 2 * k:].unflatten(-1, (k, -1)), power[..., order, :],
                               rtol=1e-5, atol=1e-6)


def test_the_per_gt_view_is_the_flat_observations_parts_under_their_own_specs():
    """PerGtObservation: gt_features [K, 5] hold each GT's position / area, its task progress, C_k and D_k scaled;
    context [10] the UAV's and slot's five and the scenario's five (0.5 each at the paper's values); the specs
    check with torchrl's check_env_specs."""
    from torchrl.envs.utils import check_env_specs

    from rsma_torchrl.envs.per_gt import with_per_gt_observation

    cfg = ScenarioConfig(num_gts=4, observe_tasks=True, observe_scenario=True)
    env = with_per_gt_observation(RsmaMecEnv(cfg, batch_size=3, seed=0))
    check_env_specs(env)
    step = env.rollout(3)["next"]
    gts, context = step["gt_features"], step["context"]
    assert gts.shape == (3, 3, 4, 5) and context.shape == (3, 3, 10)
    torch.testing.assert_close(gts[..., :2], step["gt_position"] / cfg.area_x)
    torch.testing.assert_close(gts[..., 2], step["task_progress"])
    torch.testing.assert_close(gts[..., 4], (step["task_data"] - 1000.0) / 500.0)
    assert context[..., 5:].eq(0.5).all() and torch.equal(context[..., :5], step["observation"][..., 8:13])


def test_weights_trained_at_one_k_act_at_another():
    """The policy built at K = 3 loads into the one built at K = 7 (every weight's shape is K's alike) and acts there:
    one valid action per copy, each GT's branches filled."""
    small = make_policy(RsmaMecEnv(ScenarioConfig(num_gts=3), batch_size=1), SetActorConfig(width=32))
    env = RsmaMecEnv(ScenarioConfig(num_gts=7), batch_size=4, seed=2)
    large = make_policy(env, SetActorConfig(width=32))
    large.load_state_dict(small.state_dict())
    action = large(env.reset())["action"]
    assert action.shape == (4, sum(env.action_branches.nvec))
    assert env.action_spec.is_in(action)
    assert (env.action_branches.decode(action) < torch.tensor(env.action_branches.nvec)).all()


def test_the_set_actor_trains_one_member_only():
    with pytest.raises(ValueError, match="population=2 is invalid with actor=set"):
        make_policy(RsmaMecEnv(ScenarioConfig(), batch_size=2), SetActorConfig(), population=2)


@pytest.mark.long(20)
@pytest.mark.parametrize("loss", [["loss=sac"], ["loss=ppo", "loss.steps_per_batch=5", "loss.minibatch_size=5"]])
def test_sac_and_ppo_train_the_set_actor(tmp_path, recipe_config, loss):
    result = train(recipe_config(*TINY, "actor=set", "episodes=4", *loss), tmp_path)
    assert result.updates > 0 and result.episodes == 4 and torch.isfinite(torch.tensor(result["return"]))


@pytest.mark.long(30)
def test_cloning_the_optimum_teaches_the_set_actor_and_it_acts_at_a_k_it_never_saw():
    """Cloned at K = 3 on 4 layouts it beats its untrained self on held-out layouts, and the same weights act at
    K = 5 with a finite return."""
    scenario = ScenarioConfig(num_slots=8, observe_tasks=True)
    config = ImitationConfig(layouts=4, bc_steps=150, dagger_rounds=1, dagger_steps=50, held_out=2, batch_size=64)
    learned = imitate(scenario, SetActorConfig(width=64), config, seed=0, log=lambda row: None)
    held_out = layouts_env(scenario, config.held_out_seeds)
    before, _ = evaluate(make_policy(held_out, SetActorConfig(width=64)), held_out, optima=eval_optima(held_out))
    assert learned.curve[-1]["optimality"] > before["optimality"] + 0.1
    other = RsmaMecEnv(scenario.replace(num_gts=5), batch_size=2, seed=3)
    policy = make_policy(other, SetActorConfig(width=64))
    policy.load_state_dict(learned.policy.state_dict())
    metrics, _ = evaluate(policy, other)
    assert torch.isfinite(torch.tensor(metrics["return"]))


@pytest.mark.long(40)
def test_a_mix_of_k_clones_one_set_actor_which_is_scored_on_a_family_of_another_k(tmp_path):
    """imitation.num_gts=[2, 3]: one set of weights learns from both K's optima (a batch of each per step), the
    curve has each K's held-out score and their mean, and its policy file is scored on crowded (K = 5)."""
    from rsma_torchrl.benchmark import score, scored_policy
    from rsma_torchrl.objectives.policy_file import save_policy

    scenario = ScenarioConfig(observe_tasks=True)
    config = ImitationConfig(layouts=2, bc_steps=60, dagger_rounds=1, dagger_steps=20, held_out=1, batch_size=32,
                             num_gts=(2, 3))
    actor = SetActorConfig(width=32)
    learned = imitate(scenario, actor, config, seed=0, log=lambda row: None)
    last = learned.curve[-1]
    assert last["optimality"] == pytest.approx((last["optimality_k2"] + last["optimality_k3"]) / 2)
    assert last["samples"] == 2 * 2 * 100 * 2  # two K, two layouts, 100 slots, the demonstrations and one round
    result = learned.result("imitation-set")
    assert result.held_out.seeds == (0, 0) and len(result.held_out["optimality"]) == 2
    save_policy(tmp_path / "policy.pt", learned.policy, actor, scenario, {"seed": 0})
    policy, observe = scored_policy(str(tmp_path / "policy.pt"), "crowded")
    rows = score(policy, "crowded", **observe)
    assert len(rows) == 10 and all(0 < row["optimality"] <= 1 + 1e-6 for row in rows)


@pytest.mark.long(25)
def test_a_mix_of_families_clones_one_policy_that_observes_and_is_scored_on_each(tmp_path):
    """imitation.families=[default, strict_rate] with env.observe_scenario: one set actor learns both scenarios'
    optima, the curve has each part's score, and its policy file is scored on strict_rate (r_min = 1, which it
    observes); the same policy without the scenario in its observation is refused there, naming r_min."""
    from rsma_torchrl.benchmark import score, scored_policy
    from rsma_torchrl.objectives.policy_file import save_policy

    scenario = ScenarioConfig(observe_tasks=True, observe_scenario=True)
    config = ImitationConfig(layouts=2, bc_steps=40, dagger_rounds=1, dagger_steps=10, held_out=1, batch_size=32,
                             num_gts=(2,), families=("default", "strict_rate"))
    actor = SetActorConfig(width=32)
    learned = imitate(scenario, actor, config, seed=0, log=lambda row: None)
    last = learned.curve[-1]
    assert last["optimality"] == pytest.approx((last["optimality_default_k2"] + last["optimality_strict_rate_k2"]) / 2)
    save_policy(tmp_path / "policy.pt", learned.policy, actor, scenario, {"seed": 0})
    policy, observe = scored_policy(str(tmp_path / "policy.pt"), "strict_rate")
    assert observe == {"observe_tasks": True, "observe_scenario": True}
    rows = score(policy, "strict_rate", **observe)  # a return below 0 is possible: C10's penalties
    assert len(rows) == 10 and all(-10 < row["optimality"] <= 1 + 1e-6 for row in rows)
    save_policy(tmp_path / "blind.pt", learned.policy, actor, scenario.replace(observe_scenario=False), {"seed": 0})
    with pytest.raises(ValueError, match="r_min=0.2, the family 1.0"):
        scored_policy(str(tmp_path / "blind.pt"), "strict_rate")


def test_a_mix_of_k_refuses_a_fixed_size_actor_before_any_solve(monkeypatch):
    from rsma_torchrl.imitation import cloning
    from rsma_torchrl.objectives.configs import MlpActorConfig

    monkeypatch.setattr(cloning, "layout_policies", lambda *args: pytest.fail("solved before refusing"))
    config = ImitationConfig(layouts=2, held_out=1, num_gts=(2, 3))
    with pytest.raises(ValueError, match="actor=mlp is invalid for a mix of 2 scenarios: only actor=set"):
        imitate(ScenarioConfig(observe_tasks=True), MlpActorConfig(), config, seed=0, log=lambda row: None)
    with pytest.raises(ValueError, match=r"imitation.num_gts=\(2, 2\) is invalid: must be a list of distinct"):
        ImitationConfig(num_gts=(2, 2))
    with pytest.raises(ValueError, match=r"imitation.families=\('nowhere',\) is invalid: must be a list of distinct"):
        ImitationConfig(families=("nowhere",))
