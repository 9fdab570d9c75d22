"""Learning from the exact optimum: the BC loss by hand, the DP expert's demonstrations and labels, the seeds kept
apart, a short cloning run that learns, and the policy file."""

import dataclasses
import json

import numpy as np
import pytest
import torch
from tensordict import TensorDict
from torch.nn import functional

from rsma_torchrl.benchmark import HELD_OUT_SEEDS
from rsma_torchrl.envs.config import ScenarioConfig
from rsma_torchrl.envs.rsma_mec import RsmaMecEnv
from rsma_torchrl.imitation.cloning import imitate
from rsma_torchrl.imitation.config import FIRST_DEMONSTRATION_SEED, ImitationConfig
from rsma_torchrl.imitation.demonstrations import episodes, expert_labels, layout_policies, layouts_env
from rsma_torchrl.objectives.configs import MlpActorConfig
from rsma_torchrl.objectives.imitation import FactorizedBCLoss
from rsma_torchrl.objectives.policies import make_policy
from rsma_torchrl.objectives.policy_file import PolicyFileError, read_policy, save_policy
from rsma_torchrl.sealed_file import write_sealed
from rsma_torchrl.solvers.optimum import episode_optima
from rsma_torchrl.trainers.checkpoint import KIND as CHECKPOINT_KIND
from rsma_torchrl.trainers.evaluation import eval_optima, evaluate

SMALL = ScenarioConfig(num_slots=8, observe_tasks=True)


def test_the_bc_loss_is_the_sum_of_the_branches_cross_entropies():
    env = layouts_env(SMALL, [0])
    policy = make_policy(env, MlpActorConfig())
    nvec = env.action_branches.nvec
    observation = torch.rand(6, env.observation_spec["observation"].shape[-1])
    targets = [torch.randint(n, (6,)) for n in nvec]
    action = torch.cat([functional.one_hot(t, n) for t, n in zip(targets, nvec)], dim=-1).bool()
    loss = FactorizedBCLoss(policy, reduction="none")(TensorDict({"observation": observation, "action": action}, [6]))
    logits = policy.module[0](TensorDict({"observation": observation}, [6]))["logits"]
    by_hand = sum(functional.cross_entropy(part, t, reduction="none")
                  for part, t in zip(logits.split(list(nvec), dim=-1), targets))
    torch.testing.assert_close(loss["loss_bc"], by_hand)
    with pytest.raises(ValueError, match="reduction='max' is invalid"):
        FactorizedBCLoss(policy, reduction="max")


def test_the_dp_experts_episodes_are_each_layouts_optimum():
    seeds = [3, 11]
    env = layouts_env(SMALL, seeds)
    rollout = episodes(env, layout_policies("dp", SMALL, seeds))
    returns = rollout["next", "reward"].sum((-2, -1)).double()
    torch.testing.assert_close(returns, episode_optima(SMALL, env.terminals), rtol=1e-5, atol=0.0)
    # the layouts are the fixed layouts of the seeds, as per-layout runs and held-out evaluations use them
    for i, seed in enumerate(seeds):
        single = layouts_env(SMALL.replace(layout="fixed"), [seed])
        assert torch.equal(env.terminals.gt_position[i], single.terminals.gt_position[0])


def test_the_experts_labels_of_its_own_episode_are_its_actions_and_differ_elsewhere():
    seeds = [4]
    env = layouts_env(SMALL, seeds)
    expert = layout_policies("dp", SMALL, seeds)
    own = episodes(env, expert)
    assert torch.equal(expert_labels(expert, own), own["action"])
    other = episodes(env, layout_policies("hover", SMALL, seeds))
    labels = expert_labels(expert, other)
    assert labels.shape == other["action"].shape and not torch.equal(labels, other["action"])


def test_demonstration_layouts_are_disjoint_from_every_held_out_and_study_layout():
    config = ImitationConfig()
    demonstrations = set(config.demonstration_seeds)
    assert min(demonstrations) == FIRST_DEMONSTRATION_SEED
    assert not demonstrations & set(config.held_out_seeds)            # the generalisation study's layouts 0-19
    assert not demonstrations & set(HELD_OUT_SEEDS)                   # the benchmark families' 5000-5009
    assert not demonstrations & set(range(1000, 1000 + 100))          # the cross-layout RL runs' generators
    with pytest.raises(ValueError, match="imitation.first_seed=10 is invalid: its layouts 10..109 share seeds"):
        ImitationConfig(first_seed=10, layouts=100)
    with pytest.raises(ValueError, match="imitation.dagger_rollout='both' is invalid"):
        ImitationConfig(dagger_rollout="both")


