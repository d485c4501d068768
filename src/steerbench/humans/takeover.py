"""How long a simulated takeover lasts (Appendix B.2.2).

Once a gate fires, the human holds control for a whole segment and makes no
new decision inside it.  The segment's length is drawn from the observed
takeover lengths, keeping only the bottom ``quantile`` of them (the paper:
75 %), so a few very long corrections in the data do not dominate the
simulated human's effort.  The lengths come from the intervention data
through the DAG (``fitted.json``), never typed in by hand.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError


@dataclass(frozen=True)
class SegmentLengths:
    """The empirical distribution of takeover lengths that a simulated human draws from."""

    lengths: tuple[int, ...]  # the kept observed lengths (one entry per observed takeover)

    def __post_init__(self) -> None:
        if not self.lengths:
            raise ValueError("segment lengths: at least one observed takeover length is needed")
        if min(self.lengths) < 1:
            raise ValueError(f"segment lengths: expected lengths of at least 1 step, got {min(self.lengths)}")

    @classmethod
    def from_observed(cls, observed, quantile: float = 0.75) -> "SegmentLengths":
        """Keep the observed lengths at or below their ``quantile`` (the bottom 75 % by default)."""
        observed = np.asarray(list(observed), dtype=int)
        if observed.size == 0:
            raise InputError("segment lengths: the data contain no takeover to take lengths from")
        if not 0.0 < quantile <= 1.0:
            raise InputError(f"humans.segment_quantile: expected a fraction in (0, 1], got {quantile}")
        cutoff = np.quantile(observed, quantile, method="inverted_cdf")
        return cls(tuple(int(x) for x in np.sort(observed[observed <= cutoff])))

    def sample(self, rng: np.random.Generator) -> int:
        return int(self.lengths[rng.integers(len(self.lengths))])

    @property
    def mean(self) -> float:
        return float(np.mean(self.lengths))
