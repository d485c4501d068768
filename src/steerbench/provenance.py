"""What produced a result: package versions and the git revision, stored with every output."""

from __future__ import annotations

import platform
import subprocess
from importlib import metadata
from pathlib import Path

PACKAGES = ("steerbench", "robosuite", "mujoco", "numpy", "jax", "flax", "optax", "gymnasium", "h5py")


def git_revision(cwd: str | Path | None = None) -> str:
    """``git describe``-style revision of the working tree, ``-dirty`` when it has changes."""
    cwd = Path(cwd) if cwd else Path(__file__).resolve().parent
    try:
        revision = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=cwd, capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"], cwd=cwd, capture_output=True, text=True, check=True
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return revision + ("-dirty" if dirty else "")


def versions() -> dict[str, str]:
    found = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = "not installed"
    return found


def provenance() -> dict:
    return {"git_revision": git_revision(), "versions": versions(), "host": platform.node()}
