"""Every invalid scenario is refused with a ValueError naming the field."""

import pytest

from rsma_torchrl import ScenarioConfig


def test_defaults_match_spec():
    cfg = ScenarioConfig()
    assert (cfg.num_gts, cfg.num_slots, cfg.n_cells, cfg.n_altitudes) == (3, 100, (101, 101), 11)
    assert cfg.duration_step == 1.0
    assert cfg.noise_power_w == pytest.approx(1e6 * 10 ** (-17.4) * 1e-3)
    assert cfg.p_max_w == pytest.approx(5e-3)


@pytest.mark.parametrize(
    "changes, field",
    [
        ({"num_gts": 0}, "num_gts"),
        ({"num_slots": 0}, "num_slots"),
        ({"h_min": 200.0, "h_max": 200.0}, "h_max"),
        ({"h_min": 250.0}, "h_max"),
        ({"grid_x": 30.0}, "grid_x"),
        ({"grid_y": 7.0}, "grid_y"),
        ({"h_step": 30.0}, "h_step"),
        ({"p_max_mw": -1.0}, "p_max_mw"),
        ({"bandwidth_hz": 0.0}, "bandwidth_hz"),
        ({"f_uav": -5.0}, "f_uav"),
        ({"access": "cdma"}, "access"),
        ({"decoding": "best"}, "decoding"),
        ({"layout": "grid"}, "layout"),
        ({"num_gts": 5, "decoding": "optimal"}, "decoding"),
        ({"split_ratios": (0.5,)}, "split_ratios"),
        ({"split_ratios": (0.7, 0.7)}, "split_ratios"),
        ({"power_levels": (0.5, 1.0)}, "power_levels"),
        ({"power_levels": (0.0, 1.5)}, "power_levels"),
        ({"task_cycles_range": (2500.0, 500.0)}, "task_cycles_range"),
        ({"task_data_range": (-1.0, 10.0)}, "task_data_range"),
        ({"start_x": 5.0}, "start_x"),
        ({"start_y": 2000.0}, "start_y"),
        ({"start_h": 90.0}, "start_h"),
        ({"r_min": -0.1}, "r_min"),
        ({"penalty": -1.0}, "penalty"),
        ({"n_duration": 0}, "n_duration"),
        ({"gt_positions": ((1.0, 1.0),) * 3}, "gt_positions"),
        ({"layout": "explicit"}, "gt_positions"),
        ({"layout": "explicit", "gt_positions": ((0, 0), (1, 1), (2000, 2)), "task_cycles": (1, 1, 1),
          "task_data": (1, 1, 1)}, "gt_positions"),
        ({"layout": "explicit", "gt_positions": ((0, 0), (1, 1), (2, 2)), "task_cycles": (1, 1),
          "task_data": (1, 1, 1)}, "task_cycles"),
    ],
)
def test_invalid_values_name_the_field(changes, field):
    with pytest.raises(ValueError, match=rf"ScenarioConfig\.{field}="):
        ScenarioConfig(**changes)


def test_optimal_allowed_up_to_eight_messages():
    assert ScenarioConfig(num_gts=4, decoding="optimal").num_messages == 8
    assert ScenarioConfig(num_gts=5, access="noma", decoding="optimal").num_messages == 5


def test_unknown_key_is_rejected_by_name():
    with pytest.raises(ValueError, match="num_users"):
        ScenarioConfig.from_dict({"num_users": 3})


def test_lists_become_tuples_and_config_is_frozen():
    cfg = ScenarioConfig(split_ratios=[0.2, 0.8])
    assert cfg.split_ratios == (0.2, 0.8)
    with pytest.raises(AttributeError):
        cfg.num_gts = 4
