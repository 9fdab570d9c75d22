"""Every bad training option is refused by name before anything runs; a diverging run stops with a reason."""

import pytest
import torch
from conftest import TINY
from torchrl.envs.utils import ExplorationType, set_exploration_type

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.modules.diffusion import ChainNoise, NoiseMarginalLogits, ReverseDiffusion
from rsma_torchrl.modules.distribution import FactorizedCategorical
from rsma_torchrl.modules.pairwise import critic_outputs
from rsma_torchrl.objectives.agent import TrainingDivergedError
from rsma_torchrl.objectives.gdrs import GdrsSACLoss
from rsma_torchrl.objectives.policies import with_chain_noise
from rsma_torchrl.trainers import loops
from rsma_torchrl.trainers.builders import (
    make_agent,
    make_env,
    make_eval_env,
    seed_everything,
    validate_training_config,
)
from rsma_torchrl.trainers.checkpoint import read_checkpoint
from rsma_torchrl.trainers.curves import curve
from rsma_torchrl.trainers.evaluation import evaluate
from rsma_torchrl.trainers.loops import train
from rsma_torchrl.trainers.n_step import EpisodeEndMultiStep

# the loss's chain noise from the evaluation seed (not the default fresh draw): two losses compared on one batch
# see the same noise, and a tiny run's average and trained weights act differently
SAME_LOSS_NOISE = ["actor.loss_noise=fixed"]


def same_parameters(a, b) -> bool:
    """Whether two policies act with the very same parameter tensors (evaluation's and collection's do)."""
    return {id(p) for p in a.parameters()} == {id(p) for p in b.parameters()}


