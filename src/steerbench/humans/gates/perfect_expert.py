"""The perfect expert: the stagnation gate deciding when, pi* (not pi_h) correcting.

The optimal-supervisor assumption of prior work (pi_h = pi*), kept as a
variant so that algorithms can be compared with and without human
suboptimality (the paper's Figures 13 and 19).  Its timing is the stagnation
gate's, so fitting it is fitting that gate; Table 1 lists it once.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from .base import register
from .stagnation import StagnationGate


@register("perfect_expert")
@dataclass(frozen=True)
class PerfectExpertGate(StagnationGate):
    corrective_policy: ClassVar[str] = "pi_star"
    fitted_as: ClassVar[str | None] = "stagnation"
