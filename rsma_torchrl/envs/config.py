"""The scenario: one frozen, validated dataclass holding every parameter of the system model."""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable
from dataclasses import asdict, dataclass
from typing import Any

from rsma_torchrl.checked import Checked

ACCESS_SCHEMES = ("rsma", "noma", "fdma")
DECODING_POLICIES = ("priority", "random", "gain", "optimal")
LAYOUTS = ("fixed", "random", "explicit")
MAX_OPTIMAL_MESSAGES = 8
MAX_GRID_POINTS = 10_001
MAX_ALTITUDE_LEVELS = 1_001

# name -> (low, high, low_open): the documented valid range of every numeric field. Inside these ranges
# every output of the env stays finite in float32 (tests/test_fuzz.py draws scenarios from them).
INT_RANGES: dict[str, tuple[int, int]] = {
    "num_gts": (1, 100),
    "num_slots": (1, 10_000),
    "n_duration": (1, 100),
    "num_submessages": (1, 4),
}
FLOAT_RANGES: dict[str, tuple[float, float, bool]] = {
    "area_x": (1.0, 1e5, False),
    "area_y": (1.0, 1e5, False),
    "grid_x": (0.0, 1e5, True),
    "grid_y": (0.0, 1e5, True),
    "h_min": (1.0, 1e4, False),
    "h_max": (1.0, 1e4, False),
    "h_step": (0.0, 1e4, True),
    "t_max": (0.01, 1e4, False),
    "start_x": (0.0, 1e5, False),
    "start_y": (0.0, 1e5, False),
    "start_h": (1.0, 1e4, False),
    "v_h_max": (0.0, 1e3, True),
    "v_v_max": (0.0, 1e3, True),
    "blade_power": (1e-3, 1e5, False),
    "induced_power": (0.0, 1e5, False),
    "climb_power": (0.0, 1e5, False),
    "tip_speed": (1.0, 1e3, False),
    "induced_velocity": (0.1, 100.0, False),
    "fuselage_drag": (0.0, 10.0, False),
    "rotor_solidity": (0.0, 1.0, False),
    "air_density": (0.0, 10.0, False),
    "rotor_area": (0.0, 100.0, False),
    "carrier_hz": (1e8, 1e11, False),
    "light_speed": (1e8, 1e9, False),
    "los_alpha": (0.01, 100.0, False),
    "los_beta": (1e-3, 10.0, False),
    "zeta_los_db": (0.0, 100.0, False),
    "zeta_nlos_db": (0.0, 100.0, False),
    "bandwidth_hz": (1e3, 1e10, False),
    "noise_psd_dbm_hz": (-200.0, -100.0, False),
    "p_max_mw": (1e-6, 1e5, False),
    "r_min": (0.0, 100.0, False),
    "f_gt": (0.0, 1e9, False),
    "f_uav": (1e-3, 1e9, False),
    "reward_scale": (0.0, 1e6, False),
    "penalty_scale": (0.0, 1e6, False),
    "penalty": (0.0, 1e6, False),
    "rate_unit": (1e-3, 1e9, False),
}
TASK_RANGE = (1e-3, 1e9)
SPLIT_RATIO_MIN = 1e-3
MAX_POWER_LEVELS = 21
# fields that change what the agent observes and nothing of the system: the DP optimum does not depend on them
OBSERVATION_FIELDS = ("observe_tasks", "observe_scenario")

_TUPLE_FIELDS = (
    "split_ratios",
    "power_levels",
    "task_cycles_range",
    "task_data_range",
    "gt_positions",
    "task_cycles",
    "task_data",
)
_STRING_FIELDS = {"access": ACCESS_SCHEMES, "decoding": DECODING_POLICIES, "layout": LAYOUTS}


def _is_multiple(total: float, step: float) -> bool:
    ratio = total / step
    return abs(ratio - round(ratio)) < 1e-6