@pytest.mark.parametrize(
    "overrides, message",
    [
        (["replay.size=32", "replay.batch_size=64"], "replay.size=32 is invalid: must be >= replay.batch_size=64"),
        (["eval.every_episodes=0"], "eval.every_episodes=0"),
        (["checkpoint.every_episodes=0"], "checkpoint.every_episodes=0"),
        (["logger.log_interval=0"], "logger.log_interval=0"),
        (["loss.tau=-1"], "loss.tau=-1"),
        (["loss.tau=2"], "loss.tau=2"),
        (["loss.alpha=-1"], "loss.alpha=-1"),
        (["loss.alpha=nan"], "loss.alpha=nan"),
        (["loss.learn_alpha=3"], "loss.learn_alpha=3"),
        (["loss.lr_alpha=0"], "loss.lr_alpha=0"),
        (["loss.target_entropy_fraction=2"], "loss.target_entropy_fraction=2"),
        (["seed=-1"], "seed=-1"),
        (["seed=abc"], "seed='abc'"),
        (["env_seed=-1"], "env_seed=-1 is invalid: must be an integer >= 0"),
        (["env_seed=x"], "env_seed='x'"),
        (["optim.lr_actor=abc"], "optim.lr_actor='abc'"),
        (["optim.lr_critic=inf"], "optim.lr_critic=inf"),
        (["optim.lr_actor=0"], "optim.lr_actor=0"),
        (["optim.gamma=1.5"], "optim.gamma=1.5"),
        (["optim.updates_per_transition=-1"], "optim.updates_per_transition=-1"),
        (["episodes=2.5"], "episodes=2.5"),
        (["num_envs=0"], "num_envs=0"),
        (["collector.init_random_steps=-1"], "collector.init_random_steps=-1"),
        (["eval.layout_seed=-3"], "eval.layout_seed=-3"),
        (["actor.denoising_steps=0"], "actor.denoising_steps=0"),
        (["actor.denoising_steps=5000"], "actor.denoising_steps=5000"),
        (["actor.eval_seed=x"], "actor.eval_seed='x'"),
        (["actor.beta_min=0"], "actor.beta_min=0"),
        (["actor.hidden_width=0"], "actor.hidden_width=0 is invalid: must be an integer >= 1"),
        (["actor.beta_max=0.05"], "actor.beta_max=0.05"),
        (["device=tpu"], "device='tpu'"),
        (["mish=relu"], "mish='relu'"),
        (["chain=jit"], "chain='jit' is invalid: must be one of ('autograd', 'fused')"),
        (["chain=fused", "actor=mlp"],
         "chain='fused' is invalid: must be 'autograd' unless loss=sac and actor=diffusion"),
        (["flush_denormals=maybe"], "flush_denormals='maybe'"),
        (["exp_name=3"], "exp_name=3"),
        (["loss=dqn", "loss.eps_init=2"], "loss.eps_init=2"),
        (["loss=dqn", "loss.eps_steps=0"], "loss.eps_steps=0"),
        (["loss=dqn", "loss.double_dqn=maybe"], "loss.double_dqn='maybe'"),
        (["loss=ppo", "actor=mlp", "loss.epochs=0"], "loss.epochs=0"),
        (["loss=ppo", "actor=mlp", "loss.clip_epsilon=0"], "loss.clip_epsilon=0"),
        (["loss=ppo", "actor=mlp", "loss.gae_lambda=-0.1"], "loss.gae_lambda=-0.1"),
        (["loss=ppo", "actor=mlp", "loss.max_grad_norm=0"], "loss.max_grad_norm=0"),
        (["loss=ppo", "actor=mlp", "loss.minibatch_size=abc"], "loss.minibatch_size='abc'"),
        (["optim.n_steps=0"], "optim.n_steps=0"),
        (["loss.num_critics=0"], "loss.num_critics=0"),
        (["loss.critic_pairs=some"], "loss.critic_pairs='some' is invalid: must be one of ('none', 'flight', 'all')"),
        (["loss.critic_combine=max"], "loss.critic_combine='max' is invalid: must be one of ('min', 'mean')"),
        (["loss=ppo", "actor=mlp", "optim.n_steps=3"], "optim.n_steps=3 is invalid: must be 1 with loss=ppo"),
        (["loss=ppo"], "actor=diffusion is invalid: must be one of ('mlp', 'set') with loss=ppo: PPORS's policy"),
        (["loss=dqn", "actor=set"], "actor=set is invalid: must be one of ('diffusion', 'mlp') with loss=dqn"),
        (["actor.logit_bound=0"], "actor.logit_bound=0"),
        (["actor=mlp", "actor.logit_bound=-2"], "actor.logit_bound=-2"),
        (["actor.logit_scale=0"], "actor.logit_scale=0"),
        (["actor=mlp", "+actor.logit_scale=0.1"], "actor.logit_scale=0.1 is invalid: must be absent, MlpActorConfig"),
        (["actor.logit_scale=0.2", "actor.learn_logit_scale=maybe"],
         "actor.learn_logit_scale='maybe' is invalid: must be true or false"),
        (["actor.eps_tanh=2"], "actor.eps_tanh=2 is invalid: must be true or false"),
        (["actor.loss_noise=noisy"], "actor.loss_noise='noisy' is invalid: must be one of ('fixed', 'fresh')"),
        (["actor.saturation_penalty=-1"], "actor.saturation_penalty=-1 is invalid: must be"),
        (["actor.saturation_penalty=1", "actor.eps_tanh=false"],
         "actor.saturation_penalty=1 is invalid: must be 0 with actor.eps_tanh=false"),
        (["eval.ema_decay=1"], "eval.ema_decay=1 is invalid: must be < 1"),
        (["eval.ema_decay=-0.5"], "eval.ema_decay=-0.5 is invalid: must be a finite number in (0, 1]"),
        (["eval.ema_decay=fast"], "eval.ema_decay='fast' is invalid: must be a finite number"),
        (["loss=dqn", "eval.ema_decay=0.99"], "eval.ema_decay=0.99 is invalid: must be 0 unless loss=sac"),
        (["actor=mlp", "+actor.saturation_penalty=0.5"],
         "actor.saturation_penalty=0.5 is invalid: must be absent, MlpActorConfig"),
        (["eval.mode_draws=0"], "eval.mode_draws=0 is invalid: must be"),
        (["eval.mode_draws=2.5"], "eval.mode_draws=2.5 is invalid: must be"),
        (["actor=mlp", "eval.mode_draws=4"], "eval.mode_draws=4 is invalid: must be 1 unless loss=sac and actor"),
        (["loss=dqn", "eval.mode_draws=4"], "eval.mode_draws=4 is invalid: must be 1 unless loss=sac and actor"),
    ],
)
def test_bad_training_options_name_the_option_and_the_range(recipe_config, overrides, message):
    with pytest.raises(ValueError, match="is invalid: must") as err:
        validate_training_config(recipe_config(*overrides))
    assert message in str(err.value)


