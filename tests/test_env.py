"""RsmaMecEnv: specs, batching, seeding, episodes, boundaries and action checks."""

import pytest
import torch
from torchrl.envs.utils import check_env_specs

from rsma_torchrl import RsmaMecEnv, ScenarioConfig

EXPLICIT = dict(layout="explicit", gt_positions=((0.0, 0.0), (1000.0, 1000.0), (500.0, 0.0)),
                task_cycles=(1000.0, 2000.0, 1500.0), task_data=(1200.0, 1000.0, 1400.0))


def step_index(env, td, index):
    """Step with index actions [B, branches] encoded as the env's one-hot action."""
    td["action"] = env.action_layout.encode(torch.as_tensor(index).expand(*env.batch_size, -1))
    return env.step(td)


def hover_full_power(env):
    k = env.config.num_gts
    full = env.action_layout.power_fractions.index((0.5, 0.5))
    return [4, 2, 0] + [1] * k + [full] * k


@pytest.mark.parametrize("batch", [1, 64])
@pytest.mark.parametrize("access", ["rsma", "noma", "fdma"])
@pytest.mark.parametrize("decoding", ["priority", "random", "gain", "optimal"])
def test_check_env_specs(batch, access, decoding):
    env = RsmaMecEnv(ScenarioConfig(access=access, decoding=decoding, num_slots=5), batch_size=batch)
    check_env_specs(env)


def test_keys_and_shapes_of_the_contract():
    env = RsmaMecEnv(batch_size=4)
    td = env.rand_step(env.reset())
    k = 3
    assert td["observation"].shape == (4, 3 * k + 5)
    assert td["gt_position"].shape == (4, k, 2)
    assert td["slot"].dtype == torch.int64
    nxt = td["next"]
    for key, shape in [("energy", 1), ("duration", 1), ("rate", k), ("processed", k), ("efficiency", 1),
                       ("reward", 1)]:
        assert nxt[key].shape == (4, shape)
    assert nxt["violation"].dtype == torch.bool and nxt["boundary"].dtype == torch.bool
    assert (nxt["slot"] == 1).all()
    assert torch.allclose(nxt["efficiency"].squeeze(-1), nxt["processed"].sum(-1) / nxt["energy"].squeeze(-1))


def test_batching_is_exact():
    cfg = ScenarioConfig(layout="random", decoding="priority", num_slots=6)
    batched = RsmaMecEnv(cfg, batch_size=8, seed=3)
    td = batched.reset()
    layout = batched.layout
    singles = []
    for i in range(8):
        env = RsmaMecEnv(cfg.replace(layout="fixed"), batch_size=1)
        env.set_layout(type(layout)(*(x[i:i + 1] for x in layout)))
        singles.append((env, env.reset()))
    g = torch.Generator().manual_seed(0)
    for _ in range(6):
        action = torch.stack([batched.action_layout.encode(
            torch.stack([torch.randint(n, (), generator=g) for n in batched.action_layout.nvec]))
            for _ in range(8)])
        td["action"] = action
        out = batched.step(td)["next"]
        for i, (env, std) in enumerate(singles):
            std["action"] = action[i:i + 1]
            sout = env.step(std)["next"]
            for key in ("reward", "energy", "rate", "processed", "observation", "uav_position", "violation"):
                assert torch.equal(out[key][i:i + 1], sout[key]), key
            singles[i] = (env, sout)
        td = out


def test_same_seed_same_trajectory_different_seed_different_layout():
    cfg = ScenarioConfig(layout="random", decoding="random", num_slots=10)

    def run(seed):
        env = RsmaMecEnv(cfg, batch_size=4, seed=seed)
        torch.manual_seed(0)
        return env.rollout(10)

    a, b, c = run(1), run(1), run(2)
    assert torch.equal(a["gt_position"], b["gt_position"])
    assert torch.equal(a["next", "reward"], b["next", "reward"])
    assert not torch.equal(a["gt_position"][:, 0], c["gt_position"][:, 0])


def test_fixed_layout_shared_by_batch_and_episodes_random_redrawn():
    fixed = RsmaMecEnv(ScenarioConfig(num_slots=2), batch_size=3, seed=5)
    first = fixed.reset()["gt_position"]
    assert torch.equal(first[0], first[1])
    assert torch.equal(fixed.reset()["gt_position"], first)
    random = RsmaMecEnv(ScenarioConfig(num_slots=2, layout="random"), batch_size=3, seed=5)
    first = random.reset()["gt_position"]
    assert not torch.equal(first[0], first[1])
    assert not torch.equal(random.reset()["gt_position"], first)


