"""The gating models g, registered by their names (docs/architecture.md); import this package to fill :data:`GATES`.

Adding a gate is one module here: a frozen dataclass of its parameters,
decorated with ``@register("<name>")``, with ``condition`` and ``probability``
(see :mod:`.base`), and its defaults in config.yaml's ``humans.gates`` block.
"""

from . import action_diff, boltzmann, perfect_expert, probit, q_value, random_rate, stagnation  # noqa: F401
from .base import GATES, Gate, register

__all__ = ["GATES", "Gate", "register", "make_gate"]


def make_gate(name: str, params: dict | None = None) -> Gate:
    """The gate ``name`` with ``params`` (a mapping of its fields) over its defaults."""
    from ...config import dataclass_from_mapping

    if name not in GATES:
        raise ValueError(f"humans: unknown gate {name!r}; expected one of {sorted(GATES)}")
    return dataclass_from_mapping(GATES[name], dict(params or {}), f"humans.gates.{name}")