def test_the_recipe_defaults_are_valid(recipe_config):
    for name in ("gdrs", "dqn", "ppo"):
        validate_training_config(recipe_config(name=name))


@pytest.mark.parametrize(
    "overrides, what",
    [
        (["optim.lr_actor=1e9"], "the policy's logits are not finite"),
        (["optim.lr_critic=1e9"], "non-finite loss term(s) {'loss_qvalue'"),
        (["loss=dqn", "optim.lr_critic=1e12"], "non-finite loss term(s) {'loss'"),
    ],
)
def test_a_diverging_run_stops_naming_the_term_and_the_update(tmp_path, recipe_config, overrides, what):
    with pytest.raises(TrainingDivergedError, match=r"training diverged (at|after) update \d+") as err:
        train(recipe_config(*TINY, "episodes=20", *overrides), tmp_path)
    assert what in str(err.value)


def test_training_flushes_denormals_only_while_it_runs(tmp_path, recipe_config, monkeypatch):
    seen, real = [], loops.train_off_policy

    def spy(cfg, run_dir):
        seen.append(float(torch.tensor([1e-39]) * 0.5))
        return real(cfg, run_dir)

    monkeypatch.setattr(loops, "train_off_policy", spy)
    train(recipe_config(*TINY, "episodes=1"), tmp_path)
    assert seen == [0.0]                                   # flushed inside the run (the default)
    assert float(torch.tensor([1e-39]) * 0.5) != 0.0       # the IEEE default again afterwards


def test_n_step_transitions_sum_the_next_rewards_and_end_with_the_episode():
    n, gamma, slots = 3, 0.9, 5
    env = RsmaMecEnv(ScenarioConfig(num_slots=slots), batch_size=2)
    torch.manual_seed(0)
    rollout = env.rollout(2 * slots, break_when_any_done=False)        # [2, 10]: two episodes per copy
    transform, rows = EpisodeEndMultiStep(n, gamma), []
    for t in range(2 * slots):                                           # one step per batch, as the collector
        out = transform.inv(rollout[:, t:t + 1])
        if out is not None:
            rows.append(out)
    rows = torch.cat(rows, dim=1)
    assert rows.shape == (2, 2 * slots - n)                              # the last n steps wait for more data
    reward = rollout["next", "reward"].squeeze(-1)
    for t in range(2 * slots - n):
        m = min(n, slots - t % slots)                                    # a window stops at its episode's end
        expected = sum(gamma**j * reward[:, t + j] for j in range(m))
        assert torch.allclose(rows["next", "reward"][:, t].squeeze(-1), expected)
        assert (rows["steps_to_next_obs"][:, t] == m).all()
        assert torch.equal(rows["next", "observation"][:, t], rollout["next", "observation"][:, t + m - 1])
        # done is the window's last step's: a window reaching the last slot ends, no bootstrap past it
        assert torch.equal(rows["next", "done"][:, t], rollout["next", "done"][:, t + m - 1])
    assert rows["next", "done"][:, 2:5].all() and not rollout["next", "done"][:, 2:4].any()


def test_the_n_step_option_reaches_the_replay_buffer(tmp_path, recipe_config):
    steps = {}
    for n in (1, 3):
        train(recipe_config(*TINY, "episodes=2", f"optim.n_steps={n}"), tmp_path / str(n))
        rows = read_checkpoint(tmp_path / str(n) / "checkpoint.pt")["buffer"]["rows"]
        steps[n] = rows.get("steps_to_next_obs")
    assert steps[1] is None and int(steps[3].max()) == 3


