"""Population training: P independent agents stacked in one process, with no cross-talk between them."""

import json

import pytest
import torch
from conftest import TINY, run_recipe
from torchrl.envs.utils import ExplorationType, set_exploration_type
from torchrl.modules import MLP

from rsma_torchrl.modules.population import (
    PopulationLinear,
    PopulationMLP,
    clip_grad_norm_per_member,
    member_state_dict,
    population_dim,
    with_member_state,
)
from rsma_torchrl.trainers.builders import make_agent, make_env, make_eval_env
from rsma_torchrl.trainers.checkpoint import CheckpointError, read_checkpoint
from rsma_torchrl.trainers.curves import curve
from rsma_torchrl.trainers.loops import member_batch, member_rows, train
from rsma_torchrl.trainers.training_config import TrainingConfig

P = 3
AGENTS = {
    "gdrs": [],
    "gdrs-scale": ["actor.logit_scale=0.04"],  # one learned logit gain per member
    "gdrs-ema": ["eval.ema_decay=0.9"],  # the moving average of each member's actor
    "gdrs-mlp": ["actor=mlp"],
    "gdrs-mlp-learned-alpha": ["actor=mlp", "loss.learn_alpha=true"],  # one temperature per member
    "dqnrs": ["loss=dqn"],
    "ppors": ["loss=ppo", "actor=mlp", "loss.max_grad_norm=0.05"],  # a small clip: every member's gradient is clipped
}


def test_population_linear_is_separate_linears():
    torch.manual_seed(0)
    layer = PopulationLinear(5, 4, P)
    x = torch.randn(P, 7, 5)
    y = layer(x)
    for i in range(P):
        torch.testing.assert_close(y[i], torch.nn.functional.linear(x[i], layer.weight[i], layer.bias[i]))


def test_population_mlp_is_members_torchrl_mlps_on_member_major_rows():
    torch.manual_seed(0)
    net = PopulationMLP(6, 3, [8, 8], torch.nn.Mish, P)
    x = torch.randn(P * 4, 2, 6)  # member-major: rows 4i..4i+3 belong to member i
    y = net(x)
    assert y.shape == (P * 4, 2, 3)
    for i in range(P):
        single = MLP(in_features=6, out_features=3, num_cells=[8, 8], activation_class=torch.nn.Mish)
        single.load_state_dict(member_state_dict(net.state_dict(), single.state_dict(), i, P))
        torch.testing.assert_close(y[4 * i:4 * (i + 1)], single(x[4 * i:4 * (i + 1)]))
    with pytest.raises(ValueError, match="multiple of population=3"):
        net(torch.randn(4, 6))


def test_member_state_round_trips_and_finds_the_stacked_dim():
    stacked = {"w.weight": torch.randn(2, P, 4, 5), "b.bias": torch.randn(P, 4), "phi": torch.randn(6)}
    template = {"w.weight": torch.zeros(2, 4, 5), "b.bias": torch.zeros(4), "phi": torch.zeros(6)}
    member = member_state_dict(stacked, template, 1, P)
    torch.testing.assert_close(member["w.weight"], stacked["w.weight"][:, 1])
    torch.testing.assert_close(member["phi"], stacked["phi"])
    back = with_member_state({k: torch.zeros_like(v) for k, v in stacked.items()}, member, 1, P)
    torch.testing.assert_close(back["w.weight"][:, 1], stacked["w.weight"][:, 1])
    assert not back["w.weight"][:, 0].any()
    with pytest.raises(ValueError, match="not a population of 3"):
        population_dim("w.weight", torch.Size([2, 4, 4, 5]), torch.Size([2, 4, 5]), P)


def test_gradient_clipping_is_per_member():
    torch.manual_seed(0)
    params = [torch.nn.Parameter(torch.randn(P, 4, 5)), torch.nn.Parameter(torch.randn(P, 4))]
    for p, scale in zip(params, (1.0, 3.0)):
        p.grad = torch.randn_like(p) * scale
    for p in params:
        p.grad[2] *= 1e-3  # member 2 is below the threshold and must stay untouched
    expected = []
    for i in range(P):
        member = [torch.nn.Parameter(p[i].detach().clone()) for p in params]
        for m, p in zip(member, params):
            m.grad = p.grad[i].clone()
        torch.nn.utils.clip_grad_norm_(member, 1.0)
        expected.append([m.grad for m in member])
    clip_grad_norm_per_member(params, 1.0, P)
    for i in range(P):
        for j, p in enumerate(params):
            torch.testing.assert_close(p.grad[i], expected[i][j])


def test_each_member_sees_the_layout_of_its_single_run(recipe_config):
    for layout in ("fixed", "random"):
        cfg = recipe_config(*TINY, f"env.layout={layout}", "seed=5")
        env = make_env(cfg, 2, cfg.seed, P)
        if layout == "fixed":
            env.reset()
            for i in range(P):
                single = make_env(cfg, 2, cfg.seed + i)
                torch.testing.assert_close(env.terminals.gt_position[2 * i:2 * i + 2], single.terminals.gt_position)
        evaluation = make_eval_env(cfg, P)
        single_eval = make_eval_env(recipe_config(*TINY, f"env.layout={layout}", "seed=6"))
        for _ in range(2):  # held-out layouts stay the same from one evaluation to the next
            evaluation.reset()
            single_eval.reset()
            block = evaluation.terminals.gt_position[2:4]  # member 1, whose single run has seed 6
            torch.testing.assert_close(block, single_eval.terminals.gt_position)