def _is_number(value: Any) -> bool:
    """A real number (int or float, numpy scalars included), never a bool or a string."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _range_text(low: float, high: float, low_open: bool) -> str:
    return f"{'(' if low_open else '['}{low:g}, {high:g}]"


def _ranges_doc() -> str:
    rows = [f"    {name}: integer in [{lo}, {hi}]" for name, (lo, hi) in INT_RANGES.items()]
    rows += [f"    {name}: number in {_range_text(*r)}" for name, r in FLOAT_RANGES.items()]
    rows += [
        "    grid_x, grid_y: divide area_x, area_y into whole cells, at most "
        f"{MAX_GRID_POINTS} grid points per axis",
        f"    h_max > h_min; h_step divides h_max - h_min into at most {MAX_ALTITUDE_LEVELS} levels",
        "    start_x, start_y: a grid point of the area; start_h: an altitude level",
        f"    split_ratios: num_submessages ratios, each >= {SPLIT_RATIO_MIN:g}, summing to 1",
        f"    power_levels: 2..{MAX_POWER_LEVELS} strictly increasing fractions in [0, 1], the first 0",
        f"    task_cycles_range, task_data_range: (low, high) with {TASK_RANGE[0]:g} <= low <= high <= "
        f"{TASK_RANGE[1]:g}",
        f"    access: one of {ACCESS_SCHEMES}; decoding: one of {DECODING_POLICIES} ('optimal': at most "
        f"{MAX_OPTIMAL_MESSAGES} messages); layout: one of {LAYOUTS}",
        "    gt_positions, task_cycles, task_data: layout='explicit' only; num_gts finite (x, y) points in "
        "the area and num_gts values in the task ranges' bounds",
        "    observe_tasks, observe_scenario: true or false",
    ]
    return "\n".join(rows)


@dataclass(frozen=True)
class ScenarioConfig(Checked):
    """Every parameter of the RSMA UAV-MEC scenario (docs/system_model.md section 1), checked on construction.

    Units: metres, seconds, watts, Hz; data in kbit, CPU work in kcycles, CPU rates in
    kcycles/s; channel rates in bit/s, divided by ``rate_unit`` before the computing model.
    A field outside its valid range (below) raises ValueError naming the field and the range;
    inside them every output of the env is finite in float32.

    Valid ranges:
    """

    num_gts: int = 3
    num_slots: int = 100
    area_x: float = 1000.0
    area_y: float = 1000.0
    grid_x: float = 10.0
    grid_y: float = 10.0
    h_min: float = 100.0
    h_max: float = 200.0
    h_step: float = 10.0
    t_max: float = 5.0
    n_duration: int = 5
    start_x: float = 0.0
    start_y: float = 0.0
    start_h: float = 200.0
    v_h_max: float = 10.0
    v_v_max: float = 10.0
    blade_power: float = 79.9
    induced_power: float = 88.6
    climb_power: float = 11.46
    tip_speed: float = 120.0
    induced_velocity: float = 4.03
    fuselage_drag: float = 0.6
    rotor_solidity: float = 0.05
    air_density: float = 1.225
    rotor_area: float = 0.503
    carrier_hz: float = 2.4e9
    light_speed: float = 3e8
    los_alpha: float = 12.08
    los_beta: float = 0.11
    zeta_los_db: float = 1.6
    zeta_nlos_db: float = 23.0
    bandwidth_hz: float = 1e6
    noise_psd_dbm_hz: float = -174.0
    p_max_mw: float = 5.0
    num_submessages: int = 2
    split_ratios: tuple[float, ...] = (0.5, 0.5)
    power_levels: tuple[float, ...] = (0.0, 0.25, 0.5, 0.75, 1.0)
    r_min: float = 0.2
    f_gt: float = 5.0
    f_uav: float = 300.0
    task_cycles_range: tuple[float, float] = (500.0, 2500.0)
    task_data_range: tuple[float, float] = (1000.0, 1500.0)
    reward_scale: float = 1.0
    penalty_scale: float = 1.0
    penalty: float = 5.0
    rate_unit: float = 1e3
    access: str = "rsma"
    decoding: str = "priority"
    layout: str = "fixed"
    gt_positions: tuple[tuple[float, float], ...] | None = None
    task_cycles: tuple[float, ...] | None = None
    task_data: tuple[float, ...] | None = None
    observe_tasks: bool = False  # observation: also C_k and D_k, scaled by their ranges (cross-layout policies)
    observe_scenario: bool = False  # observation: also B, f_u, f_gt, P_max and r_min, each x / (x + its default)
    #                                 (envs/observation.py: one policy across the benchmark families' scenarios)

    SECTION = "ScenarioConfig"

    def __post_init__(self) -> None:
        self._check_types()
        self._validate()

    def _set(self, name: str, value: Any) -> None:
        object.__setattr__(self, name, value)

    def _numbers(self, name: str, value: Any, allowed: str) -> tuple[float, ...]:
        """``value`` as a tuple of floats, or ValueError naming the field."""
        if isinstance(value, (str, bytes)) or not isinstance(value, Iterable):
            self._fail(name, allowed)
        items = tuple(value)
        self._require(all(_is_number(v) for v in items), name, allowed)
        return tuple(float(v) for v in items)

    def _check_types(self) -> None:
        """Every field has its type (numbers are real numbers, never strings or bools); floats and tuples are
        normalised (ints become floats, lists become tuples), so equal scenarios compare and hash equal."""
        for name in INT_RANGES:
            value = getattr(self, name)
            self._require(isinstance(value, numbers.Integral) and not isinstance(value, bool), name,
                          f"must be an integer in [{INT_RANGES[name][0]}, {INT_RANGES[name][1]}]")
            self._set(name, int(value))
        for name, bounds in FLOAT_RANGES.items():
            value = getattr(self, name)
            self._require(_is_number(value), name, f"must be a number in {_range_text(*bounds)}")
            self._set(name, float(value))
        for name, allowed in _STRING_FIELDS.items():
            self._require(isinstance(getattr(self, name), str), name, f"must be one of {allowed}")
        for name in OBSERVATION_FIELDS:
            self._require(isinstance(getattr(self, name), bool), name, "must be true or false")
        for name in ("split_ratios", "power_levels", "task_cycles_range", "task_data_range"):
            self._set(name, self._numbers(name, getattr(self, name), "must be a sequence of numbers"))
        for name in ("task_cycles", "task_data"):
            if getattr(self, name) is not None:
                self._set(name, self._numbers(name, getattr(self, name), "must be a sequence of numbers or None"))
        if self.gt_positions is not None:
            pairs = self.gt_positions
            self._require(not isinstance(pairs, (str, bytes)) and isinstance(pairs, Iterable), "gt_positions",
                          "must be a sequence of (x, y) pairs or None")
            self._set("gt_positions", tuple(self._numbers("gt_positions", p, "must be a sequence of (x, y) pairs")
                                            for p in pairs))

    def _validate(self) -> None:
        req = self._require
        for name, (low, high) in INT_RANGES.items():
            req(low <= getattr(self, name) <= high, name, f"must be an integer in [{low}, {high}]")
        for name, (low, high, low_open) in FLOAT_RANGES.items():
            value = getattr(self, name)
            inside = math.isfinite(value) and (value > low if low_open else value >= low) and value <= high
            req(inside, name, f"must be a finite number in {_range_text(low, high, low_open)}")
        for axis in ("x", "y"):
            area, grid = getattr(self, f"area_{axis}"), getattr(self, f"grid_{axis}")
            req(round(area / grid) >= 1 and _is_multiple(area, grid), f"grid_{axis}",
                f"must divide area_{axis}={area} into a whole number of cells")
            req(round(area / grid) + 1 <= MAX_GRID_POINTS, f"grid_{axis}",
                f"gives {round(area / grid) + 1} grid points along {axis}; at most {MAX_GRID_POINTS}")
        req(self.h_max > self.h_min, "h_max", f"must be > h_min={self.h_min}")
        span = self.h_max - self.h_min
        req(round(span / self.h_step) >= 1 and _is_multiple(span, self.h_step), "h_step",
            f"must divide h_max - h_min = {self.h_max - self.h_min} into whole levels")
        req(self.n_altitudes <= MAX_ALTITUDE_LEVELS, "h_step",
            f"gives {self.n_altitudes} altitude levels; at most {MAX_ALTITUDE_LEVELS}")
        req(0 <= self.start_x <= self.area_x and _is_multiple(self.start_x, self.grid_x), "start_x",
            f"must be a grid point in [0, area_x={self.area_x}] (a multiple of grid_x)")
        req(0 <= self.start_y <= self.area_y and _is_multiple(self.start_y, self.grid_y), "start_y",
            f"must be a grid point in [0, area_y={self.area_y}] (a multiple of grid_y)")
        req(self.h_min <= self.start_h <= self.h_max
            and _is_multiple(self.start_h - self.h_min, self.h_step),
            "start_h", f"must be an altitude level in [h_min={self.h_min}, h_max={self.h_max}]")
        req(len(self.split_ratios) == self.num_submessages, "split_ratios",
            f"needs one ratio per sub-message (num_submessages={self.num_submessages})")
        req(all(math.isfinite(r) and r >= SPLIT_RATIO_MIN for r in self.split_ratios)
            and abs(sum(self.split_ratios) - 1) < 1e-6,
            "split_ratios", f"must be >= {SPLIT_RATIO_MIN:g} each and sum to 1")
        levels = self.power_levels
        req(2 <= len(levels) <= MAX_POWER_LEVELS and all(0 <= v <= 1 for v in levels)
            and all(a < b for a, b in zip(levels, levels[1:])) and levels[0] == 0,
            "power_levels", f"must be 2..{MAX_POWER_LEVELS} strictly increasing fractions of P_max in [0, 1], "
            "starting at 0")
        low, high = TASK_RANGE
        for name in ("task_cycles_range", "task_data_range"):
            lo_hi = getattr(self, name)
            req(len(lo_hi) == 2 and low <= lo_hi[0] <= lo_hi[1] <= high, name,
                f"must be (low, high) with {low:g} <= low <= high <= {high:g}")
        for name, allowed in _STRING_FIELDS.items():
            req(getattr(self, name) in allowed, name, f"must be one of {allowed}")
        if self.decoding == "optimal":
            req(self.num_messages <= MAX_OPTIMAL_MESSAGES, "decoding",
                f"'optimal' searches all orders and needs at most {MAX_OPTIMAL_MESSAGES} messages; "
                f"this scenario has {self.num_messages} (num_gts * num_submessages)")
        self._validate_layout()

    def _validate_layout(self) -> None:
        explicit = ("gt_positions", "task_cycles", "task_data")
        if self.layout != "explicit":
            for name in explicit:
                self._require(getattr(self, name) is None, name, "is only used with layout='explicit'")
            return
        k = self.num_gts
        pos = self.gt_positions
        self._require(pos is not None and len(pos) == k and all(len(p) == 2 for p in pos),
                      "gt_positions", f"layout='explicit' needs num_gts={k} (x, y) pairs")
        self._require(all(0 <= x <= self.area_x and 0 <= y <= self.area_y for x, y in pos),
                      "gt_positions", f"every GT must lie in [0, {self.area_x}] x [0, {self.area_y}] m")
        low, high = TASK_RANGE
        for name in ("task_cycles", "task_data"):
            value = getattr(self, name)
            self._require(value is not None and len(value) == k and all(low <= v <= high for v in value),
                          name, f"layout='explicit' needs num_gts={k} values in [{low:g}, {high:g}]")

    @property
    def random_layouts(self) -> bool:
        """Whether every episode draws a new layout (``layout='random'``), rather than one layout per env copy."""
        return self.layout == "random"

    @property
    def num_messages(self) -> int:
        """Messages the UAV decodes per slot: K*I sub-messages for rsma, K messages otherwise."""
        return self.num_gts * self.num_submessages if self.access == "rsma" else self.num_gts

    @property
    def n_cells(self) -> tuple[int, int]:
        """Grid points along x and y (both area edges included)."""
        return round(self.area_x / self.grid_x) + 1, round(self.area_y / self.grid_y) + 1

    @property
    def n_altitudes(self) -> int:
        return round((self.h_max - self.h_min) / self.h_step) + 1

    @property
    def duration_step(self) -> float:
        """dt = t_max / n_duration; duration level l (1-based) lasts l * dt seconds."""
        return self.t_max / self.n_duration

    @property
    def noise_power_w(self) -> float:
        """B * N0 in watts."""
        return self.bandwidth_hz * 10 ** (self.noise_psd_dbm_hz / 10) * 1e-3

    @property
    def p_max_w(self) -> float:
        return self.p_max_mw * 1e-3

    def replace(self, **changes: Any) -> ScenarioConfig:
        """A copy with some fields changed (validated again)."""
        return ScenarioConfig(**{**asdict(self), **changes})


ScenarioConfig.__doc__ = f"{ScenarioConfig.__doc__}{_ranges_doc()}\n"
