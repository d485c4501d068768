"""Replay buffers: preallocated numpy arrays with seeded sampling on the host.

Batches are drawn here and moved to the device once per ``update`` call (one
array of ``utd_ratio * batch_size`` rows per field), so the jitted update never
waits on Python.  ``masks`` is 1 - terminated: bootstrapping stops on success,
not on truncation at the horizon.
"""

from __future__ import annotations

import numpy as np

from .demos import TransitionDataset

FIELDS = ("observations", "actions", "rewards", "masks", "next_observations")


class ReplayBuffer:
    def __init__(self, obs_dim: int, action_dim: int, capacity: int):
        if capacity < 1:
            raise ValueError(f"replay capacity: expected a positive integer, got {capacity}")
        self.capacity = capacity
        self.data = {
            "observations": np.zeros((capacity, obs_dim), np.float32),
            "actions": np.zeros((capacity, action_dim), np.float32),
            "rewards": np.zeros((capacity,), np.float32),
            "masks": np.zeros((capacity,), np.float32),
            "next_observations": np.zeros((capacity, obs_dim), np.float32),
        }
        self.size = 0
        self.cursor = 0  # next row to write; wraps around, overwriting the oldest

    def __len__(self) -> int:
        return self.size

    def insert(self, obs, action, reward: float, terminated: bool, next_obs) -> None:
        row = self.cursor
        self.data["observations"][row] = obs
        self.data["actions"][row] = action
        self.data["rewards"][row] = reward
        self.data["masks"][row] = 0.0 if terminated else 1.0
        self.data["next_observations"][row] = next_obs
        self.cursor = (self.cursor + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def insert_transitions(self, transitions: TransitionDataset) -> None:
        """Append a whole dataset (demonstrations, intervention segments)."""
        for i in range(len(transitions)):
            self.insert(
                transitions.observations[i],
                transitions.actions[i],
                transitions.rewards[i],
                bool(transitions.terminals[i]),
                transitions.next_observations[i],
            )

    def sample(self, rng: np.random.Generator, batch_size: int) -> dict[str, np.ndarray]:
        if self.size == 0:
            raise ValueError("cannot sample from an empty replay buffer")
        rows = rng.integers(0, self.size, size=batch_size)
        return {name: values[rows] for name, values in self.data.items()}

    def state(self) -> dict:
        """Everything needed to restore the buffer exactly (for checkpoints).

        Only the filled rows: a 1e6-row buffer a few thousand steps into
        training would otherwise write about 190 MB of zeros per checkpoint.
        """
        return {"data": {k: v[: self.size] for k, v in self.data.items()}, "size": self.size, "cursor": self.cursor}

    def load_state(self, state: dict) -> None:
        size = int(state["size"])
        if size > self.capacity:
            raise ValueError(f"replay state holds {size} rows, more than this buffer's capacity {self.capacity}")
        for name in FIELDS:
            self.data[name][:size] = state["data"][name][:size]
        self.size = size
        self.cursor = int(state["cursor"])


def sample_symmetric(
    online: ReplayBuffer,
    offline: ReplayBuffer,
    rng: np.random.Generator,
    batch_size: int,
    num_minibatches: int = 1,
) -> dict[str, np.ndarray]:
    """RLPD's symmetric sampling: half of every minibatch from each buffer.

    Returns ``num_minibatches * batch_size`` rows: minibatch ``k`` is rows
    ``k * batch_size`` to ``(k + 1) * batch_size``, and each holds
    ``batch_size // 2`` online rows followed by the rest from the offline data.
    While the online buffer is still empty everything comes from the offline data.
    """
    total = num_minibatches * batch_size
    if len(online) == 0:
        return offline.sample(rng, total)
    half = batch_size // 2
    first = online.sample(rng, num_minibatches * half)
    second = offline.sample(rng, num_minibatches * (batch_size - half))
    batch = {}
    for name in FIELDS:
        a = first[name].reshape(num_minibatches, half, *first[name].shape[1:])
        b = second[name].reshape(num_minibatches, batch_size - half, *second[name].shape[1:])
        batch[name] = np.concatenate([a, b], axis=1).reshape(total, *first[name].shape[1:])
    return batch