def test_env_seed_sets_the_layouts_and_leaves_the_agent_to_seed(recipe_config):
    """Another training seed of the same layouts: env_seed picks each member's env, seed its agent's weights."""
    cfg = recipe_config(*TINY, "seed=0", "env_seed=3")
    same_layouts, same_agent = recipe_config(*TINY, "seed=3"), recipe_config(*TINY, "seed=0")
    seeds = [TrainingConfig.of(c).effective_env_seed for c in (cfg, same_layouts, same_agent)]
    assert seeds == [3, 3, 0]
    env = make_env(cfg, 2, seeds[0], P)
    torch.testing.assert_close(env.terminals.gt_position, make_env(same_layouts, 2, 3, P).terminals.gt_position)
    torch.testing.assert_close(make_eval_env(cfg, P).terminals.task_cycles,
                               make_eval_env(same_layouts, P).terminals.task_cycles)
    assert not torch.equal(env.terminals.gt_position, make_env(same_agent, 2, 0, P).terminals.gt_position)
    weights = make_agent(cfg, env, P).loss.state_dict()
    for other, equal in ((same_agent, True), (same_layouts, False)):
        other_weights = make_agent(other, env, P).loss.state_dict()
        assert all(torch.equal(value, other_weights[name]) for name, value in weights.items()) is equal


def test_a_member_with_env_seed_trains_and_evaluates_on_the_layout_of_env_seed_plus_i(tmp_path, recipe_config):
    train(recipe_config(*TINY, "episodes=2", "population=2", "actor=mlp", "env_seed=3"), tmp_path)
    member = tmp_path / "member_1"
    config = read_checkpoint(member / "checkpoint.pt")["config"]
    assert (config["seed"], config["env_seed"], config["population"]) == (1, 4, 1)
    evaluated = torch.tensor(json.loads((member / "trajectory.json").read_text())["gt_position"])
    for seed, equal in ((4, True), (1, False)):
        layout = make_eval_env(recipe_config(*TINY, f"seed={seed}")).terminals.gt_position[0]
        assert torch.allclose(evaluated, layout) is equal


@pytest.mark.parametrize("agent", AGENTS)
def test_members_start_as_their_single_runs(recipe_config, agent):
    cfg = recipe_config(*TINY, *AGENTS[agent], "seed=3")
    population = make_agent(cfg, make_env(cfg, 1, cfg.seed, P), P)
    for i in range(P):
        single_cfg = recipe_config(*TINY, *AGENTS[agent], f"seed={3 + i}")
        torch.manual_seed(single_cfg.seed)
        single = make_agent(single_cfg, make_env(single_cfg, 1, single_cfg.seed)).loss.state_dict()
        member = member_state_dict(population.loss.state_dict(), single, i, P)
        for name, value in single.items():
            torch.testing.assert_close(member[name], value, msg=name)


def test_a_members_mode_over_chain_draws_is_its_single_runs(recipe_config):
    cfg = recipe_config(*TINY, "eval.mode_draws=4", "seed=3")
    env = make_env(cfg, 2, cfg.seed, P)
    population = make_agent(cfg, env, P)
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        logits = population.eval_policy.get_dist(env.reset()).logits.reshape(P, 2, -1)
        for i in range(P):
            single_cfg = recipe_config(*TINY, "eval.mode_draws=4", f"seed={3 + i}")
            torch.manual_seed(single_cfg.seed)
            single_env = make_env(single_cfg, 2, single_cfg.seed)
            single = make_agent(single_cfg, single_env)
            torch.testing.assert_close(logits[i], single.eval_policy.get_dist(single_env.reset()).logits)


def _loss_batch(cfg, agent, env):
    """A [P, B] loss batch of member-major transitions collected by the population's own policy."""
    with torch.no_grad(), set_exploration_type(ExplorationType.RANDOM):
        rollout = env.rollout(5, agent.collect_policy, break_when_any_done=False)
    if "advantage" in agent.extras:
        with torch.no_grad():
            agent.extras["advantage"](rollout)
    return member_batch(member_rows(rollout, P))


def _grads(agent):
    return {name: p.grad.clone() for name, p in agent.loss.named_parameters() if p.grad is not None}


