"""The diagnosis against the DP: Q* against brute force, the optimum diagnosing itself, the recipe end to end."""

import json
from itertools import product
from types import SimpleNamespace

import pytest
import torch
from conftest import TINY, run_recipe
from test_solvers import TINY as TINY_SCENARIO

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.analysis.diagnosis import (
    chain_saturation,
    critic_greedy,
    critic_values,
    diagnose_member,
    dp_reference,
    member_runs,
    optimal_path,
    q_star,
    return_lost_per_branch,
    transition_diagnosis,
)
from rsma_torchrl.envs.physics.slot import GroundTerminals
from rsma_torchrl.modules.pairwise import PairwiseLayout
from rsma_torchrl.objectives.configs import DiffusionActorConfig
from rsma_torchrl.objectives.policies import make_policy
from rsma_torchrl.solvers.policies import TablePolicy
from rsma_torchrl.trainers.builders import make_agent, make_env, make_eval_env
from rsma_torchrl.trainers.checkpoint import CheckpointError, read_checkpoint, save_checkpoint
from rsma_torchrl.trainers.evaluation import evaluate
from rsma_torchrl.trainers.loops import train

SMALL_AREA = ["env.area_x=100", "env.area_y=100"]


def one_layout(env):
    return GroundTerminals(*(value[0] for value in env.terminals))


def test_q_star_equals_brute_force_over_every_continuation():
    gamma = 0.9
    env = RsmaMecEnv(TINY_SCENARIO, batch_size=1)
    ref = dp_reference(TINY_SCENARIO, one_layout(env), gamma)
    singles = torch.tensor(list(product(*[range(n) for n in env.action_branches.nvec])))
    n = len(singles)
    brute = RsmaMecEnv(TINY_SCENARIO, batch_size=n * n)
    td = brute.reset()
    td["action"] = brute.action_branches.encode(singles.repeat_interleave(n, 0))
    first = brute.step(td)
    second = first["next"].clone()
    second["action"] = brute.action_branches.encode(singles.repeat(n, 1))
    second = brute.step(second)
    returns = first["next", "reward"].squeeze(-1) + gamma * second["next", "reward"].squeeze(-1)
    brute_q = returns.view(n, n).max(1).values.double()                  # best continuation of each first action
    assert torch.allclose(q_star(ref, first[::n]), brute_q, rtol=1e-5, atol=1e-6)
    # and of each second-slot action from wherever the first one led: V*_N = 0
    assert torch.allclose(q_star(ref, second), second["next", "reward"].squeeze(-1).double(), rtol=1e-5, atol=1e-6)


def test_the_optimum_agrees_with_itself_and_loses_nothing_in_any_branch():
    cfg = ScenarioConfig(area_x=100.0, area_y=100.0, num_slots=8)
    env = RsmaMecEnv(cfg, batch_size=1)
    ref = dp_reference(cfg, one_layout(env), 1.0)
    table_policy = TablePolicy(cfg, ref.table, ref.optimal.model, ref.optimal.policy)
    optimum = SimpleNamespace(critic=None, eval_policy=table_policy, collect_policy=table_policy)
    path = optimal_path(env, ref)
    result = transition_diagnosis(optimum, env, ref, path)
    assert all(value == 1.0 for value in result["agreement"].values() if value == value), result["agreement"]
    assert "critic" not in result and result["entropy"] is None and result["saturation"] is None
    lost = return_lost_per_branch(optimum, env, ref)
    assert lost["agent"] == pytest.approx(float(path["next", "reward"].sum()), rel=1e-6)
    assert all(abs(v) < 1e-4 for k, v in lost.items() if k != "agent"), lost


def test_the_saturation_of_the_chains_tanh_is_measured_where_there_is_one():
    env = RsmaMecEnv(ScenarioConfig(area_x=100.0, area_y=100.0, num_slots=8), batch_size=16)
    states = env.reset()
    torch.manual_seed(0)
    paper, raw = (SimpleNamespace(eval_policy=make_policy(env, DiffusionActorConfig(denoising_steps=3,
                                                                                    eps_tanh=eps_tanh)))
                  for eps_tanh in (True, False))
    assert chain_saturation(paper, states)["saturated"] < 0.05 and chain_saturation(raw, states) is None
    last = paper.eval_policy.module[0].module.denoiser.out[-1]
    with torch.no_grad():  # pre-activations of |x| about 50: a trained chain's
        last.weight.mul_(250.0)
        last.bias.mul_(250.0)
    saturation = chain_saturation(paper, states)
    assert saturation["saturated"] > 0.9 and saturation["median_abs_input"] > 10


