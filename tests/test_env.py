"""RsmaMecEnv: specs, batching, seeding, episodes, boundaries and action checks."""

import pytest
import torch
from torchrl.data import MultiCategorical, MultiOneHot
from torchrl.envs.utils import check_env_specs

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.envs import action_space
from rsma_torchrl.envs.action_space import ActionBranches

EXPLICIT = dict(layout="explicit", gt_positions=((0.0, 0.0), (1000.0, 1000.0), (500.0, 0.0)),
                task_cycles=(1000.0, 2000.0, 1500.0), task_data=(1200.0, 1000.0, 1400.0))


def step_index(env, td, index):
    """Step with index actions [B, branches] encoded as the env's one-hot action."""
    td["action"] = env.action_branches.encode(torch.as_tensor(index).expand(*env.batch_size, -1))
    return env.step(td)


def hover_full_power(env):
    k = env.config.num_gts
    full = env.action_branches.power_fractions.index((0.5, 0.5))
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


def test_batching_agrees_with_single_envs_to_float_tolerance():
    """An env stepped inside a batch of 8 and alone agree to rtol 1e-5: vectorised and scalar kernels (sigmoid,
    atan2, pow) round differently in the last bit (about 2e-6 relative after the rate formula on AVX2), so the
    comparison is never bitwise; the discrete outcomes (flags, positions) agree exactly."""
    cfg = ScenarioConfig(layout="random", decoding="priority", num_slots=6)
    batched = RsmaMecEnv(cfg, batch_size=8, seed=3)
    td = batched.reset()
    terminals = batched.terminals
    singles = []
    for i in range(8):
        env = RsmaMecEnv(cfg.replace(layout="fixed"), batch_size=1)
        env.set_terminals(type(terminals)(*(x[i:i + 1] for x in terminals)))
        singles.append((env, env.reset()))
    g = torch.Generator().manual_seed(0)
    for _ in range(6):
        action = torch.stack([batched.action_branches.encode(
            torch.stack([torch.randint(n, (), generator=g) for n in batched.action_branches.nvec]))
            for _ in range(8)])
        td["action"] = action
        out = batched.step(td)["next"]
        for i, (env, std) in enumerate(singles):
            std["action"] = action[i:i + 1]
            sout = env.step(std)["next"]
            for key in ("reward", "energy", "rate", "processed", "observation"):
                torch.testing.assert_close(out[key][i:i + 1], sout[key], rtol=1e-5, atol=1e-6, msg=key)
            for key in ("uav_position", "violation", "boundary", "slot", "done"):
                assert torch.equal(out[key][i:i + 1], sout[key]), key
            singles[i] = (env, sout)
        td = out


def test_same_seed_same_batch_size_is_bitwise():
    cfg = ScenarioConfig(num_slots=6, decoding="random")

    def run():
        env = RsmaMecEnv(cfg, batch_size=40, seed=7)
        torch.manual_seed(1)
        return env.rollout(6)

    a, b = run(), run()
    for key in ("reward", "energy", "rate", "observation"):
        assert torch.equal(a["next", key], b["next", key]), key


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
    action = [4, 2, 4] + [1] * 3 + [env.action_branches.power_fractions.index((0.5, 0.5))] * 3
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


def _float_action(env, column, value, clear=None):
    action = env.action_branches.encode(torch.zeros(2, env.action_branches.num_branches, dtype=torch.long)).float()
    if clear is not None:
        action[0, clear] = 0.0
    action[0, column] = value
    return action


@pytest.mark.parametrize(
    "column, value, clear, branch",
    [
        (0, 0.5, None, "move"),            # [0.5, 0.5, 0, 0, 0] used to decode as move 0
        (1, 0.5, 0, "move"),
        (4, 0.5, 0, "move"),               # [0, 0, 0, .5, .5] used to decode as move 4
        (5, float("nan"), None, "altitude"),
        (8, float("inf"), None, "duration"),
        (13, 0.999999, None, "offload_0"),
        (0, -1.0, None, "move"),
    ],
)
def test_non_binary_actions_are_refused(column, value, clear, branch):
    env = RsmaMecEnv(batch_size=2)
    td = env.reset()
    action = _float_action(env, column, value, clear)
    if clear == 0:
        action[0, 3 if column == 4 else 2] = 0.5
    td["action"] = action
    with pytest.raises(ValueError, match=f"exactly 0 or 1.*branch '{branch}'"):
        env.step(td)


