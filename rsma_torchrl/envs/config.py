"""The scenario: one frozen, validated dataclass holding every parameter of SPEC section 1."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields
from typing import Any

ACCESS_SCHEMES = ("rsma", "noma", "fdma")
DECODING_POLICIES = ("priority", "random", "gain", "optimal")
LAYOUTS = ("fixed", "random", "explicit")
MAX_OPTIMAL_MESSAGES = 8

_TUPLE_FIELDS = (
    "split_ratios",
    "power_levels",
    "task_cycles_range",
    "task_data_range",
    "gt_positions",
    "task_cycles",
    "task_data",
)


def _is_multiple(total: float, step: float) -> bool:
    ratio = total / step
    return abs(ratio - round(ratio)) < 1e-6


@dataclass(frozen=True)
class ScenarioConfig:
    """Every parameter of the RSMA UAV-MEC scenario (SPEC section 1), checked on construction.

    Units: metres, seconds, watts, Hz; data in kbit, CPU work in kcycles, CPU rates in
    kcycles/s; channel rates in bit/s, divided by ``rate_unit`` before the computing model.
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

    def __post_init__(self) -> None:
        for name in _TUPLE_FIELDS:
            value = getattr(self, name)
            if value is not None and not isinstance(value, tuple):
                if name == "gt_positions":
                    value = tuple(tuple(float(c) for c in p) for p in value)
                else:
                    value = tuple(float(v) for v in value)
                object.__setattr__(self, name, value)
        self._validate()

    def _fail(self, name: str, allowed: str) -> None:
        raise ValueError(f"ScenarioConfig.{name}={getattr(self, name)!r} is invalid: {allowed}")

    def _require(self, ok: bool, name: str, allowed: str) -> None:
        if not ok:
            self._fail(name, allowed)

    def _validate(self) -> None:
        req = self._require
        for name in ("num_gts", "num_slots", "n_duration", "num_submessages"):
            value = getattr(self, name)
            req(isinstance(value, int) and not isinstance(value, bool) and value >= 1,
                name, "must be an integer >= 1")
        for name in ("area_x", "area_y", "grid_x", "grid_y", "h_min", "h_step", "t_max",
                     "v_h_max", "v_v_max", "tip_speed", "induced_velocity", "carrier_hz",
                     "light_speed", "los_alpha", "los_beta", "bandwidth_hz", "p_max_mw",
                     "f_uav", "rate_unit"):
            value = getattr(self, name)
            req(math.isfinite(value) and value > 0, name, "must be a finite number > 0")
        for name in ("blade_power", "induced_power", "climb_power", "fuselage_drag",
                     "rotor_solidity", "air_density", "rotor_area", "r_min", "f_gt",
                     "reward_scale", "penalty_scale", "penalty"):
            value = getattr(self, name)
            req(math.isfinite(value) and value >= 0, name, "must be a finite number >= 0")
        req(self.blade_power + self.induced_power > 0, "induced_power",
            "blade_power + induced_power (the hover power) must be > 0")
        req(math.isfinite(self.noise_psd_dbm_hz), "noise_psd_dbm_hz", "must be finite (dBm/Hz)")
        req(_is_multiple(self.area_x, self.grid_x), "grid_x",
            f"must divide area_x={self.area_x} into a whole number of cells")
        req(_is_multiple(self.area_y, self.grid_y), "grid_y",
            f"must divide area_y={self.area_y} into a whole number of cells")
        req(self.h_max > self.h_min, "h_max", f"must be > h_min={self.h_min}")
        req(_is_multiple(self.h_max - self.h_min, self.h_step), "h_step",
            f"must divide h_max - h_min = {self.h_max - self.h_min} into whole levels")
        req(0 <= self.start_x <= self.area_x and _is_multiple(self.start_x, self.grid_x), "start_x",
            f"must be a grid point in [0, area_x={self.area_x}] (a multiple of grid_x)")
        req(0 <= self.start_y <= self.area_y and _is_multiple(self.start_y, self.grid_y), "start_y",
            f"must be a grid point in [0, area_y={self.area_y}] (a multiple of grid_y)")
        req(self.h_min <= self.start_h <= self.h_max
            and _is_multiple(self.start_h - self.h_min, self.h_step),
            "start_h", f"must be an altitude level in [h_min={self.h_min}, h_max={self.h_max}]")
        req(len(self.split_ratios) == self.num_submessages, "split_ratios",
            f"needs one ratio per sub-message (num_submessages={self.num_submessages})")
        req(all(r > 0 for r in self.split_ratios) and abs(sum(self.split_ratios) - 1) < 1e-6,
            "split_ratios", "must be > 0 each and sum to 1")
        levels = self.power_levels
        req(len(levels) >= 2 and all(0 <= v <= 1 for v in levels)
            and all(a < b for a, b in zip(levels, levels[1:])) and levels[0] == 0,
            "power_levels", "must be >= 2 strictly increasing fractions of P_max in [0, 1], starting at 0")
        for name in ("task_cycles_range", "task_data_range"):
            lo_hi = getattr(self, name)
            req(len(lo_hi) == 2 and 0 < lo_hi[0] <= lo_hi[1], name, "must be (low, high) with 0 < low <= high")
        req(self.access in ACCESS_SCHEMES, "access", f"must be one of {ACCESS_SCHEMES}")
        req(self.decoding in DECODING_POLICIES, "decoding", f"must be one of {DECODING_POLICIES}")
        req(self.layout in LAYOUTS, "layout", f"must be one of {LAYOUTS}")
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
        for name in ("task_cycles", "task_data"):
            value = getattr(self, name)
            self._require(value is not None and len(value) == k and all(v > 0 for v in value),
                          name, f"layout='explicit' needs num_gts={k} values > 0")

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

    @classmethod
    def from_dict(cls, values: dict[str, Any]) -> ScenarioConfig:
        """Build from a plain mapping (e.g. a Hydra node), rejecting unknown keys by name."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValueError(f"ScenarioConfig has no field(s) {unknown}; known fields: {sorted(known)}")
        return cls(**values)