@pytest.mark.parametrize("critics", [1, 2])
def test_the_number_of_critics_reaches_the_loss(recipe_config, critics):
    cfg = recipe_config(*TINY, f"loss.num_critics={critics}")
    env = make_env(cfg, 1, 0)
    loss = make_agent(cfg, env).loss
    assert loss.num_qvalue_nets == critics
    assert next(iter(loss.qvalue_network_params.values(True, True))).shape[0] == critics


@pytest.mark.parametrize("pairs, learn_alpha, population", [("none", False, 1), ("flight", False, 1),
                                                             ("all", True, 2)])
def test_the_critic_pairs_reach_the_critics_outputs_and_the_loss(recipe_config, pairs, learn_alpha, population):
    cfg = recipe_config(*TINY, f"loss.critic_pairs={pairs}", f"loss.learn_alpha={learn_alpha}")
    env = make_env(cfg, population, 0)
    loss = make_agent(cfg, env, population).loss
    assert type(loss) is GdrsSACLoss
    assert (loss.combination is None) == (pairs == "none")
    assert loss.combination is None or loss.combination.layout.pairs == pairs
    assert loss.log_alpha.shape == ((population,) if learn_alpha and population > 1 else ())
    outputs = loss.qvalue_network(env.reset().select("observation"))["action_value"]
    assert outputs.shape == (population, critic_outputs(env.action_branches.nvec, pairs))


@pytest.mark.parametrize("pairs, combine, critics, torchrl_path", [
    ("none", "min", 2, True), ("none", "mean", 2, False), ("flight", "mean", 2, False), ("flight", "mean", 1, False)])
def test_the_critic_combine_reaches_the_loss(recipe_config, pairs, combine, critics, torchrl_path):
    cfg = recipe_config(*TINY, f"loss.critic_pairs={pairs}", f"loss.critic_combine={combine}",
                        f"loss.num_critics={critics}")
    loss = make_agent(cfg, make_env(cfg, 1, 0)).loss
    assert (loss.combination is None) == torchrl_path
    assert torchrl_path or loss.combination.combine == combine


def test_one_critic_averaged_is_torchrls_loss(recipe_config):
    """The mean of one critic is its minimum: the loss takes torchrl's critic path, as with 'min'."""
    cfg = recipe_config(*TINY, "loss.critic_combine=mean", "loss.num_critics=1")
    assert make_agent(cfg, make_env(cfg, 1, 0)).loss.combination is None


@pytest.mark.parametrize("combine, share, torchrl_path", [("mean", 0.5, False), ("min", 0.0, True)])
def test_two_critics_combine_by_their_mean_or_their_minimum(recipe_config, combine, share, torchrl_path):
    """Two critics whose second is the first plus c on every option value (Q(s, a) + c * branches) against
    the first alone: with 'mean' the soft values are higher by c * branches / 2, so the targets are by gamma times
    that on states that go on and the actor's loss is lower by it; with 'min' (torchrl's) they are equal."""
    cfg = recipe_config(*TINY, *SAME_LOSS_NOISE, "loss.num_critics=1")
    env = make_env(cfg, 4, 0)
    seed_everything(0)
    one = make_agent(cfg, env).loss
    seed_everything(0)
    two = make_agent(recipe_config(*TINY, *SAME_LOSS_NOISE, "loss.num_critics=2", f"loss.critic_combine={combine}"),
                     env).loss
    assert (two.combination is None) == torchrl_path
    c, branches = 0.7, len(env.action_branches.nvec)
    state = two.state_dict()
    for name, value in one.state_dict().items():
        state[name] = value.expand_as(state[name]).clone()
        if name.endswith("qvalue_network_params.module.4.bias"):
            state[name][1] += c
    two.load_state_dict(state)
    batch = env.rollout(3, break_when_any_done=False).reshape(-1)
    gamma = one.value_estimator.gamma
    going_on = (~batch["next", "done"].squeeze(-1)).float()
    shift = share * c * branches
    with set_exploration_type(ExplorationType.DETERMINISTIC):  # the chain's noise as in the loss's forward
        torch.testing.assert_close(two.target_value(batch.clone()),
                                   one.target_value(batch.clone()) + gamma * going_on * shift, rtol=1e-5, atol=1e-5)
        torch.testing.assert_close(two.actor_loss(batch.clone())[0], one.actor_loss(batch.clone())[0] - shift,
                                   rtol=1e-5, atol=1e-5)


