"""The package's layers point down: no module imports from a layer above its own (docs/architecture.md).

Lazy imports inside functions count too: a function-level import upward is still an upward dependency.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "steerbench"

# bottom first; a module may import only from strictly lower layers (and from inside its own part)
LAYERS = (
    ("errors", "fileio", "provenance", "jax_cache", "agents", "envs"),
    ("config", "threads"),
    ("data",),
    ("runs", "analysis"),
    ("algorithms", "plots"),
    ("experts",),
    ("humans",),
    ("settings_check",),
    ("jobs",),
    ("cli",),
)
RANK = {part: rank for rank, parts in enumerate(LAYERS) for part in parts}


def part_of(path: Path) -> str:
    """The top-level part of the package a file belongs to (``runs`` for runs/loop.py, ``cli`` for cli.py)."""
    return path.relative_to(PACKAGE).parts[0].removesuffix(".py")


def imported_parts(path: Path, source: str | None = None) -> set[str]:
    """The package's parts a file imports, relative (``from ..runs import``) or absolute (``steerbench.runs``)."""
    tree = ast.parse(path.read_text() if source is None else source, filename=str(path))
    depth = len(path.relative_to(PACKAGE).parts) - 1  # folders below the package root
    parts = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:  # relative: climb `level - 1` folders from the file's own
                base = list(path.relative_to(PACKAGE).parts[:-1])[: max(depth - (node.level - 1), 0)]
                names = base + (node.module.split(".") if node.module else [])
                if names:
                    parts.add(names[0])
                else:  # `from .. import x` at the root: x is the part
                    parts.update(alias.name for alias in node.names)
            elif node.module and node.module.startswith("steerbench."):
                parts.add(node.module.split(".")[1])
        elif isinstance(node, ast.Import):
            parts.update(a.name.split(".")[1] for a in node.names if a.name.startswith("steerbench."))
    return {p.removesuffix(".py") for p in parts}


def test_every_part_of_the_package_has_a_layer():
    parts = {part_of(p) for p in PACKAGE.rglob("*.py") if p.name != "__init__.py" or p.parent != PACKAGE}
    assert parts - set(RANK) == set()


def test_no_module_imports_from_a_layer_above_its_own():
    upward = []
    for path in sorted(PACKAGE.rglob("*.py")):
        if path.parent == PACKAGE and path.name == "__init__.py":
            continue  # the package root only re-exports the version
        own = part_of(path)
        for part in imported_parts(path) - {own}:
            if part in RANK and RANK[part] >= RANK[own]:
                upward.append(f"{path.relative_to(PACKAGE)} imports {part} (layer {RANK[part]} >= {RANK[own]})")
    assert upward == []


def test_the_check_sees_upward_imports_relative_absolute_and_lazy():
    loop = PACKAGE / "runs" / "loop.py"
    assert "algorithms" not in imported_parts(loop)
    assert imported_parts(loop, "from ..algorithms.base import SACLearner\n") == {"algorithms"}
    assert imported_parts(loop, "def f():\n    import steerbench.plots.registry\n") == {"plots"}
    assert imported_parts(loop, "from .learner import Learner\n") == {"runs"}
    assert imported_parts(PACKAGE / "cli.py", "from . import config\n") == {"config"}