@pytest.mark.long(20)
def test_cloning_the_optimum_learns_and_dagger_adds_the_visited_states():
    config = ImitationConfig(layouts=4, bc_steps=150, dagger_rounds=1, dagger_steps=50, held_out=2, batch_size=64)
    log = []
    result = imitate(SMALL, MlpActorConfig(), config, seed=0, log=log.append)
    held_out = layouts_env(SMALL, config.held_out_seeds)
    untrained = make_policy(held_out, MlpActorConfig())
    before, _ = evaluate(untrained, held_out, optima=eval_optima(held_out))
    assert [row["stage"] for row in log] == ["clone", "dagger"]
    assert log[0]["samples"] == 4 * SMALL.num_slots and log[1]["samples"] == 2 * 4 * SMALL.num_slots
    assert log[-1]["optimality"] > before["optimality"] + 0.1
    assert result.costs.gradient_steps == 200 and len(result.costs.kept.values["optimality"]) == 2
    assert result.result("imitation-mlp").held_out.seeds == tuple(config.held_out_seeds)



@pytest.mark.long(30)
def test_validation_layouts_pick_the_stage_kept_and_stay_apart_from_the_others():
    """imitation.validation > 0: the run keeps the stage (cloning or a round) best on its validation layouts, its
    policy that stage's weights (they reproduce its held-out score); validation seeds overlapping the demonstration
    or held-out ones are refused."""
    config = ImitationConfig(layouts=2, bc_steps=20, dagger_rounds=3, dagger_steps=20, held_out=2, batch_size=32,
                             validation=2)
    result = imitate(SMALL, MlpActorConfig(), config, seed=0, log=lambda row: None)
    scores = [row["validation"] for row in result.curve]
    kept = result.costs.kept_stage
    assert kept == scores.index(max(scores))
    assert result.result("imitation-mlp").held_out.values == result.costs.stages[kept].values
    held_out = layouts_env(SMALL, config.held_out_seeds)
    again, _ = evaluate(result.acting, held_out, optima=eval_optima(held_out))
    assert again["optimality"] == pytest.approx(result.curve[kept]["optimality"], rel=1e-6)
    assert result.costs.dp_solves == 4
    with pytest.raises(ValueError, match="imitation.validation_seed=10 is invalid: its layouts 10..14 share seeds"):
        ImitationConfig(validation=5, validation_seed=10)
    with pytest.raises(ValueError, match="imitation.validation_seed=99999 is invalid"):
        ImitationConfig(validation=5, validation_seed=99_999)

def test_a_policy_file_round_trips_and_anything_else_is_refused(tmp_path):
    env = layouts_env(SMALL, [0])
    policy = make_policy(env, MlpActorConfig())
    path = tmp_path / "policy.pt"
    save_policy(path, policy, MlpActorConfig(), SMALL, {"commit": None})
    stored = read_policy(path)
    assert stored["actor"] == MlpActorConfig() and stored["scenario"] == SMALL
    assert all(torch.equal(stored["weights"][k], v) for k, v in policy.state_dict().items())
    data = bytearray(path.read_bytes())
    data[-10] ^= 0xFF
    (tmp_path / "flipped.pt").write_bytes(bytes(data))
    with pytest.raises(PolicyFileError, match="run the imitation again"):
        read_policy(tmp_path / "flipped.pt")
    write_sealed(tmp_path / "checkpoint.pt", b"a training checkpoint's payload", CHECKPOINT_KIND)
    with pytest.raises(PolicyFileError, match="continues with resume=, not init="):
        read_policy(tmp_path / "checkpoint.pt")
    with pytest.raises(PolicyFileError, match="no file there"):
        read_policy(tmp_path / "absent.pt")
    assert dataclasses.asdict(stored["scenario"])["observe_tasks"] is True


@pytest.fixture
def minari_home(tmp_path, monkeypatch):
    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    return tmp_path / "minari"


