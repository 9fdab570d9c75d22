"""Property test: every scenario inside the documented valid ranges gives finite outputs, in bounds.

Hypothesis draws every ScenarioConfig field from its documented range (extremes included), then plays
full short episodes in B = 64 copies with uniform random actions. A larger fuzz run uses the same test:

    FUZZ_EXAMPLES=2000 python -m pytest tests/test_fuzz.py -q
"""

import os

import torch
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from torchrl.collectors import RandomPolicy

from rsma_torchrl import RsmaMecEnv, ScenarioConfig
from rsma_torchrl.envs.config import FLOAT_RANGES, TASK_RANGE

BATCH = 64
EXAMPLES = int(os.environ.get("FUZZ_EXAMPLES", "50"))
STRUCTURAL = {"area_x", "area_y", "grid_x", "grid_y", "h_min", "h_max", "h_step", "start_x", "start_y", "start_h"}


def in_range(name):
    low, high, low_open = FLOAT_RANGES[name]
    return st.floats(low, high, exclude_min=low_open, allow_nan=False, allow_infinity=False)


@st.composite
def grid_axis(draw):
    """(area, grid, start): a whole number of cells of a spacing in range, the start a grid point."""
    grid = draw(st.floats(0.05, 2000.0))
    cells = draw(st.integers(1, max(1, min(40, int(1e5 // grid)))))
    area = cells * grid
    if area < 1.0:
        grid, area = 1.0 / cells, 1.0
    return area, grid, draw(st.integers(0, cells)) * grid


@st.composite
def scenarios(draw):
    (area_x, grid_x, start_x), (area_y, grid_y, start_y) = draw(grid_axis()), draw(grid_axis())
    h_min = draw(st.floats(1.0, 5000.0))
    levels = draw(st.integers(1, 20))
    h_step = draw(st.floats(0.05, (1e4 - h_min) / levels))
    h_max = h_min + levels * h_step
    start_h = h_min + draw(st.integers(0, levels)) * h_step
    num_sub = draw(st.integers(1, 4))
    weights = draw(st.lists(st.integers(1, 100), min_size=num_sub, max_size=num_sub))
    split = tuple(w / sum(weights) for w in weights)
    split = split[:-1] + (1.0 - sum(split[:-1]),)
    power = draw(st.lists(st.floats(0.01, 1.0), min_size=1, max_size=4, unique=True))
    task = st.floats(*TASK_RANGE)
    cycles, data = sorted([draw(task), draw(task)]), sorted([draw(task), draw(task)])
    num_gts = draw(st.one_of(st.integers(1, 6), st.just(100)))
    access = draw(st.sampled_from(("rsma", "noma", "fdma")))
    messages = num_gts * num_sub if access == "rsma" else num_gts
    decodings = ("priority", "random", "gain") + (("optimal",) if messages <= 5 else ())
    fields = {name: draw(in_range(name)) for name in FLOAT_RANGES if name not in STRUCTURAL}
    layout = draw(st.sampled_from(("fixed", "random", "explicit")))
    explicit = {}
    if layout == "explicit":
        explicit = dict(
            gt_positions=tuple((draw(st.floats(0.0, area_x)), draw(st.floats(0.0, area_y))) for _ in range(num_gts)),
            task_cycles=tuple(draw(task) for _ in range(num_gts)),
            task_data=tuple(draw(task) for _ in range(num_gts)),
        )
    return ScenarioConfig(
        **fields, area_x=area_x, area_y=area_y, grid_x=grid_x, grid_y=grid_y, start_x=start_x, start_y=start_y,
        h_min=h_min, h_max=h_max, h_step=h_step, start_h=start_h, num_gts=num_gts,
        num_slots=draw(st.integers(1, 4)), n_duration=draw(st.integers(1, 100)), num_submessages=num_sub,
        split_ratios=split, power_levels=(0.0, *sorted(power)), task_cycles_range=tuple(cycles),
        task_data_range=tuple(data), access=access, decoding=draw(st.sampled_from(decodings)), layout=layout,
        **explicit,
    )


@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=[HealthCheck.too_slow],
          derandomize=True)
@given(cfg=scenarios(), seed=st.integers(0, 2**31 - 1))
def test_every_valid_scenario_gives_finite_outputs_in_bounds(cfg, seed):
    env = RsmaMecEnv(cfg, batch_size=BATCH, seed=seed)
    torch.manual_seed(seed)
    rollout = env.rollout(cfg.num_slots, RandomPolicy(env.action_spec), break_when_any_done=False)
    for key, value in rollout.items(include_nested=True, leaves_only=True):
        if value.is_floating_point():
            assert torch.isfinite(value).all(), (key, cfg)
    observation = rollout["next", "observation"]
    assert float(observation.min()) >= 0.0 and float(observation.max()) <= 1.0, cfg
    assert bool(rollout["next", "done"][:, -1].all())
    assert (rollout["next", "energy"] > 0).all(), cfg
