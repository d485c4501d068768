"""The gating models g, registered by their names (docs/architecture.md); import this package to fill :data:`GATES`.

Adding a gate is one module here: a frozen dataclass of its parameters,
decorated with ``@register("<name>")``, with ``condition`` and ``probability``
(see :mod:`.base`), and its defaults in config.yaml's ``humans.gates`` block.
"""

# Registration order is this import order: the paper's Table 1 order, then the variants.
from . import stagnation, q_value, action_diff, random, boltzmann, probit, perfect_expert  # noqa: F401, I001
from .base import GATES, Gate, register

__all__ = ["GATES", "Gate", "register", "make_gate", "fitted_gates"]


def fitted_gates() -> tuple[str, ...]:
    """The gates fitting fits and Table 1 lists by default, in registration order (the import order above, the
    paper's Table 1 order): every registered gate but those whose timing is another gate's fit (perfect_expert)."""
    return tuple(name for name, gate in GATES.items() if gate.fitted_as is None)


def make_gate(name: str, params: dict | None = None) -> Gate:
    """The gate ``name`` with ``params`` (a mapping of its fields) over its defaults."""
    from ...config import dataclass_from_mapping

    if name not in GATES:
        raise ValueError(f"humans: unknown gate {name!r}; expected one of {sorted(GATES)}")
    return dataclass_from_mapping(GATES[name], dict(params or {}), f"humans.gates.{name}")