@pytest.mark.long(15)
def test_the_dataset_loads_in_minari_and_torchrl_and_replays_to_its_rewards(minari_home, tmp_path):
    from torchrl.data.datasets import MinariExperienceReplay

    from rsma_torchrl.envs.action_space import ActionBranches
    from rsma_torchrl.imitation.minari_dataset import episode_actions, read_dataset, write_dataset

    seeds = [FIRST_DEMONSTRATION_SEED, FIRST_DEMONSTRATION_SEED + 1]
    env = layouts_env(SMALL, seeds)
    rollouts = {name: episodes(env, layout_policies(name, SMALL, seeds)) for name in ("dp", "centroid", "random")}
    optima = episode_optima(SMALL, env.terminals).tolist()
    write_dataset("rsma-torchrl/test-optimal-v0", SMALL, rollouts, seeds, optima, {"commit": None})
    dataset, metadata = read_dataset("rsma-torchrl/test-optimal-v0")
    assert dataset.total_episodes == 6 and dataset.total_steps == 6 * SMALL.num_slots
    assert [e["policy"] for e in metadata["episodes"]] == ["dp"] * 2 + ["centroid"] * 2 + ["random"] * 2
    assert metadata["episodes"][0]["return"] == pytest.approx(optima[0], rel=1e-5)
    branches = ActionBranches.from_config(SMALL)
    for episode, meta in zip(dataset.iterate_episodes(), metadata["episodes"]):
        replay = layouts_env(SMALL, [meta["layout_seed"]])
        td = replay.reset()
        rewards = []
        for action in episode_actions(episode, branches):
            td["action"] = action[None]
            td = replay.step(td)
            rewards.append(float(td["next", "reward"]))
            td = td["next"]
        assert rewards == pytest.approx(list(episode.rewards), rel=1e-6, abs=1e-9)
    buffer = MinariExperienceReplay("rsma-torchrl/test-optimal-v0", batch_size=5, load_from_local_minari=True,
                                    download=False, root=str(tmp_path / "torchrl"))
    sample = buffer.sample()
    assert sample["observation"].shape == (5, env.observation_spec["observation"].shape[-1])
    assert set(sample["action"].keys()) == set(branches.names)


def test_a_foreign_or_corrupt_dataset_is_refused(minari_home):
    import gymnasium as gym
    import minari
    from minari.data_collector import EpisodeBuffer

    from rsma_torchrl.imitation.minari_dataset import DatasetError, read_dataset, write_dataset

    space = gym.spaces.Box(0.0, 1.0, shape=(2,))
    buffer = EpisodeBuffer(observations=list(np.zeros((3, 2), dtype=np.float32)),
                           actions=list(np.full((2, 2), 0.5, dtype=np.float32)), rewards=[1.0, 0.0],
                           terminations=[False, False], truncations=[False, True])
    minari.create_dataset_from_buffers("someone/else-v0", [buffer], observation_space=space, action_space=space,
                                       data_format="hdf5")
    with pytest.raises(DatasetError, match="is not an rsma-torchrl demonstrations dataset"):
        read_dataset("someone/else-v0")
    with pytest.raises(DatasetError, match="'rsma-torchrl/absent-v0' cannot be loaded"):
        read_dataset("rsma-torchrl/absent-v0")
    seeds = [FIRST_DEMONSTRATION_SEED]
    rollouts = {"dp": episodes(layouts_env(SMALL, seeds), layout_policies("dp", SMALL, seeds))}
    for name in ("tampered", "damaged"):
        write_dataset(f"rsma-torchrl/{name}-v0", SMALL, rollouts, seeds, [1.0], {"commit": None})
    metadata = next((minari_home / "rsma-torchrl" / "tampered-v0").rglob("metadata.json"))
    record = json.loads(metadata.read_text())
    description = json.loads(record["description"])
    description["episodes"][0]["return"] += 1.0
    metadata.write_text(json.dumps({**record, "description": json.dumps(description)}))
    with pytest.raises(DatasetError, match="episode 0's rewards sum to .*, its metadata says"):
        read_dataset("rsma-torchrl/tampered-v0")
    data = next((minari_home / "rsma-torchrl" / "damaged-v0").rglob("*.hdf5"))
    data.write_bytes(data.read_bytes()[:200])
    with pytest.raises(DatasetError, match="'rsma-torchrl/damaged-v0' is corrupt|cannot be loaded"):
        read_dataset("rsma-torchrl/damaged-v0")


