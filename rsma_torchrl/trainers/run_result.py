"""What every run leaves as ``eval.json``: one typed result that a training run, an experiment job's reference
policy and an imitation run write, and that every reader parses (files of an earlier format through ``upgrade``).

On disk the result is one flat JSON object, as it always was: ``format``, ``agent``, ``wall_s``, a training run's
counters (``episodes``, ``frames``, ``updates``) and ``population``, the final evaluation's metrics (``return``,
``optimality``, ... and their ``online_`` / ``kept_`` variants), ``held_out`` (per held-out layout) and an
imitation run's ``stages`` and costs.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

RESULT_FORMAT = 1
COUNTERS = ("episodes", "frames", "updates")
IMITATION_COSTS = ("kept_stage", "dp_solves", "dp_solve_s", "gradient_steps", "samples")
STAGE_FIELDS = ("stage", "round", "steps")


@dataclass(frozen=True)
class LayoutValues:
    """Each metric's value on each held-out layout: ``return``, ``eta``, ``optimum``, ``optimality``. ``layouts``
    is the evaluation's layout kind where a run recorded it: for ``fixed`` (and an imitation run's, None) ``seeds``
    holds each layout's env seed, in order; for ``drawn`` it holds the one seed the layouts were drawn with."""

    seeds: tuple[int, ...]
    values: Mapping[str, tuple[float, ...]]
    layouts: str | None = None

    def __post_init__(self) -> None:
        for name, column in self.values.items():
            if self.layouts != "drawn" and len(column) != len(self.seeds):
                raise ValueError(f"held_out.{name} is invalid: {len(column)} values for {len(self.seeds)} layouts")

    def __getitem__(self, metric: str) -> tuple[float, ...]:
        return self.values[metric]

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> LayoutValues:
        values = {k: tuple(v) for k, v in data.items() if k not in ("seeds", "layouts", *STAGE_FIELDS)}
        return cls(tuple(int(s) for s in data["seeds"]), values, data.get("layouts"))

    def to_dict(self) -> dict[str, Any]:
        return {**({"layouts": self.layouts} if self.layouts is not None else {}), "seeds": list(self.seeds),
                **{k: list(v) for k, v in self.values.items()}}


@dataclass(frozen=True)
class ImitationStage:
    """One stage of an imitation run (cloning, then each DAgger round): its gradient steps so far and its held-out
    values per layout."""

    stage: str
    round: int
    steps: int
    values: Mapping[str, tuple[float, ...]]

    def to_dict(self) -> dict[str, Any]:
        return {"stage": self.stage, "round": self.round, "steps": self.steps,
                **{k: list(v) for k, v in self.values.items()}}


@dataclass(frozen=True)
class ImitationCosts:
    """An imitation run's stages, the one it kept (its policy's), and what it cost."""

    stages: tuple[ImitationStage, ...]
    kept_stage: int
    dp_solves: int
    dp_solve_s: float
    gradient_steps: int
    samples: int

    @property
    def kept(self) -> ImitationStage:
        return self.stages[self.kept_stage]