def pairwise_twin(recipe_config):
    """GDRS with one critic and the same agent with a critic of every pair whose tables are zero and whose
    option values are the other's (weights copied, targets too): the same Q in every state and action."""
    cfg = recipe_config(*TINY, *SAME_LOSS_NOISE, "loss.num_critics=1")
    env = make_env(cfg, 4, 0)
    seed_everything(0)
    plain = make_agent(cfg, env).loss
    seed_everything(0)
    pairwise = make_agent(recipe_config(*TINY, *SAME_LOSS_NOISE, "loss.num_critics=1", "loss.critic_pairs=all"),
                          env).loss
    options = sum(env.action_branches.nvec)
    state = pairwise.state_dict()
    for name, value in plain.state_dict().items():
        if state[name].shape == value.shape:
            state[name] = value.clone()
        else:  # the critics' last layer: the option values' rows, then zero table rows
            state[name] = torch.zeros_like(state[name])
            state[name][:, :options] = value
    pairwise.load_state_dict(state)
    batch = env.rollout(3, break_when_any_done=False).reshape(-1)
    return plain, pairwise, batch


def test_pairwise_critics_with_zero_tables_give_torchrls_discrete_sac_loss(recipe_config):
    """With one critic the three overridden parts (the targets, the chosen Q, the actor's expectation) reduce to
    torchrl's per-branch sums; non-zero tables change the critic's and the actor's loss."""
    plain, pairwise, batch = pairwise_twin(recipe_config)
    expected, got = plain(batch.clone()), pairwise(batch.clone())
    for key in ("loss_actor", "loss_qvalue", "loss_alpha"):
        torch.testing.assert_close(got[key], expected[key], rtol=1e-5, atol=1e-6)
    last = [p for name, p in pairwise.named_parameters() if name.startswith("qvalue_network_params")][-1]
    options = pairwise.combination.layout.options
    torch.manual_seed(3)
    with torch.no_grad():
        last[:, options:] = torch.randn_like(last[:, options:])
    changed = pairwise(batch.clone())
    assert not torch.allclose(changed["loss_qvalue"], expected["loss_qvalue"])
    assert not torch.allclose(changed["loss_actor"], expected["loss_actor"])


@pytest.mark.parametrize("loss_noise, fresh", [("fixed", False), ("fresh", True)])
def test_the_loss_noise_option_decides_whether_each_update_draws_new_chain_noise(recipe_config, loss_noise, fresh):
    cfg = recipe_config(*TINY, f"actor.loss_noise={loss_noise}")
    env = make_env(cfg, 8, 0)
    agent = make_agent(cfg, env)
    batch = env.rollout(2, agent.collect_policy, break_when_any_done=False).reshape(-1)
    first, second = (agent.loss(batch.clone()) for _ in range(2))
    for key in ("loss_actor", "loss_qvalue"):
        assert torch.equal(first[key], second[key]) != fresh, key


