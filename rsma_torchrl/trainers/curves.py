"""One run's logged scalars in one file, ``curves.csv``: a row per (family, step), a column per metric.

The families are ``train`` (step: the member's episode), ``eval`` (step: the run's episode), ``update`` and
``speed`` (step: the update count); a metric that a family does not log is an empty cell. The file is
rewritten whole (atomically) at every checkpoint and at the end, so it always holds the rows up to the
last checkpoint, which is what a resume continues from. The repository's archived runs keep it gzipped,
``curves.csv.gz``, which every reader here takes as well.
"""

from __future__ import annotations

import csv
import gzip
import io
import math
import os
from pathlib import Path

CURVES_FILE = "curves.csv"
ARCHIVED_FILE = "curves.csv.gz"
FAMILIES = ("train", "eval", "update", "speed")
# significant digits written: about a float32's precision (eval.json keeps the final evaluation exact)
DIGITS = 7


def format_value(value: float) -> str:
    return "" if value is None or math.isnan(value) else format(value, f".{DIGITS}g")


class CurvesFile:
    """The scalars of one run directory, kept in memory and written to ``<directory>/curves.csv``."""

    def __init__(self, directory: str | Path, keep_existing: bool = False) -> None:
        self.path = Path(directory) / CURVES_FILE
        self.rows: dict[tuple[str, int], dict[str, float]] = {}
        if keep_existing and self.path.is_file():
            for row in read_curves(self.path):
                values = {k: v for k, v in row.items() if k not in ("family", "step") and not math.isnan(v)}
                self.rows[(row["family"], row["step"])] = values

    def log(self, values: dict[str, float], step: int) -> None:
        """Values named ``<family>/<metric>`` at ``step``."""
        for name, value in values.items():
            family, _, metric = name.partition("/")
            if family not in FAMILIES or not metric:
                raise ValueError(f"scalar name {name!r} is invalid: must be '<family>/<metric>' with family one of "
                                 f"{FAMILIES}")
            self.rows.setdefault((family, int(step)), {})[metric] = float(value)

    def drop_after(self, last_steps: dict[str, int]) -> None:
        """Drop the rows past each family's last step (a resume continues from a checkpoint at those steps)."""
        self.rows = {key: values for key, values in self.rows.items() if key[1] <= last_steps[key[0]]}

    def flush(self, path: Path | None = None) -> None:
        """Write every row to curves.csv (or ``path``; gzipped for a .gz), families in FAMILIES order then by
        step, metrics as sorted columns; atomic."""
        path = path or self.path
        metrics = sorted({metric for values in self.rows.values() for metric in values})
        order = sorted(self.rows, key=lambda key: (FAMILIES.index(key[0]), key[1]))
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
        if path.suffix == ".gz":  # mtime 0: the same rows give the same bytes
            opened = io.TextIOWrapper(gzip.GzipFile(tmp, "wb", mtime=0), newline="")
        else:
            opened = tmp.open("w", newline="")
        with opened as f:
            writer = csv.writer(f)
            writer.writerow(["family", "step", *metrics])
            for family, step in order:
                values = self.rows[(family, step)]
                writer.writerow([family, step, *(format_value(values.get(m)) for m in metrics)])
        os.replace(tmp, path)


def read_curves(path: str | Path) -> list[dict]:
    """The rows of a curves.csv (or .csv.gz): ``family`` (str), ``step`` (int) and every metric (float, NaN
    where empty)."""
    path = Path(path)
    opened = gzip.open(path, "rt", newline="") if path.suffix == ".gz" else path.open(newline="")
    with opened as f:
        return [{"family": row.pop("family"), "step": int(row.pop("step")),
                 **{k: float(v) if v else math.nan for k, v in row.items()}} for row in csv.DictReader(f)]


def curve(run_dir: str | Path, family: str, metric: str) -> list[tuple[int, float]]:
    """(step, value) of one metric of one family from ``<run_dir>/curves.csv`` (or its archived .gz), steps
    ascending."""
    path = Path(run_dir) / CURVES_FILE
    if not path.is_file():
        path = Path(run_dir) / ARCHIVED_FILE
    if not path.is_file():
        raise FileNotFoundError(f"{Path(run_dir) / CURVES_FILE} does not exist: the run directory has no curves")
    points = [(row["step"], row[metric]) for row in read_curves(path)
              if row["family"] == family and metric in row and not math.isnan(row[metric])]
    return sorted(points)
