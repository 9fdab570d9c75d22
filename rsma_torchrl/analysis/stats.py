"""Means over seeds with Student-t 95 % confidence intervals, per group and paired by seed."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

from scipy import stats

LEVEL = 0.95


def mean_ci(values: Sequence[float], level: float = LEVEL) -> dict[str, float]:
    """Mean, sample std, n and the t interval mean +- t_{(1+level)/2, n-1} s / sqrt(n).

    With one value the spread is unknown: std and the bounds are NaN (written as empty cells).
    """
    values = [float(v) for v in values]
    n = len(values)
    if n == 0:
        raise ValueError("mean_ci needs at least one value")
    mean = sum(values) / n
    if n == 1:
        return {"mean": mean, "std": math.nan, "n": 1, "ci_low": math.nan, "ci_high": math.nan}
    std = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1))
    half = stats.t.ppf((1 + level) / 2, n - 1) * std / math.sqrt(n)
    return {"mean": mean, "std": std, "n": n, "ci_low": mean - half, "ci_high": mean + half}


def group_rows(rows: Iterable[dict], by: Sequence[str]) -> dict[tuple, list[dict]]:
    """The rows per distinct value of the ``by`` columns, in first-seen order."""
    groups: dict[tuple, list[dict]] = {}
    for row in rows:
        groups.setdefault(tuple(row[key] for key in by), []).append(row)
    return groups


def summarize(rows: Iterable[dict], by: Sequence[str], metric: str) -> list[dict]:
    """One row per distinct value of the ``by`` columns (in first-seen order) with mean_ci of ``metric``."""
    return [dict(zip(by, key)) | {"metric": metric} | mean_ci([r[metric] for r in group])
            for key, group in group_rows(rows, by).items()]


def paired_difference(rows: Iterable[dict], metric: str, select_a: dict, select_b: dict,
                      relative: bool = False, pair_on: Sequence[str] = ("seed",)) -> dict[str, float]:
    """mean_ci of a - b (or (a - b) / b with ``relative``) over the pairs of runs matching ``select_a`` and
    ``select_b`` with equal ``pair_on`` columns (the same seed: the same layout); unpaired runs are left out."""
    rows = list(rows)

    def keyed(select: dict) -> dict[tuple, float]:
        return {tuple(row[k] for k in pair_on): row[metric] for row in rows
                if all(row[k] == v for k, v in select.items())}

    a, b = keyed(select_a), keyed(select_b)
    keys = sorted(set(a) & set(b))
    if not keys:
        raise ValueError(f"no {tuple(pair_on)} has runs for both {select_a} and {select_b}")
    if relative and any(b[k] == 0 for k in keys):
        raise ValueError(f"a relative difference needs nonzero {metric} in every run of {select_b}")
    diffs = [(a[k] - b[k]) / b[k] if relative else a[k] - b[k] for k in keys]
    return mean_ci(diffs)