def test_init_starts_every_members_actor_from_the_cloned_weights(tmp_path, recipe_config):
    from rsma_torchrl.trainers.builders import make_agent, make_env

    env = layouts_env(SMALL, [0])
    cloned = make_policy(env, MlpActorConfig())
    save_policy(tmp_path / "policy.pt", cloned, MlpActorConfig(), SMALL, {"commit": None})
    observation = TensorDict({"observation": torch.rand(7, env.observation_spec["observation"].shape[-1])}, [7])
    expected = cloned.module[0](observation.clone())["logits"]
    for loss in ("sac", "ppo"):
        cfg = recipe_config(f"loss={loss}", "actor=mlp", "env.num_slots=8", "env.observe_tasks=true", "population=2",
                            f"init={tmp_path / 'policy.pt'}")
        agent = make_agent(cfg, make_env(cfg, 1, 0, 2), 2)
        batch = TensorDict({"observation": observation["observation"].repeat(2, 1)}, [14])
        logits = agent.eval_policy.module[0](batch)["logits"]
        torch.testing.assert_close(logits, expected.repeat(2, 1), rtol=1e-5, atol=1e-6)
    for bad, match in ((["loss=dqn"], "loss=dqn has none"), ([], "holds a policy of actor config")):
        cfg = recipe_config(*bad, "env.num_slots=8", "env.observe_tasks=true", f"init={tmp_path / 'policy.pt'}")
        with pytest.raises(ValueError, match=match):
            make_agent(cfg, make_env(cfg, 1, 0))


def test_the_compact_expert_acts_as_the_full_table_policy_everywhere():
    from rsma_torchrl.imitation.demonstrations import compact
    from rsma_torchrl.solvers.references import reference_policy

    env = layouts_env(SMALL.replace(layout="fixed"), [7])
    full = reference_policy("dp", RsmaMecEnv(SMALL, batch_size=1, seed=7))
    small = compact(full)
    generator = torch.Generator().manual_seed(0)
    scale = torch.tensor([SMALL.area_x, SMALL.area_y, SMALL.h_max])
    states = TensorDict({"uav_position": torch.rand(500, 3, generator=generator) * scale,
                         "slot": torch.randint(SMALL.num_slots, (500, 1), generator=generator),
                         "gt_position": env.terminals.gt_position.expand(500, -1, -1)}, [500])
    assert torch.equal(small(states.clone())["action"], full(states.clone())["action"])
    assert small.motions.dtype == torch.uint8 and small.model.next_state.dtype == torch.int32
    other = compact(reference_policy("dp", RsmaMecEnv(SMALL, batch_size=1, seed=8)), small.model.next_state)
    assert other.model.next_state is small.model.next_state  # the grid's next states, held once for every layout


def test_actor_delay_holds_the_actor_while_the_critics_learn(recipe_config):
    from rsma_torchrl.trainers.builders import make_agent, make_env

    cfg = recipe_config("actor=mlp", "env.num_slots=8", "optim.actor_delay=2")
    env = make_env(cfg, 1, 0)
    agent = make_agent(cfg, env)
    with torch.no_grad():
        batch = env.rollout(8, agent.collect_policy).reshape(-1)
    actor = agent.loss.actor_network_params.clone()
    critic = agent.loss.qvalue_network_params.clone()
    for update in (1, 2):
        agent.step_optimizers(agent.loss(batch.clone()), update=update)
    assert (agent.loss.actor_network_params == actor).all()
    assert not (agent.loss.qvalue_network_params == critic).all()
    agent.step_optimizers(agent.loss(batch.clone()), update=3)
    assert not (agent.loss.actor_network_params == actor).all()