def test_the_mode_draws_option_makes_the_eval_policy_the_mode_over_that_many_chain_runs(recipe_config):
    """eval.mode_draws = N: the evaluation policy's logits are its branch probabilities averaged over N runs
    of the chain, collection's policy is unchanged; 1 is the paper's single run."""
    agents = {}
    for draws in (1, 8):
        cfg = recipe_config(*TINY, f"eval.mode_draws={draws}")
        env = make_env(cfg, 4, 0)
        seed_everything(0)
        agents[draws] = make_agent(cfg, env)
    one, many = agents[1], agents[8]
    assert same_parameters(one.eval_policy, one.collect_policy) and same_parameters(many.eval_policy,
                                                                                     many.collect_policy)
    state = env.reset()
    chain = next(m for m in many.collect_policy.modules() if isinstance(m, ReverseDiffusion))
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        expected = NoiseMarginalLogits(chain, env.action_branches.nvec, 8, ChainNoise(0))(state["observation"])
        single = with_chain_noise(env, many.collect_policy, ChainNoise(0)).get_dist(state.clone()).logits
        torch.testing.assert_close(one.eval_policy.get_dist(state.clone()).logits, single)
        torch.testing.assert_close(many.eval_policy.get_dist(state.clone()).logits, expected)
        action = many.eval_policy(state.clone())["action"]
    assert not torch.allclose(expected, single)
    assert torch.equal(action, FactorizedCategorical(expected, env.action_branches.nvec).mode)


@pytest.mark.parametrize("population", [1, 2])
def test_the_saturation_penalty_is_a_loss_term_of_every_sample_only_when_set(recipe_config, population):
    batches = {}
    for penalty in (0.0, 2.0):
        cfg = recipe_config(*TINY, f"actor.saturation_penalty={penalty}", f"population={population}")
        env = make_env(cfg, 4 * population, 0)
        agent = make_agent(cfg, env)
        with torch.no_grad():  # a trained chain's pre-activations: |x| of 15-100
            for layer in (agent.loss.actor_network_params["module", "0", "module", "denoiser", "out", "3"]).values():
                layer.mul_(300.0)
        batch = env.rollout(2, agent.collect_policy, break_when_any_done=False)
        batch = batch.reshape(population, -1) if population > 1 else batch.reshape(-1)
        batches[penalty] = agent.loss(batch.clone())
    assert "loss_saturation" not in batches[0.0].keys()
    penalty = batches[2.0]["loss_saturation"]
    assert penalty.shape == batches[2.0]["loss_actor"].shape and bool((penalty > 0).all())


@pytest.mark.parametrize("name, paper", [
    ("gdrs_tuned", []), ("dqnrs_tuned", ["loss=dqn"]),
    ("ppors_tuned", ["loss=ppo", "actor=mlp", "actor=mlp"]),
])
def test_a_named_tuned_agent_is_its_paper_agent_with_other_options(recipe_config, name, paper):
    tuned, reference = recipe_config(f"agent={name}"), recipe_config(*paper)
    validate_training_config(tuned)
    assert (tuned.loss.name, tuned.actor.name) == (reference.loss.name, reference.actor.name)
    changed = {key for key in ("optim", "loss", "actor", "replay") if tuned[key] != reference[key]}
    assert changed, f"agent={name} changes nothing"


def test_the_tuned_gdrs_is_the_measured_configuration(recipe_config):
    """agent=gdrs_tuned is the paper's GDRS with exactly the options of the study's row that it names
    (gdrs-tuned-critics2-mean in results/learning/explore/), evaluated by the mode over 16 chain runs as that
    row was, so the committed results are those of the named agent."""
    tuned = recipe_config("agent=gdrs_tuned")
    measured = recipe_config("actor.denoising_steps=5", "actor.loss_noise=fresh", "actor.saturation_penalty=1",
                             "eval.ema_decay=0.999", "loss.critic_combine=mean", "eval.mode_draws=16")
    assert {key: tuned[key] for key in tuned if key != "agent"} == {key: measured[key] for key in measured
                                                                     if key != "agent"}