@pytest.mark.parametrize("combine", ["min", "mean"])
def test_the_critics_greedy_option_per_branch_is_the_argmax_of_the_critics_combined_as_the_loss_does(
        recipe_config, combine):
    """Two SAC critics whose option values are fixed vectors b0, b1 (zero last weights): the greedy option of
    each branch is its argmax of min(b0, b1) (of their mean with critic_combine=mean) in every state, and
    Q(s, a) the smaller (the mean) of b0 . a and b1 . a."""
    reduce = {"min": lambda x, dim: x.min(dim).values, "mean": lambda x, dim: x.mean(dim)}[combine]
    cfg = recipe_config(*TINY, f"loss.critic_combine={combine}")
    env = make_env(cfg, 16, 0)
    agent = make_agent(cfg, env)
    torch.manual_seed(1)
    biases = torch.randn(2, sum(env.action_branches.nvec))
    params = agent.loss.qvalue_network_params
    params["module", "4", "weight"].data.zero_()
    params["module", "4", "bias"].data.copy_(biases)
    states = env.rand_step(env.reset())
    expected = torch.stack([part.argmax(-1) for part in reduce(biases, 0).split(list(env.action_branches.nvec))])
    others = env.action_branches.decode(env.action_spec.rand())
    assert torch.equal(critic_greedy(agent, states, env.action_branches.nvec, others), expected.expand(16, -1))
    kind, values = critic_values(agent, states)
    by_critic = states["action"].double() @ biases.double().T
    assert kind == "Q" and torch.allclose(values, reduce(by_critic, -1))
    assert not torch.allclose(by_critic.min(-1).values, by_critic.mean(-1))


def test_a_pairwise_critics_greedy_option_is_its_best_with_the_other_branches_at_the_optimums(recipe_config):
    """A critic of every pair with fixed outputs: Q(s, a) is the layout's ``joint_value`` of the transition's
    action, and each branch's greedy option depends on the other branches' options it is ranked with."""
    cfg = recipe_config(*TINY, "loss.critic_pairs=all", "loss.num_critics=1")
    env = make_env(cfg, 16, 0)
    agent = make_agent(cfg, env)
    nvec = env.action_branches.nvec
    layout = PairwiseLayout(nvec, "all")
    torch.manual_seed(4)
    outputs = torch.randn(layout.outputs)
    params = agent.loss.qvalue_network_params
    params["module", "4", "weight"].data.zero_()
    params["module", "4", "bias"].data.copy_(outputs)
    states = env.rand_step(env.reset())
    kind, values = critic_values(agent, states)
    assert kind == "Q" and torch.allclose(values, layout.joint_value(outputs.double(), states["action"]))
    greedy = {}
    for seed in (0, 1):
        torch.manual_seed(seed)
        others = env.action_branches.decode(env.action_spec.rand())
        onehot = env.action_branches.encode(others).double()
        conditional = layout.conditional_option_values(outputs.double().expand(16, -1), onehot)
        expected = torch.stack([part.argmax(-1) for part in conditional.split(list(nvec), dim=-1)], dim=-1)
        greedy[seed] = critic_greedy(agent, states, nvec, others)
        assert torch.equal(greedy[seed], expected)
    assert not torch.equal(greedy[0], greedy[1])


@pytest.mark.parametrize("agent", [[], ["loss=dqn"],
                                   ["loss=ppo", "actor=mlp", "loss.steps_per_batch=5", "loss.minibatch_size=4"]])