def test_float_and_int_one_hots_are_accepted():
    env = RsmaMecEnv(batch_size=2)
    action = env.action_spec.rand()
    for dtype in (torch.float32, torch.int64, torch.uint8):
        td = env.reset()
        td["action"] = action.to(dtype)
        assert env.step(td)["next", "slot"].tolist() == [[1], [1]]


def test_stepping_a_finished_episode_is_refused():
    env = RsmaMecEnv(ScenarioConfig(num_slots=2), batch_size=3)
    td = env.rollout(2)[:, -1]["next"]
    td["action"] = env.action_spec.rand()
    with pytest.raises(ValueError, match="finished its episode of num_slots=2.*reset"):
        env.step(td)
    td = env.reset()
    td["action"] = env.action_spec.rand()
    assert (env.step(td)["next", "observation"] <= 1).all()


def test_observation_stays_in_bounds_under_rounding():
    """t_max = 0.1 with 3 levels: 3 * (0.1 / 3) / 0.1 = 1.0000001 in float32, clamped to the spec's [0, 1]."""
    env = RsmaMecEnv(ScenarioConfig(t_max=0.1, n_duration=3, num_slots=4), batch_size=16)
    td = env.reset()
    longest = [4, 2, 2] + [0] * 6
    for _ in range(3):
        td = step_index(env, td, longest)["next"]
        assert float(td["observation"].max()) <= 1.0 and float(td["observation"].min()) >= 0.0
    check_env_specs(env)


def test_decoding_scales_linearly_with_num_gts():
    """100 GTs: a handful of reshapes per step (the runs of equal branches), not the K^2 decoder matrix."""
    env = RsmaMecEnv(ScenarioConfig(num_gts=100, num_slots=3), batch_size=32)
    assert len(env.action_branches.branch_groups) == 5
    td = env.rollout(3)
    assert torch.isfinite(td["next", "reward"]).all()
    index = torch.stack([torch.randint(n, (32,)) for n in env.action_branches.nvec], dim=-1)
    assert torch.equal(env.action_branches.decode(env.action_branches.encode(index)), index)


def test_invalid_batch_size():
    with pytest.raises(ValueError, match="batch_size"):
        RsmaMecEnv(batch_size=0)


def test_large_batch_steps():
    env = RsmaMecEnv(batch_size=16384)
    td = env.rand_step(env.reset())
    assert td["next", "reward"].shape == (16384, 1)


@pytest.mark.parametrize("num_gts", [1, 3, 6])
def test_the_matrix_decoder_and_the_decoder_by_runs_give_the_same_indices_and_refusals(monkeypatch, num_gts):
    """Decoding by one matrix product (few GTs) and by runs of equal branches (many) agree on valid actions of
    either dtype, and both refuse a branch with no option or two options set, naming it."""
    branches = ActionBranches.from_config(ScenarioConfig(num_gts=num_gts))
    assert branches.onehot_size * branches.num_branches <= action_space.DECODER_MATRIX_LIMIT
    index = torch.stack([torch.randint(n, (64, 3)) for n in branches.nvec], dim=-1)
    onehot = branches.encode(index)
    bad = onehot.clone()
    bad[5, 1, branches.onehot_size - 1] = ~bad[5, 1, branches.onehot_size - 1]  # the last power branch
    results = []
    for limit in (action_space.DECODER_MATRIX_LIMIT, 0):
        monkeypatch.setattr(action_space, "DECODER_MATRIX_LIMIT", limit)
        results.append([branches.decode(onehot), branches.decode(onehot.float())])
        with pytest.raises(ValueError, match=f"branch 'power_{num_gts - 1}' has [02] options set at batch index "
                                             r"\(5, 1\)"):
            branches.decode(bad)
    for got in (*results[0], *results[1]):
        assert got.dtype == torch.int64 and torch.equal(got, index)


def test_encode_and_decode_agree_with_torchrls_multi_specs():
    """ActionBranches.decode = MultiOneHot.to_categorical and encode = MultiCategorical.to_one_hot on valid
    actions; only decode also refuses what to_categorical would silently argmax."""
    branches = ActionBranches.from_config(ScenarioConfig(num_gts=4))
    onehot = MultiOneHot(list(branches.nvec)).rand((64,))
    index = branches.decode(onehot)
    assert torch.equal(MultiOneHot(list(branches.nvec)).to_categorical(onehot), index)
    assert torch.equal(MultiCategorical(list(branches.nvec)).to_one_hot(index), branches.encode(index))
    half = onehot[:1].float()
    half[0, :2] = 0.5
    with pytest.raises(ValueError, match="exactly 0 or 1"):
        branches.decode(half)
