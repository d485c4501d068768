"""How well a gate predicts when takeovers begin: precision, recall and F1 of onsets.

The steps of an intervention table, concatenated episode after episode, are
scored as follows (``tolerance`` = w steps, a config value):

- a *decision step* is one where the learner was in control, or the first
  step of a takeover (inside a takeover nobody decides anything);
- a prediction at decision step t is a true positive if an onset lies within
  w steps of t in the same episode (|t - t_onset| <= w);
- an onset is recalled if some prediction lies within w steps of it.

For a stochastic gate the same quantities are taken in expectation over its
firing probabilities p_t: expected precision is sum(p_t * hit_t) / sum(p_t),
and an onset is recalled with probability 1 - prod(1 - p_t) over its window.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class OnsetIndex:
    """Episode boundaries and onsets of concatenated steps, computed once per table."""

    onsets: np.ndarray  # bool per step
    candidates: np.ndarray  # bool per step: decision steps
    lo: np.ndarray  # per step: first index of its tolerance window (inside its episode)
    hi: np.ndarray  # per step: last index of its window
    near_onset: np.ndarray  # bool per step: an onset lies in its window

    @classmethod
    def build(cls, episode_ids: np.ndarray, intervening: np.ndarray, tolerance: int) -> "OnsetIndex":
        episode_ids = np.asarray(episode_ids)
        intervening = np.asarray(intervening, dtype=bool)
        n = len(episode_ids)
        new_episode = np.ones(n, dtype=bool)
        new_episode[1:] = episode_ids[1:] != episode_ids[:-1]
        previous = np.concatenate([[False], intervening[:-1]]) & ~new_episode
        onsets = intervening & ~previous
        starts = np.maximum.accumulate(np.where(new_episode, np.arange(n), 0))
        last = np.concatenate([np.flatnonzero(new_episode)[1:] - 1, [n - 1]])
        ends = last[np.cumsum(new_episode) - 1]
        index = np.arange(n)
        lo = np.maximum(index - tolerance, starts)
        hi = np.minimum(index + tolerance, ends)
        near = _window_sum(onsets.astype(float), lo, hi) > 0
        return cls(onsets, ~intervening | onsets, lo, hi, near)


def _window_sum(values: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    cumulative = np.concatenate([[0.0], np.cumsum(values)])
    return cumulative[hi + 1] - cumulative[lo]


def _f1(precision: float, recall: float) -> float:
    return 0.0 if precision + recall == 0 else 2 * precision * recall / (precision + recall)


@dataclass(frozen=True)
class OnsetCounts:
    """Sufficient counts for precision and recall; they add up across tasks and folds."""

    true_positive: float = 0.0
    predicted: float = 0.0
    recalled: float = 0.0
    onsets: float = 0.0

    def __add__(self, other: "OnsetCounts") -> "OnsetCounts":
        return OnsetCounts(*(a + b for a, b in zip(self.astuple(), other.astuple())))

    def astuple(self) -> tuple[float, float, float, float]:
        return (self.true_positive, self.predicted, self.recalled, self.onsets)

    @property
    def precision(self) -> float:
        return self.true_positive / self.predicted if self.predicted else 0.0

    @property
    def recall(self) -> float:
        return self.recalled / self.onsets if self.onsets else 0.0

    @property
    def f1(self) -> float:
        return _f1(self.precision, self.recall)

    def metrics(self) -> dict[str, float]:
        return {"precision": self.precision, "recall": self.recall, "f1": self.f1}


def rule_counts(index: OnsetIndex, predicted: np.ndarray) -> OnsetCounts:
    """Counts for a deterministic rule: ``predicted`` is True where it would take over."""
    fired = np.asarray(predicted, dtype=bool) & index.candidates
    hits = _window_sum(fired.astype(float), index.lo, index.hi)
    return OnsetCounts(
        true_positive=float(np.sum(fired & index.near_onset)),
        predicted=float(fired.sum()),
        recalled=float(np.sum(hits[index.onsets] > 0)),
        onsets=float(index.onsets.sum()),
    )


def expected_counts(index: OnsetIndex, probability: np.ndarray) -> OnsetCounts:
    """Expected counts for a stochastic gate firing with ``probability`` at each decision step."""
    p = np.clip(np.nan_to_num(np.asarray(probability, dtype=float)), 0.0, 1.0) * index.candidates
    log_miss = _window_sum(np.log1p(-np.minimum(p, 1 - 1e-12)), index.lo, index.hi)
    return OnsetCounts(
        true_positive=float(np.sum(p * index.near_onset)),
        predicted=float(p.sum()),
        recalled=float(np.sum(1.0 - np.exp(log_miss[index.onsets]))),
        onsets=float(index.onsets.sum()),
    )