def test_prior_weight_holds_a_warm_started_actor_near_its_starting_policy(tmp_path, recipe_config):
    """loss.prior_weight=beta adds beta * KL(pi || pi_init) to the SAC actor's loss: zero while the actor is its
    starting policy (init=), positive once it moves, and its gradient points back; refused without init=."""
    from rsma_torchrl.trainers.builders import make_agent, make_env

    env = layouts_env(SMALL, [0])
    save_policy(tmp_path / "policy.pt", make_policy(env, MlpActorConfig()), MlpActorConfig(), SMALL, {"commit": None})
    cfg = recipe_config("loss=sac", "actor=mlp", "env.num_slots=8", "env.observe_tasks=true",
                        f"init={tmp_path / 'policy.pt'}", "loss.prior_weight=10.0")
    loss = make_agent(cfg, make_env(cfg, 1, 0)).loss
    with torch.no_grad():
        batch = env.rollout(8, make_agent(cfg, make_env(cfg, 1, 0)).collect_policy).reshape(-1)

    def actor_loss(weight: float) -> torch.Tensor:
        loss.prior_weight = weight
        return loss.actor_loss(batch.clone())[0].mean()

    torch.testing.assert_close(actor_loss(10.0), actor_loss(0.0))  # KL(pi || pi) = 0
    params = list(loss.actor_network_params.values(True, True))
    with torch.no_grad():
        for value in params:
            value.add_(torch.randn(value.shape, generator=torch.Generator().manual_seed(1)) * 0.05)
    start = make_policy(env, MlpActorConfig())
    start.load_state_dict(read_policy(tmp_path / "policy.pt")["weights"])

    def kl_to_start() -> torch.Tensor:  # KL(pi || pi_init) by hand, pi_init read back from the policy file
        with loss.actor_network_params.to_module(loss.actor_network, preserve_module_state=False):
            now = loss.actor_network.get_dist(batch.clone()).logits
        with torch.no_grad():
            then = start.get_dist(batch.clone()).logits
        return (now.exp() * (now - then)).sum(-1).mean()

    term = actor_loss(10.0) - actor_loss(0.0)
    before = kl_to_start()
    assert float(before.detach()) > 1e-3
    torch.testing.assert_close(term, 10.0 * before, rtol=1e-4, atol=1e-6)
    grads = torch.autograd.grad(term, params)
    norm = sum(float((grad ** 2).sum()) for grad in grads) ** 0.5
    with torch.no_grad():
        for value, grad in zip(params, grads):
            value.sub_(1e-2 * grad / norm)  # a short step down the term's gradient
    assert float(kl_to_start().detach()) < 0.99 * float(before.detach())  # it moves pi back towards pi_init
    with pytest.raises(ValueError, match="loss.prior_weight=1.0 is invalid: must be 0 unless init="):
        make_agent(recipe_config("loss=sac", "actor=mlp", "env.num_slots=8", "loss.prior_weight=1.0"), env)


def demonstrations_recipe(tmp_path, *overrides: str):
    """``python recipes/demonstrations.py`` into a temporary minari directory: its environment and command."""
    import os
    import sys

    from conftest import ROOT

    env = {**os.environ, "MINARI_DATASETS_PATH": str(tmp_path / "minari"), "OMP_NUM_THREADS": "1"}
    return env, [sys.executable, str(ROOT / "recipes" / "demonstrations.py"), f"hydra.run.dir={tmp_path / 'run'}",
                 *overrides]


def test_the_demonstrations_recipe_writes_a_dataset_that_reads_back(tmp_path):
    import subprocess
    import sys

    from conftest import ROOT

    env, cmd = demonstrations_recipe(tmp_path, "layouts=2", "env.num_slots=5", "dataset_id=rsma-torchrl/recipe-test-v0")
    done = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    check = ("from rsma_torchrl.imitation.minari_dataset import read_dataset; "
             "d, m = read_dataset('rsma-torchrl/recipe-test-v0'); print(d.total_episodes, d.total_steps)")
    read = subprocess.run([sys.executable, "-c", check], env=env, capture_output=True, text=True, timeout=300)
    assert read.stdout.split()[-2:] == ["6", "30"], read.stderr[-2000:]
    assert json.loads((tmp_path / "run" / "timing.json").read_text())["episodes"] == 6


@pytest.mark.long(10)
def test_a_scenarios_comparison_puts_the_centroid_beside_its_imitation_runs(tmp_path):
    """write_scenario_comparison (results/demonstrations/k5/): an imitation run's held-out rows beside the centroid
    on the same layouts and optima, the centroid's return that of its own episode there."""
    import yaml

    from rsma_torchrl.experiments.aggregate import read_csv
    from rsma_torchrl.imitation.comparison import write_scenario_comparison

    config = ImitationConfig(layouts=1, bc_steps=10, dagger_rounds=1, dagger_steps=5, held_out=2, batch_size=16)
    result = imitate(SMALL, MlpActorConfig(), config, seed=0, log=lambda row: None)
    run = tmp_path / "imitation-mlp" / "seed_0"
    run.mkdir(parents=True)
    result.result("imitation-mlp").write(run / "eval.json")
    save_policy(run / "policy.pt", result.policy, MlpActorConfig(), SMALL, {})
    (run / "config.yaml").write_text(yaml.safe_dump({"config": {"env": dataclasses.asdict(SMALL)}}))
    paths = write_scenario_comparison(tmp_path, {"imitation-mlp": [run]}, "test")
    rows = read_csv(paths["layouts"])
    assert sorted({row["method"] for row in rows}) == ["centroid", "centroid-exact", "imitation-mlp-bc",
                                                       "imitation-mlp-dagger", "imitation-mlp-dagger-exact"]
    held_out = layouts_env(SMALL, config.held_out_seeds)
    _, rollout = evaluate(layout_policies("centroid", SMALL, config.held_out_seeds), held_out)
    centroid = [row["return"] for row in rows if row["method"] == "centroid"]
    expected = rollout["next", "reward"].sum((-2, -1)).tolist()
    np.testing.assert_allclose(centroid, expected, rtol=1e-6)
    assert paths["summary"].is_file() and paths["comparisons"].is_file()


