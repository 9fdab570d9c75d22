"""Every invalid scenario is refused with a ValueError naming the field."""

import math
from dataclasses import fields

import numpy as np
import pytest

from rsma_torchrl import ScenarioConfig
from rsma_torchrl.envs.config import FLOAT_RANGES, INT_RANGES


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


NAN, INF = math.nan, math.inf


@pytest.mark.parametrize(
    "changes, field",
    [
        ({"zeta_los_db": NAN}, "zeta_los_db"),
        ({"zeta_nlos_db": NAN}, "zeta_nlos_db"),
        ({"zeta_nlos_db": "23"}, "zeta_nlos_db"),
        ({"zeta_los_db": -5.0}, "zeta_los_db"),
        ({"task_data_range": (1.0, INF)}, "task_data_range"),
        ({"task_cycles_range": (NAN, 10.0)}, "task_cycles_range"),
        ({"task_data_range": "1000,1500"}, "task_data_range"),
        ({"task_data_range": (0.0, 10.0)}, "task_data_range"),
        ({"layout": "explicit", "gt_positions": ((0, 0),) * 3, "task_cycles": (1, 1, 1),
          "task_data": (INF, 1, 1)}, "task_data"),
        ({"layout": "explicit", "gt_positions": ((0, NAN), (1, 1), (2, 2)), "task_cycles": (1, 1, 1),
          "task_data": (1, 1, 1)}, "gt_positions"),
        ({"layout": "explicit", "gt_positions": ((0, 0, 0), (1, 1), (2, 2)), "task_cycles": (1, 1, 1),
          "task_data": (1, 1, 1)}, "gt_positions"),
        ({"h_max": INF}, "h_max"),
        ({"area_x": INF}, "area_x"),
        ({"num_gts": None}, "num_gts"),
        ({"num_gts": "3"}, "num_gts"),
        ({"num_gts": 3.0}, "num_gts"),
        ({"num_gts": True}, "num_gts"),
        ({"num_gts": 1000}, "num_gts"),
        ({"num_gts": 10_000}, "num_gts"),
        ({"num_slots": 10**6}, "num_slots"),
        ({"num_submessages": 9, "split_ratios": (1 / 9,) * 9}, "num_submessages"),
        ({"p_max_mw": None}, "p_max_mw"),
        ({"p_max_mw": "5"}, "p_max_mw"),
        ({"p_max_mw": True}, "p_max_mw"),
        ({"p_max_mw": NAN}, "p_max_mw"),
        ({"noise_psd_dbm_hz": -INF}, "noise_psd_dbm_hz"),
        ({"noise_psd_dbm_hz": 30.0}, "noise_psd_dbm_hz"),
        ({"r_min": 2000.0}, "r_min"),
        ({"t_max": 1e-9}, "t_max"),
        ({"blade_power": 0.0}, "blade_power"),
        ({"carrier_hz": 0.0}, "carrier_hz"),
        ({"access": 1}, "access"),
        ({"access": None}, "access"),
        ({"split_ratios": None}, "split_ratios"),
        ({"split_ratios": ("a", "b")}, "split_ratios"),
        ({"split_ratios": (1.0, 0.0)}, "split_ratios"),
        ({"power_levels": 0.5}, "power_levels"),
        ({"power_levels": tuple(i / 30 for i in range(31))}, "power_levels"),
        ({"grid_x": 1e-3}, "grid_x"),
        ({"h_step": 0.01}, "h_step"),
        ({"grid_x": 2000.0}, "grid_x"),
    ],
)
def test_values_that_break_the_model_name_the_field(changes, field):
    with pytest.raises(ValueError, match=rf"ScenarioConfig\.{field}="):
        ScenarioConfig(**changes)


def test_every_numeric_field_has_a_documented_range():
    numeric = {f.name for f in fields(ScenarioConfig) if f.type in ("int", "float")}
    assert numeric == set(INT_RANGES) | set(FLOAT_RANGES)
    for name in numeric:
        assert f"    {name}: " in ScenarioConfig.__doc__, name
    defaults = ScenarioConfig()
    for name, (low, high) in INT_RANGES.items():
        assert low <= getattr(defaults, name) <= high


def test_numbers_are_normalised():
    """ints and numpy scalars become floats, lists become tuples: equal scenarios are equal and hash equal."""
    a = ScenarioConfig(p_max_mw=5, area_x=np.float32(1000.0), num_gts=np.int64(3), split_ratios=[0.5, 0.5])
    assert a == ScenarioConfig() and hash(a) == hash(ScenarioConfig())
    assert type(a.p_max_mw) is float and type(a.num_gts) is int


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
