"""Files written atomically behind a one-line header holding the SHA-256 of their content, verified on read.

Checkpoints and the DP cache use it: a changed, truncated or half-written file is detected, never loaded.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

DIGEST_HEX = 64


class CorruptFileError(ValueError):
    """A sealed file whose content does not match its digest."""


def header(kind: str) -> bytes:
    """The header's prefix for files of ``kind`` (then the digest in hex and a newline)."""
    return f"rsma-torchrl {kind} sha256=".encode()


def write_sealed(path: str | Path, payload: bytes, kind: str) -> None:
    """Write ``payload`` behind its header: to a temporary file of this process, flushed, fsynced and renamed,
    so a reader sees the old file or the whole new one."""
    path = Path(path)
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    with open(tmp, "wb") as f:
        f.write(header(kind) + hashlib.sha256(payload).hexdigest().encode() + b"\n")
        f.write(payload)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    directory = os.open(path.parent, os.O_RDONLY)
    try:
        os.fsync(directory)
    finally:
        os.close(directory)


def read_sealed(path: str | Path, kind: str) -> bytes | None:
    """The payload of a sealed file of ``kind``; None for a file without the header (written before it existed).
    A digest that does not match raises CorruptFileError naming the file."""
    data = Path(path).read_bytes()
    prefix = header(kind)
    if not data.startswith(prefix):
        return None
    digest, newline = data[len(prefix):len(prefix) + DIGEST_HEX], data[len(prefix) + DIGEST_HEX:][:1]
    payload = data[len(prefix) + DIGEST_HEX + 1:]
    if newline != b"\n" or hashlib.sha256(payload).hexdigest().encode() != digest:
        raise CorruptFileError(f"{kind} {str(path)!r} is corrupt: its content does not match the SHA-256 digest "
                               "it was written with (a changed or truncated file)")
    return payload