def test_warm_start_comparisons_pair_by_layout_at_each_budget_both_reached():
    from rsma_torchrl.imitation.comparison import warm_start_comparisons

    rows = [{"method": m, "layout_seed": seed, "budget": budget, "optimality": value}
            for m, budget, values in (("warm", 25, (0.97, 0.99, 0.95)), ("cold", 25, (0.90, 0.98, 0.92)),
                                      ("warm", 100, (0.98, 0.99, 0.96)))
            for seed, value in enumerate(values)]
    rows.append({"method": "cold", "layout_seed": 7, "budget": 100, "optimality": 0.5})  # no warm run of layout 7
    (row,) = warm_start_comparisons(rows, [("warm", "cold")])
    differences = torch.tensor([0.07, 0.01, 0.03], dtype=torch.float64)
    half = 4.302652729911275 * differences.std() / 3 ** 0.5  # t(0.975, 2 degrees of freedom)
    assert (row["budget"], row["layouts"]) == (25, 3)
    assert row["difference"] == pytest.approx(float(differences.mean()))
    assert (row["ci_low"], row["ci_high"]) == pytest.approx((float(differences.mean() - half),
                                                             float(differences.mean() + half)))


@pytest.mark.long(20)
def test_a_familys_dataset_is_one_command_and_a_failed_write_leaves_nothing(tmp_path, monkeypatch):
    """demonstrations.py family=strict_rate: dataset rsma-torchrl/strict_rate-optimal-v0 on the family's scenario,
    its env the family's gym id; the same command again is refused before any solve; a write that fails leaves no
    directory behind."""
    import subprocess
    import sys

    import minari
    from conftest import ROOT

    from rsma_torchrl.imitation import minari_dataset

    env, cmd = demonstrations_recipe(tmp_path, "family=strict_rate", "layouts=1", "policies=[dp]")
    done = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    check = ("from rsma_torchrl.imitation.minari_dataset import read_dataset; "
             "d, m = read_dataset('rsma-torchrl/strict_rate-optimal-v0'); "
             "print(d.spec.env_spec.id, m['scenario']['r_min'], m['family'])")
    read = subprocess.run([sys.executable, "-c", check], env=env, capture_output=True, text=True, timeout=300)
    assert read.stdout.split()[-3:] == ["RsmaMec-strict_rate-v0", "1.0", "strict_rate"], read.stderr[-2000:]
    again = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    assert again.returncode == 2 and "a local dataset of that id exists" in again.stderr
    assert "DP optima" not in again.stderr  # refused before any solve
    refused = subprocess.run([*cmd, "env.num_gts=4", "dataset_id=rsma-torchrl/other-v0"], cwd=ROOT, env=env,
                             capture_output=True, text=True, timeout=600)
    assert refused.returncode == 2 and "family='strict_rate' is invalid with env.* overrides" in refused.stderr

    def half_written(**kwargs):
        minari_dataset.dataset_path(kwargs["dataset_id"]).mkdir(parents=True)
        raise OSError("disk full")

    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
    monkeypatch.setattr(minari, "create_dataset_from_buffers", half_written)
    cfg = SMALL
    rollout = episodes(layouts_env(cfg, [100_000]), layout_policies("centroid", cfg, [100_000]))
    with pytest.raises(OSError, match="disk full"):
        minari_dataset.write_dataset("rsma-torchrl/broken-v0", cfg, {"centroid": rollout}, [100_000], [1.0], {})
    assert not minari_dataset.dataset_path("rsma-torchrl/broken-v0").exists()