@pytest.mark.parametrize("agent", ["gdrs-mlp", "gdrs-mlp-learned-alpha", "dqnrs", "ppors"])
def test_each_members_gradient_is_that_of_its_own_loss_alone(recipe_config, agent):
    """Without noise in the loss (MLP actor, DQN, PPO), member i's gradient after the population's step
    equals the gradient a single agent with member i's weights gets from member i's rows."""
    cfg = recipe_config(*TINY, *AGENTS[agent], "seed=1")
    env = make_env(cfg, 2, cfg.seed, P)
    population = make_agent(cfg, env, P)
    batch = _loss_batch(cfg, population, env)
    population.step_optimizers(population.loss(batch.clone()), cfg.loss.get("max_grad_norm"))
    grads = _grads(population)
    assert grads
    for i in range(P):
        single_cfg = recipe_config(*TINY, *AGENTS[agent], f"seed={1 + i}")
        torch.manual_seed(single_cfg.seed)  # the weights member i starts from
        single = make_agent(single_cfg, make_env(single_cfg, 2, single_cfg.seed))
        single.step_optimizers(single.loss(batch[i:i + 1].clone()), cfg.loss.get("max_grad_norm"))
        for name, grad in _grads(single).items():
            stacked = grads[name]
            member = stacked.select(population_dim(name, stacked.shape, grad.shape, P), i)
            torch.testing.assert_close(member, grad, rtol=1e-4, atol=1e-6, msg=name)


@pytest.mark.parametrize("agent", AGENTS)
def test_changing_member_j_changes_nothing_of_member_i(recipe_config, agent):
    """Perturb member 2's weights: members 0 and 1 take the same actions, get the same losses, make the
    same update and evaluate the same; member 2 differs."""
    cfg = recipe_config(*TINY, *AGENTS[agent])
    template = dict(make_agent(cfg, make_env(cfg, 1, 0)).loss.named_parameters())
    outcomes = []
    for perturb in (False, True):
        torch.manual_seed(0)
        env = make_env(cfg, 2, cfg.seed, P)
        agent_ = make_agent(cfg, env, P)
        if perturb:
            state = agent_.loss.state_dict()
            member = {name: state[name].select(population_dim(name, state[name].shape, value.shape, P), 2) + 0.1
                      for name, value in template.items()}
            agent_.loss.load_state_dict(with_member_state(state, member, 2, P))
        torch.manual_seed(1)
        batch = _loss_batch(cfg, agent_, env)
        scalars = agent_.step_optimizers(agent_.loss(batch.clone()), cfg.loss.get("max_grad_norm"))
        params = {name: p.detach().clone() for name, p in agent_.loss.named_parameters()}
        with set_exploration_type(ExplorationType.DETERMINISTIC):
            evaluation = make_eval_env(cfg, P).rollout(5, agent_.eval_policy, break_when_any_done=False)
        outcomes.append((batch["action"], scalars, params, evaluation["next", "reward"]))
    (actions, scalars, params, rewards), (actions2, scalars2, params2, rewards2) = outcomes
    torch.testing.assert_close(actions[:2], actions2[:2])
    assert scalars[:2] == scalars2[:2] and scalars[2] != scalars2[2]
    torch.testing.assert_close(rewards[:4], rewards2[:4])  # eval.episodes=2 copies per member
    for name, value in template.items():
        dim = population_dim(name, params[name].shape, value.shape, P)
        torch.testing.assert_close(params[name].narrow(dim, 0, 2), params2[name].narrow(dim, 0, 2), msg=name)
        assert not torch.equal(params[name].narrow(dim, 2, 1), params2[name].narrow(dim, 2, 1)), name


@pytest.mark.long(27)
def test_population_recipe_writes_single_run_outputs_per_member(tmp_path):
    proc = run_recipe("gdrs.py", tmp_path, *TINY, "episodes=4", "population=2")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (tmp_path / "checkpoint.pt").is_file()
    results = []
    for i in range(2):
        member = tmp_path / f"member_{i}"
        result = json.loads((member / "eval.json").read_text())
        assert result["episodes"] == 4 and result["frames"] == 20 and result["population"] == 2
        assert len(curve(member, "train", "return")) == 4
        assert len(json.loads((member / "trajectory.json").read_text())["duration"]) == 5
        evaluation = tmp_path / f"eval_{i}"
        assert run_recipe("evaluate.py", evaluation, f"checkpoint={member / 'checkpoint.pt'}",
                          "episodes=2", "optimality=false").returncode == 0
        report = json.loads((evaluation / "metrics.json").read_text())["metrics"]
        assert report["return"] == pytest.approx(result["return"], rel=1e-5)
        results.append(result["return"])
    assert results[0] != results[1]


def test_a_member_checkpoint_is_not_resumable(tmp_path, recipe_config):
    train(recipe_config(*TINY, "episodes=2", "population=2", "actor=mlp"), tmp_path / "first")
    with pytest.raises(CheckpointError, match="member 1 of a population"):
        train(recipe_config(*TINY, "episodes=4", "actor=mlp",
                            f"resume={tmp_path / 'first' / 'member_1' / 'checkpoint.pt'}"), tmp_path / "second")


@pytest.mark.parametrize(
    "overrides, message",
    [
        (["population=0"], "population=0 is invalid: must be an integer >= 1"),
    ],
)
def test_bad_population_is_refused(tmp_path, recipe_config, overrides, message):
    with pytest.raises(ValueError, match=message):
        train(recipe_config(*TINY, *overrides), tmp_path)