def test_every_agent_of_a_population_is_diagnosed_over_its_snapshots(tmp_path, recipe_config, agent):
    train(recipe_config(*TINY, *SMALL_AREA, *agent, "episodes=4", "population=2", "checkpoint.snapshots=true"),
          tmp_path)
    members = member_runs(tmp_path)
    assert [m.directory.name for m in members] == ["member_0", "member_1"]
    reports = [diagnose_member(m) for m in members]
    for report, seed in zip(reports, (0, 1)):
        assert report["seed"] == seed and [p["episodes"] for p in report["over_training"]] == [2, 4]
        assert 0 < report["optimum"] and report["return"] == pytest.approx(report["optimality"] * report["optimum"])
        kind = report["final"]["dp_path"]["critic"]["kind"]
        assert kind == ("V" if "loss=ppo" in agent else "Q")
        assert ("replay" in report["final"]) == ("loss=ppo" not in agent)   # PPO keeps no replay buffer
        assert (report["final"]["dp_path"]["entropy"] is None) == ("loss=dqn" in agent)
        critic_agreement = report["final"]["dp_path"].get("critic_agreement")   # none for PPO's state value
        assert (critic_agreement is None) == ("loss=ppo" in agent)
        assert critic_agreement is None or critic_agreement.keys() == report["final"]["dp_path"]["agreement"].keys()
        assert (report["final"]["dp_path"]["saturation"] is None) == bool(agent)  # the diffusion actor only
    assert reports[0]["optimum"] != reports[1]["optimum"]                # each member on its own layout


def test_the_diagnosis_can_act_by_the_diffusion_policys_mode_over_chain_runs(tmp_path, recipe_config):
    cfg = recipe_config(*TINY, *SMALL_AREA, "episodes=2")
    train(cfg, tmp_path)
    (member,) = member_runs(tmp_path)
    report = diagnose_member(member, 64, mode_draws=4)
    mode_cfg = recipe_config(*TINY, *SMALL_AREA, "episodes=2", "eval.mode_draws=4")
    agent = make_agent(mode_cfg, make_env(mode_cfg, 1, 0))
    agent.loss.load_state_dict(member.checkpoint["agent_state"]["loss"])
    assert report["mode_draws"] == 4 and diagnose_member(member, 64)["mode_draws"] == 1
    assert report["return"] == pytest.approx(evaluate(agent.eval_policy, make_eval_env(mode_cfg))[0]["return"])
    with pytest.raises(ValueError, match="eval.mode_draws=0 is invalid"):
        diagnose_member(member, 64, mode_draws=0)


def test_a_member_of_a_moved_population_run_reads_its_own_population_checkpoint(tmp_path, recipe_config):
    train(recipe_config(*TINY, *SMALL_AREA, "episodes=2", "population=2"), tmp_path / "run")
    moved = (tmp_path / "run").rename(tmp_path / "moved")
    (member,) = member_runs(moved / "member_1")
    assert member.checkpoint["member"] == 1 and member.replay is not None
    population = read_checkpoint(moved / "checkpoint.pt")
    population["counters"]["episodes"] = 1                    # replay rows of another episode than the member's
    save_checkpoint(moved / "checkpoint.pt", population)
    with pytest.raises(CheckpointError, match="is of episode 2, its population's checkpoint of episode 1"):
        member_runs(moved / "member_1")


@pytest.mark.long(18)
def test_the_diagnose_recipe_writes_json_and_png_and_random_layouts_are_refused(tmp_path, recipe_config):
    run_dir = tmp_path / "run"
    train(recipe_config(*TINY, *SMALL_AREA, "episodes=2"), run_dir)
    done = run_recipe("diagnose.py", run_dir, f"run={run_dir}")
    assert done.returncode == 0, done.stderr[-2000:]
    report = json.loads((run_dir / "diagnosis.json").read_text())
    assert set(report["return_lost"]) == {"move", "altitude", "duration", "offload_0", "offload_1", "offload_2",
                                          "power_0", "power_1", "power_2"}
    assert (run_dir / "diagnosis.png").stat().st_size > 5_000  # a drawn figure (palette PNG)
    # (d) replays the run's own evaluation episodes: the agent's return is its eval.json's
    assert report["return"] == pytest.approx(json.loads((run_dir / "eval.json").read_text())["return"], rel=1e-5)
    done = run_recipe("diagnose.py", run_dir, f"run={run_dir}", "mode_draws=2", "replay_states=16")
    assert done.returncode == 0, done.stderr[-2000:]
    assert json.loads((run_dir / "diagnosis_mode2.json").read_text())["mode_draws"] == 2
    train(recipe_config(*TINY, *SMALL_AREA, "episodes=2", "env.layout=random"), tmp_path / "random")
    with pytest.raises(ValueError, match="env.layout='random' is invalid for the diagnosis"):
        diagnose_member(member_runs(tmp_path / "random")[0])