def test_episode_terminates_after_n_slots_and_c2_only_at_the_end():
    cfg = ScenarioConfig(num_gts=1, num_slots=4, f_gt=1.0, layout="explicit", gt_positions=((0.0, 0.0),),
                         task_cycles=(1000.0,), task_data=(1000.0,))
    env = RsmaMecEnv(cfg, batch_size=2)
    td = env.reset()
    local = [4, 2, 0, 0, 0]
    for n in range(1, 5):
        out = step_index(env, td, local)["next"]
        assert bool(out["terminated"].all()) == (n == 4)
        assert bool(out["violation"].all()) == (n == 4)
        td = out
    energy = float(out["energy"][0])
    assert float(out["reward"][0]) == pytest.approx(1.0 / energy - 5.0, rel=1e-5)


def test_c2_satisfied_gives_no_penalty():
    cfg = ScenarioConfig(num_slots=3, **EXPLICIT)
    env = RsmaMecEnv(cfg, batch_size=1)
    td = env.reset()
    action = [4, 2, 4] + [1] * 3 + [env.action_layout.power_fractions.index((0.5, 0.5))] * 3
    for _ in range(3):
        td = step_index(env, td, action)["next"]
    assert not bool(td["violation"].any())
    assert (td["task_progress"] == 1).all()
    assert float(td["reward"]) == pytest.approx(float(td["efficiency"]), rel=1e-6)


def test_off_grid_moves_become_idle_with_boundary_flag():
    env = RsmaMecEnv(ScenarioConfig(num_slots=5), batch_size=1)
    td = env.reset()
    start = td["uav_position"].clone()
    for move, climb in [(1, 2), (3, 2), (4, 0)]:  # S and W leave the area at (0, 0); U leaves h_max
        out = step_index(env, td, [move, climb, 0, 0, 0, 0, 0, 0, 0])["next"]
        assert bool(out["boundary"]) and torch.equal(out["uav_position"], start)
        assert float(out["energy"]) == pytest.approx(168.5, rel=1e-5)
        td = out
    out = step_index(env, td, [0, 1, 0, 0, 0, 0, 0, 0, 0])["next"]
    assert not bool(out["boundary"])
    assert out["uav_position"].tolist() == [[0.0, 10.0, 190.0]]


def test_zero_distance_and_corners_are_finite():
    cfg = ScenarioConfig(num_slots=30, **EXPLICIT)
    for access in ("rsma", "noma", "fdma"):
        env = RsmaMecEnv(cfg.replace(access=access), batch_size=16)
        td = env.rollout(30)
        for key in ("reward", "energy", "rate", "processed", "efficiency", "observation"):
            assert torch.isfinite(td["next", key]).all(), (access, key)
        td = env.reset()
        out = step_index(env, td, [4, 2, 0, 1, 1, 1, 0, 0, 0])["next"]  # offload at zero power
        assert (out["rate"] == 0).all() and (out["processed"] == 0).all() and out["violation"].all()


def test_partial_reset_resets_only_masked_envs():
    env = RsmaMecEnv(ScenarioConfig(num_slots=10, layout="random"), batch_size=4)
    td = env.rollout(3, break_when_any_done=False)[:, -1]["next"]
    before = td["gt_position"].clone()
    mask = torch.tensor([[True], [False], [True], [False]])
    td.set("_reset", mask)
    out = env.reset(td)
    assert out["slot"].squeeze(-1).tolist() == [0, 3, 0, 3]
    assert torch.equal(out["gt_position"][1], before[1]) and not torch.equal(out["gt_position"][0], before[0])


def test_wrong_action_shape_and_non_onehot_are_rejected():
    env = RsmaMecEnv(batch_size=2)
    td = env.reset()
    td["action"] = torch.zeros(2, 10, dtype=torch.bool)
    with pytest.raises(ValueError, match="sum\\(nvec\\)=64"):
        env.step(td)
    action = env.action_spec.rand()
    action[1, :5] = True
    td["action"] = action
    with pytest.raises(ValueError, match="branch 'move' has 5 options set"):
        env.step(td)
    action = env.action_spec.rand()
    action[0, 5:8] = False
    td["action"] = action
    with pytest.raises(ValueError, match="branch 'altitude' has 0"):
        env.step(td)


def test_invalid_batch_size():
    with pytest.raises(ValueError, match="batch_size"):
        RsmaMecEnv(batch_size=0)


def test_large_batch_steps():
    env = RsmaMecEnv(batch_size=16384)
    td = env.rand_step(env.reset())
    assert td["next", "reward"].shape == (16384, 1)
