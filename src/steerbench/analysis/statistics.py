"""Statistics over seeds: the mean and a seeded bootstrap confidence interval."""

from __future__ import annotations

import numpy as np


def bootstrap_mean_ci(values, level: float = 0.95, resamples: int = 2000, seed: int = 0) -> tuple[float, float, float]:
    """(mean, low, high): the mean of ``values`` and the percentile bootstrap interval of the mean.

    Seeds are resampled with replacement ``resamples`` times with a fixed
    generator, so a figure re-renders identically.  With one value the
    interval is that value.
    """
    values = np.asarray(values, dtype=float)
    if values.size == 0:
        raise ValueError("bootstrap_mean_ci: no values")
    mean = float(values.mean())
    if values.size == 1:
        return mean, mean, mean
    rng = np.random.default_rng(seed)
    means = values[rng.integers(0, values.size, size=(resamples, values.size))].mean(axis=1)
    tail = (1.0 - level) / 2
    low, high = np.quantile(means, [tail, 1.0 - tail])
    return mean, float(low), float(high)
