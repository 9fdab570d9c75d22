"""The one validation helper of every typed config (the scenario, the agent's, the run's, the imitation's): field
checks whose errors read ``<section>.<field>=<value> is invalid: <allowed>``, and a build from a plain mapping that
refuses unknown keys by name."""

from __future__ import annotations

import math
from dataclasses import fields
from typing import Any

MAX_SEED = 2**63 - 1  # the largest seed of every config (torch's manual_seed takes a signed 64-bit integer)


def fail(field: str, value: Any, allowed: str) -> None:
    """Raise the ValueError of a bad value: the field's dotted name, the value and what is allowed."""
    raise ValueError(f"{field}={value!r} is invalid: {allowed}")


class Checked:
    """Field checks for a config dataclass; ``SECTION`` prefixes the field names in its errors."""

    SECTION = ""

    def _fail(self, name: str, allowed: str) -> None:
        fail(f"{self.SECTION}.{name}" if self.SECTION else name, getattr(self, name), allowed)

    def _require(self, ok: bool, name: str, allowed: str) -> None:
        if not ok:
            self._fail(name, allowed)

    def _integer(self, name: str, low: int, high: int | None = None) -> None:
        value = getattr(self, name)
        if not (isinstance(value, int) and not isinstance(value, bool) and value >= low
                and (high is None or value <= high)):
            self._fail(name, f"must be an integer >= {low}" + ("" if high is None else f" and <= {high}"))

    def _number(self, name: str, low: float, high: float = math.inf, low_open: bool = False) -> None:
        value = getattr(self, name)
        ok = (isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
              and (value > low if low_open else value >= low) and value <= high)
        if not ok:
            self._fail(name, f"must be a finite number in {'(' if low_open else '['}{low:g}, {high:g}]")

    def _optional_number(self, name: str, low: float, high: float) -> None:
        if getattr(self, name) is not None:
            self._number(name, low, high, low_open=True)

    def _boolean(self, name: str) -> None:
        if not isinstance(getattr(self, name), bool):
            self._fail(name, "must be true or false")

    def _choice(self, name: str, allowed: tuple[str, ...]) -> None:
        if getattr(self, name) not in allowed:
            self._fail(name, f"must be one of {allowed}")

    def _optional_string(self, name: str) -> None:
        if getattr(self, name) is not None and not isinstance(getattr(self, name), str):
            self._fail(name, "must be null or a string")

    @classmethod
    def from_dict(cls, values: dict[str, Any]):
        """Build from a plain mapping (a Hydra node, a recorded config), refusing unknown keys by name."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            prefix = f"{cls.SECTION}." if cls.SECTION else ""
            choice = f" ({cls.SECTION}={values['name']})" if "name" in values else ""
            raise ValueError(f"{prefix}{unknown[0]}={values[unknown[0]]!r} is invalid: must be absent, "
                             f"{cls.__name__}{choice} has no such field; its fields: {sorted(known)}")
        return cls(**values)