def test_a_short_tuned_run_improves_on_a_small_scenario(tmp_path, recipe_config):
    """K = 2, N = 20, 12 episodes of the tuned GDRS (a 5-step chain): its deterministic evaluation beats its
    untrained self. Its moving average's decay is scaled to the run's 240 updates (0.999 would still weigh
    the initial weights by 0.79)."""
    cfg = recipe_config("agent=gdrs_tuned", "env.num_gts=2", "env.num_slots=20", "episodes=12",
                        "actor.denoising_steps=5", "eval.ema_decay=0.9", "eval.every_episodes=100",
                        "eval.optimality=false", "eval.noise_seeds=0", "logger.mode=disabled", "seed=0")
    seed_everything(cfg.seed)
    untrained = make_agent(cfg, make_env(cfg, 1, cfg.seed))
    before = evaluate(untrained.eval_policy, make_eval_env(cfg))[0]["return"]
    after = train(cfg, tmp_path)["return"]
    assert after > before + 0.2 * abs(before), (before, after)


@pytest.mark.parametrize("population", [1, 2])
def test_the_ema_option_evaluates_a_moving_average_of_the_actors_weights(recipe_config, population):
    """eval.ema_decay = d: after every update the averaged weights move (1 - d) of the way to the trained
    ones (the first update copies them), the eval policy acts with the average and the online eval policy
    with the trained weights; collection and the loss see only the trained weights."""
    decay = 0.5
    cfg = recipe_config(*TINY, f"eval.ema_decay={decay}", f"population={population}")
    env = make_env(cfg, 4, 0, population)
    agent = make_agent(cfg, env, population)
    online = list(agent.collect_policy.parameters())
    averaged = list(agent.evaluation.average.module.parameters())
    assert len(online) == len(averaged) and not any(p.requires_grad for p in averaged)
    batch = env.rollout(3, agent.collect_policy, break_when_any_done=False)
    batch = batch.reshape(population, -1) if population > 1 else batch.reshape(-1)
    expected = None
    for _ in range(3):
        agent.step_optimizers(agent.loss(batch.clone()))
        now = [p.detach().clone() for p in online]
        expected = now if expected is None else [decay * e + (1 - decay) * n for e, n in zip(expected, now)]
    for average, value in zip(averaged, expected):
        torch.testing.assert_close(average, value)
    assert any(not torch.allclose(a, t) for a, t in zip(averaged, online))
    state = env.reset()
    trained = with_chain_noise(env, agent.collect_policy, ChainNoise(0))  # evaluation's noise
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        evaluated = agent.eval_policy.get_dist(state.clone()).logits
        torch.testing.assert_close(agent.online_eval_policy.get_dist(state.clone()).logits,
                                   trained.get_dist(state.clone()).logits)
        torch.testing.assert_close(evaluated, with_chain_noise(env, agent.evaluation.average.module, ChainNoise(0))
                                   .get_dist(state.clone()).logits)
        assert not torch.allclose(evaluated, trained.get_dist(state.clone()).logits)
    # the average is the evaluation's: beside the loss's state, not in it
    assert "policy_average" in agent.weights() and not any(key.startswith("policy_average")
                                                           for key in agent.loss.state_dict())


def test_without_the_ema_option_the_eval_policy_is_the_trained_actor(recipe_config):
    agent = make_agent(recipe_config(*TINY), make_env(recipe_config(*TINY), 2, 0))
    assert agent.evaluation.average is None and agent.online_eval_policy is None
    assert same_parameters(agent.eval_policy, agent.collect_policy)
    assert set(agent.weights()) == {"loss"}


def test_an_ema_run_reports_the_average_and_the_trained_weights(tmp_path, recipe_config):
    result = train(recipe_config(*TINY, *SAME_LOSS_NOISE, "episodes=4", "eval.ema_decay=0.9", "eval.mode_draws=2"),
                   tmp_path)
    assert {"return", "online_return"} <= set(result.metrics) and result["return"] != result["online_return"]


@pytest.mark.parametrize("random_steps, updates", [(0, 13), (10, 11)])
def test_the_random_steps_come_before_the_first_update(tmp_path, recipe_config, random_steps, updates):
    """20 transitions (4 episodes of 5 slots), batch 8: updates start at transition 8 without random steps
    (13 updates), and at the last random one with 10 (11): the option holds the learning back."""
    train(recipe_config(*TINY, "episodes=4", f"collector.init_random_steps={random_steps}"), tmp_path)
    counters = read_checkpoint(tmp_path / "checkpoint.pt")["counters"]
    assert (counters["frames"], counters["updates"]) == (20, updates)


