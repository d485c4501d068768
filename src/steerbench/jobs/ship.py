"""Copy complete runs' small tables into the repository's shipped/ folder."""

from __future__ import annotations

import shutil
from pathlib import Path

from ..errors import SteerbenchError

SHIPPED_RUN_FILES = ("metrics.csv", "run.json", "takeover_points.csv")  # kilobytes per run


def ship_runs(source: str | Path, target: str | Path) -> int:
    """Copy metrics.csv, run.json and takeover_points.csv of every complete run under ``source``; the count."""
    source, target = Path(source), Path(target)
    copied = 0
    for metrics in sorted(source.glob("*/*/*/seed*/metrics.csv")):
        folder = target / metrics.parent.relative_to(source)
        folder.mkdir(parents=True, exist_ok=True)
        for name in SHIPPED_RUN_FILES:
            if (metrics.parent / name).is_file():  # runs from before takeover_points.csv lack it
                shutil.copyfile(metrics.parent / name, folder / name)
        copied += 1
    if copied == 0:
        raise SteerbenchError(f"{source}: no complete runs (<task>/<algorithm>/<human>/seed<n>/metrics.csv) to ship")
    return copied