@dataclass(frozen=True)
class RunResult:
    """A run's final result: the agent (or policy) name, the wall time, the final deterministic evaluation's
    ``metrics``, a training run's counters (None for a policy that was only evaluated or an imitation run), its
    population (P > 1 only), the per-layout values of held-out layouts and an imitation run's stages and costs."""

    agent: str
    wall_s: float
    metrics: Mapping[str, float] = field(default_factory=dict)
    episodes: int | None = None
    frames: int | None = None
    updates: int | None = None
    population: int | None = None
    held_out: LayoutValues | None = None
    imitation: ImitationCosts | None = None

    def __getitem__(self, metric: str) -> float:
        """A metric of the final evaluation (``result["optimality"]``)."""
        return self.metrics[metric]

    def __contains__(self, metric: str) -> bool:
        return metric in self.metrics

    def get(self, metric: str, default: Any = None) -> Any:
        return self.metrics.get(metric, default)

    def to_dict(self) -> dict[str, Any]:
        """The eval.json object."""
        out: dict[str, Any] = {"format": RESULT_FORMAT, "agent": self.agent}
        out |= {k: getattr(self, k) for k in COUNTERS if getattr(self, k) is not None}
        out["wall_s"] = self.wall_s
        out |= dict(self.metrics)
        if self.population is not None:
            out["population"] = self.population
        if self.held_out is not None:
            out["held_out"] = self.held_out.to_dict()
        if self.imitation is not None:
            out["stages"] = [stage.to_dict() for stage in self.imitation.stages]
            out |= {k: getattr(self.imitation, k) for k in IMITATION_COSTS}
        return out

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> RunResult:
        """A result from its eval.json object, of this format or an earlier one (``upgrade``)."""
        data = upgrade(data)
        known = {"format", "agent", "wall_s", "population", "held_out", "stages", *COUNTERS, *IMITATION_COSTS}
        metrics = {k: v for k, v in data.items() if k not in known}
        bad = [k for k, v in metrics.items() if not isinstance(v, int | float) or isinstance(v, bool)]
        if bad:
            raise ValueError(f"eval.json fields {bad} are invalid: a metric must be a number")
        imitation = None
        if "stages" in data:
            stages = tuple(ImitationStage(s["stage"], int(s["round"]), int(s["steps"]),
                                          LayoutValues.from_dict({"seeds": data["held_out"]["seeds"], **s}).values)
                           for s in data["stages"])
            imitation = ImitationCosts(stages, *(data[k] for k in IMITATION_COSTS))
        return cls(agent=data["agent"], wall_s=float(data["wall_s"]), metrics=metrics,
                   **{k: data.get(k) for k in (*COUNTERS, "population")},
                   held_out=LayoutValues.from_dict(data["held_out"]) if "held_out" in data else None,
                   imitation=imitation)

    @classmethod
    def read(cls, path: str | Path) -> RunResult:
        """The result a run wrote at ``path`` (its eval.json)."""
        try:
            return cls.from_dict(json.loads(Path(path).read_text()))
        except (KeyError, TypeError, ValueError) as err:
            raise ValueError(f"{path} is not a run result: {err!r}") from err

    def write(self, path: str | Path) -> None:
        """Write the eval.json at ``path`` whole or not at all (a temporary file renamed over it)."""
        path = Path(path)
        text = json.dumps(self.to_dict(), indent=2)
        temporary = path.with_name(f".{path.name}.tmp")
        temporary.write_text(text)
        temporary.replace(path)


def _from_format_0(data: Mapping[str, Any]) -> dict[str, Any]:
    """Format 0 (no ``format`` field) -> 1: an imitation run's ``held_out_seeds`` move into ``held_out`` (as a
    training run's are), whose stage fields it drops (they are the kept stage's, in ``stages``); ``kept_stage``,
    absent from the first imitation runs (which kept the last stage), is the stage ``held_out`` was."""
    data = dict(data)
    if "held_out_seeds" in data:
        held = data["held_out"]
        if "kept_stage" not in data:
            data["kept_stage"] = next(i for i, s in enumerate(data["stages"])
                                      if all(s[k] == held[k] for k in STAGE_FIELDS))
        data["held_out"] = {"seeds": data.pop("held_out_seeds"),
                            **{k: v for k, v in held.items() if k not in STAGE_FIELDS}}
    return {**data, "format": 1}


UPGRADES = {0: _from_format_0}  # format -> the function that upgrades an eval.json of that format by one step


def upgrade(data: Mapping[str, Any]) -> dict[str, Any]:
    """An eval.json object of any format in this one's layout, one step at a time."""
    version = data.get("format", 0)
    if not isinstance(version, int) or not 0 <= version <= RESULT_FORMAT:
        raise ValueError(f"format={version!r} is invalid: this version reads eval.json formats 0 to {RESULT_FORMAT}")
    data = dict(data)
    while data.get("format", 0) < RESULT_FORMAT:
        data = UPGRADES[data.get("format", 0)](data)
    return data