def test_the_main_job_samples_the_chain_in_the_loss_as_collection_does(recipe_config):
    """The paper's GDRS (no overrides) draws new chain noise in every loss evaluation, from the same sampler
    as collection: with the same RNG state the loss's actor gives exactly the logits collection gets."""
    cfg = recipe_config(*TINY)
    assert cfg.actor.loss_noise == "fresh"
    env = make_env(cfg, 4, 0)
    agent = make_agent(cfg, env)
    state = env.reset()

    def loss_logits():
        with torch.no_grad(), agent.loss.actor_network_params.to_module(agent.loss.actor_network):
            return agent.loss.actor_network.get_dist(state.clone()).logits

    torch.manual_seed(7)
    with torch.no_grad():
        collected = agent.collect_policy.get_dist(state.clone()).logits
    torch.manual_seed(7)
    torch.testing.assert_close(loss_logits(), collected, rtol=0, atol=0)
    assert not torch.equal(loss_logits(), loss_logits())  # and a new draw at every evaluation


def test_the_fused_chain_option_reaches_the_actor_and_a_short_run_trains(tmp_path, recipe_config):
    """chain=fused: the agent's diffusion chains are ``modules.fused_chain``'s and a run with it trains; a chain form
    it does not fuse is refused by name (its logits and gradients against autograd's: tests/test_fused_chain.py)."""
    cfg = recipe_config(*TINY, "chain=fused", "mish=fast", "episodes=4")
    policy = make_agent(cfg, make_env(cfg, 2, 0)).collect_policy
    chains = [m for m in policy.modules() if isinstance(m, ReverseDiffusion)]
    assert chains and all(chain.fused for chain in chains)
    assert train(cfg, tmp_path).updates > 0
    with pytest.raises(ValueError, match="chain='fused' is invalid with actor.logit_bound"):
        make_agent(recipe_config(*TINY, "chain=fused", "actor.logit_bound=3"), make_env(cfg, 2, 0))


def test_the_hidden_width_option_sets_the_denoisers_width_and_a_narrow_chain_trains(tmp_path, recipe_config):
    """actor.hidden_width = H: the denoiser's two hidden layers have H units (the paper's 256 by default)."""
    cfg = recipe_config(*TINY, "actor.hidden_width=32", "episodes=6")
    chain = next(m for m in make_agent(cfg, make_env(cfg, 2, 0)).collect_policy.modules()
                 if isinstance(m, ReverseDiffusion))
    assert chain.denoiser.inp.weight.shape[0] == 32 and chain.denoiser.out[1].weight.shape == (32, 32)
    default = recipe_config(*TINY)
    assert next(m for m in make_agent(default, make_env(default, 2, 0)).collect_policy.modules()
                if isinstance(m, ReverseDiffusion)).denoiser.inp.weight.shape[0] == 256
    assert train(cfg, tmp_path).updates > 0


def test_eval_at_start_evaluates_the_starting_policy_and_leaves_the_training_as_it_was(tmp_path, recipe_config):
    """eval.at_start adds an evaluation at episode 0, of the agent as built (a fresh one's return), and changes no
    training episode."""
    overrides = [*TINY, "episodes=4"]
    train(recipe_config(*overrides), tmp_path / "plain")
    train(recipe_config(*overrides, "eval.at_start=true"), tmp_path / "at_start")
    plain, at_start = (curve(tmp_path / name, "eval", "return") for name in ("plain", "at_start"))
    assert [step for step, _ in at_start] == [0] + [step for step, _ in plain]
    config = recipe_config(*overrides)
    seed_everything(config.seed)
    fresh = make_agent(config, make_env(config, 1, config.seed))
    assert at_start[0][1] == pytest.approx(evaluate(fresh.eval_policy, make_eval_env(config))[0]["return"], rel=1e-6)
    assert curve(tmp_path / "plain", "train", "return") == curve(tmp_path / "at_start", "train", "return")
