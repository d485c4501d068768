"""Atomic file writes: a reader (or Snakemake) never sees a half-written result.

Every output that a later step reads is written to ``<name>.tmp`` beside it,
flushed to disk, then renamed over the target, which POSIX makes atomic.
"""

from __future__ import annotations

import csv
import io
import os
from pathlib import Path
from typing import Callable


def atomic_write_bytes(path: str | Path, data: bytes) -> None:
    atomic_write_with(path, lambda tmp: Path(tmp).write_bytes(data))


def atomic_write_text(path: str | Path, text: str) -> None:
    atomic_write_bytes(path, text.encode())


def atomic_write_with(path: str | Path, write: Callable[[Path], object]) -> None:
    """Call ``write(tmp_path)`` (e.g. ``df.to_parquet``), then move the file into place."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    write(tmp)
    with open(tmp, "rb+") as handle:
        os.fsync(handle.fileno())
    tmp.replace(path)


def atomic_write_csv(path: str | Path, rows: list[dict], columns) -> None:
    """``rows`` as CSV with a header of ``columns`` (keys outside them are left out)."""
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(columns), extrasaction="ignore")
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(path, buffer.getvalue())
