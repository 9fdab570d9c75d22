"""Names that become one part of a path (a run's, a figure's, a profile's, a method's): never a separator or ``..``."""

from __future__ import annotations

import re

PATH_NAME = re.compile(r"[A-Za-z0-9_][A-Za-z0-9_.=,+-]*")
ALLOWED = "letters, digits and _ . = , + - only, not starting with a dot"


def check_path_name(field: str, value: object) -> str:
    """``value`` if it is a single path part, else ValueError naming ``field``: a name holding a separator or
    ``..`` would write outside its directory."""
    if not isinstance(value, str) or not PATH_NAME.fullmatch(value):
        raise ValueError(f"{field}={value!r} is invalid: it names a directory or a run, so it must be {ALLOWED}")
    return value
