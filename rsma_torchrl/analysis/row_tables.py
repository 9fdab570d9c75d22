"""Which committed tables each study row is in, as the row's own YAML says: ``method.tables`` of
``recipes/conf/row/<row>.yaml``, a list of entries ``{table: <name>, order: <position>, ...}``. Adding a row to a
table is one YAML file; the tables' code holds no row names.

The tables (an entry's fields beside ``table`` and ``order``):

- ``headline``: RESULTS.md's first table; ``part`` (the study part the row ran in), ``what`` (the label), optional
  ``policy: kept`` (the row's kept policy, ``eval.keep_best``) and ``baseline: <label>`` (the row every other is
  compared with, paired, and the label of that column).
- ``ranking``: a claim of the paper's ranking, this row > ``over``; ``claim`` (its words).
- ``warm_start``: ``results/demonstrations/warm_start*.csv``'s rows.
- ``warm_start_comparisons``: this row minus ``compare_with``, paired by layout, at each budget.
- ``references``: a row of the study's ``final`` part read at another part's budget and compared, paired, with
  every row of that part; ``parts`` (the parts it is a reference of, e.g. ``[explore, screen]``).
- ``paper``: the paper configuration of the agent family ``family`` (the rows whose names start with it), where
  a row's recorded config has every value of ``when`` (e.g. ``actor.loss_noise: fixed``); the entry with the most
  such conditions met wins.

Members of a table that are not study rows (the cloned policy, the centroid) are in ``recipes/conf/tables.yaml``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

TABLES = ("headline", "ranking", "warm_start", "warm_start_comparisons", "references", "paper")


@dataclass(frozen=True)
class TableEntry:
    """One row's place in one table: the row, its position and the table's own fields for it."""

    row: str
    table: str
    order: int
    fields: Mapping[str, Any]

    def __getitem__(self, key: str) -> Any:
        return self.fields[key]

    def get(self, key: str, default: Any = None) -> Any:
        return self.fields.get(key, default)


@dataclass(frozen=True)
class RowTables:
    """Every table entry of the rows of a directory (recipes/conf/row/), read once."""

    entries: tuple[TableEntry, ...]

    @classmethod
    def read(cls, rows_dir: str | Path) -> RowTables:
        """The entries of every ``<row>.yaml`` in ``rows_dir``; an unknown table, an entry without an integer
        ``order`` or two entries of one table at one order are refused, naming the file."""
        entries = []
        for path in sorted(Path(rows_dir).glob("*.yaml")):
            method = (yaml.safe_load(path.read_text()) or {}).get("method", {})
            for entry in method.get("tables", ()):
                table, order = entry.get("table"), entry.get("order")
                if table not in TABLES:
                    raise ValueError(f"{path}: method.tables table={table!r} is invalid: must be one of {TABLES}")
                if not isinstance(order, int) or isinstance(order, bool):
                    raise ValueError(f"{path}: method.tables order={order!r} of table {table!r} is invalid: must "
                                     "be an integer")
                fields = {k: v for k, v in entry.items() if k not in ("table", "order")}
                entries.append(TableEntry(method["name"], table, order, fields))
        taken: dict[tuple[str, int], str] = {}
        for entry in entries:
            other = taken.setdefault((entry.table, entry.order), entry.row)
            if other != entry.row:
                raise ValueError(f"method.tables order={entry.order} of table {entry.table!r} is invalid: rows "
                                 f"{other!r} and {entry.row!r} both take it")
        return cls(tuple(entries))

    def table(self, name: str) -> list[TableEntry]:
        """The entries of table ``name``, in order."""
        return sorted((e for e in self.entries if e.table == name), key=lambda e: e.order)

    def paper_of(self, row: str, config: Mapping[str, Any] | None = None) -> str:
        """The paper configuration of ``row`` (the ``paper`` entry of its agent family whose ``when`` conditions its
        recorded ``config`` meets, the most specific first)."""
        papers = [e for e in self.table("paper") if row.startswith(e["family"])]
        if not papers:
            families = sorted({e["family"] for e in self.table("paper")})
            raise ValueError(f"row {row!r} is invalid: its name must start with an agent family of {families}")
        family = max(len(e["family"]) for e in papers)
        matching = [e for e in papers if len(e["family"]) == family
                    and all(_select(config or {}, key) == value for key, value in e.get("when", {}).items())]
        return max(matching, key=lambda e: len(e.get("when", {}))).row

    def references_of(self, part: str) -> list[str]:
        """The final part's rows that the study part ``part`` is compared with, in order."""
        return [e.row for e in self.table("references") if part in e["parts"]]

    @property
    def families(self) -> tuple[str, ...]:
        """The agent families that have a paper configuration."""
        return tuple(dict.fromkeys(e["family"] for e in self.table("paper")))


def _select(config: Mapping[str, Any], dotted: str) -> Any:
    node: Any = config
    for part in dotted.split("."):
        if not isinstance(node, Mapping) or part not in node:
            return None
        node = node[part]
    return node
