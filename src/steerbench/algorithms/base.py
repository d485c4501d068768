"""What every learning algorithm implements, the registry of them by name, and the two learner families.

The interactive loop (:mod:`steerbench.runs.loop`) owns the environment, the
human and the schedule; an :class:`Algorithm` owns its agent and its data, and
answers four questions:

- ``act(observation)``: what the learner proposes at this step;
- ``route(transition)``: where the executed transition goes (which buffer,
  relabelled how); this is where most algorithms differ;
- ``update(env_step)``: the learning done after one env step (one jitted call);
- ``state()`` / ``load_state()``: everything needed to resume exactly.

What every algorithm is built from is a :class:`LearnerSpec`: the problem
(observation and action sizes, demos, seed) and the :class:`LearnerSettings`
all algorithms share, the learners' half of the ``runs:`` block (the loop's
half is ``runs.loop.RunConfig``; the loop never sees this one).

Two families share the rest.  :class:`SACLearner` is RLPD (SAC with a
LayerNorm critic ensemble, ``utd_ratio`` critic steps per env step, half of
every minibatch from the demos: ``agents/sac.py``); STEER, HIL and RLIF are
small subclasses.  :class:`BCLearner` is behaviour cloning of the same
tanh-Gaussian actor on a growing labelled dataset; HG-DAgger is one.

Adding an algorithm is one module in this package, imported in its
``__init__.py``: a frozen config dataclass (the class's ``Config``), a
subclass of one family that overrides ``route`` and as few of the family's
other hooks as it needs (each family's docstring lists them), and
``@register("name", label, colour)``; its settings go in ``config.yaml`` under
``algorithms.<name>`` and its runs in the smoke grid (docs/runs.md, "Adding an
algorithm", has every step).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field, fields, is_dataclass, replace
from typing import ClassVar

import numpy as np
from flax import serialization

from ..agents.bc import BCAgent, BCConfig
from ..agents.sac import SACAgent, SACConfig
from ..config import ConfigError, dataclass_from_mapping, registry_name
from ..data.demos import TransitionDataset
from ..data.replay import ReplayBuffer, sample_symmetric
from ..runs.learner import Transition


@dataclass(frozen=True)
class LearnerSettings:
    """The learners' half of the ``runs:`` block: what every algorithm shares.  Defaults: the paper's Table 4.

    ``sac`` is the learning core of the SAC family, ``bc`` that of the BC
    family; each algorithm uses its family's.  The block's other half, the
    loop's schedule, is :class:`steerbench.runs.loop.RunConfig`
    (``settings_check.runs_block`` types the block as the two).
    """

    start_training: int = 1_000  # env steps before the first update
    replay_capacity: int = 1_000_000
    sac: SACConfig = field(default_factory=SACConfig)
    bc: BCConfig = field(default_factory=BCConfig)

    def __post_init__(self) -> None:
        if self.replay_capacity < 1:
            raise ValueError(f"runs.replay_capacity: expected a positive integer, got {self.replay_capacity}")
        if self.start_training < 0:
            raise ValueError(f"runs.start_training: expected a non-negative integer, got {self.start_training}")


@dataclass(frozen=True, kw_only=True)
class LearnerSpec(LearnerSettings):
    """What an algorithm is built from: the shared settings (:class:`LearnerSettings`' fields) and the problem,
    its observation and action sizes, the demos and the seed."""

    obs_dim: int
    action_dim: int
    demos: TransitionDataset
    seed: int

    @classmethod
    def of(cls, settings: LearnerSettings, **problem) -> LearnerSpec:
        """The spec for ``problem`` (``obs_dim``, ``action_dim``, ``demos``, ``seed``) under ``settings``."""
        return cls(**{f.name: getattr(settings, f.name) for f in fields(LearnerSettings)}, **problem)


class Algorithm(ABC):
    """A :class:`~steerbench.runs.learner.Learner` with its config; ``name`` is its registry name."""

    name: ClassVar[str] = ""
    Config: ClassVar[type]  # its frozen config dataclass (the block ``algorithms.<name>`` of config.yaml)
    # Fields a class reads from every subclass's Config; a subclass's own list adds to its bases' lists.
    required_config: ClassVar[tuple[str, ...]] = ()

    def __init__(self, spec: LearnerSpec, config):
        self.spec = spec
        self.config = config

    @property
    @abstractmethod
    def policy(self):
        """The agent whose deterministic policy is evaluated and checkpointed (has ``eval_actions``)."""

    @abstractmethod
    def act(self, observation: np.ndarray) -> np.ndarray:
        """The learner's proposed action for one observation."""

    @abstractmethod
    def route(self, transition: Transition) -> None:
        """Store the executed transition wherever this algorithm keeps it."""

    @abstractmethod
    def update(self, env_step: int) -> dict:
        """Learn after env step ``env_step`` (1-based); returns diagnostics (empty when nothing was learned)."""

    @abstractmethod
    def state(self) -> dict:
        """Everything needed to continue exactly (agent, buffers, generators)."""

    @abstractmethod
    def load_state(self, state: dict) -> None:
        ...

    def data_sizes(self) -> dict[str, int]:
        """Rows per buffer, for progress lines."""
        return {}


# -- the registry -----------------------------------------------------------------------


@dataclass(frozen=True)
class Registered:
    name: str
    cls: type
    defaults: dict  # config values that make this variant (e.g. steer_no_decay: decay 0)
    label: str  # the name in figures' legends and tables
    colour: str | None  # its colour in every figure (None: the next of a fallback palette)


ALGORITHMS: dict[str, Registered] = {}


def register(name: str, label: str | None = None, colour: str | None = None, **defaults):
    """Register the decorated class under ``name`` (several names: variants with their own defaults).

    ``label`` and ``colour`` are how figures show it; each run records them in its run.json, so the
    figures that show a new algorithm's runs draw it so without another edit (which figures show which
    algorithms is ``plots/registry.py``'s choice).
    """

    registry_name("algorithm", name)

    def decorate(cls):
        if name in ALGORITHMS:
            raise ValueError(f"algorithm {name!r} registered twice")
        config = getattr(cls, "Config", None)
        if not (isinstance(config, type) and is_dataclass(config)):
            raise TypeError(f"algorithm {name!r}: {cls.__name__} needs `Config = <its frozen config dataclass>`, "
                            f"the fields of config.yaml's algorithms.{name} block")
        field_names = {f.name for f in fields(config)}
        for reader in reversed(cls.__mro__):  # the family's list first, then each subclass's additions
            absent = [f for f in vars(reader).get("required_config", ()) if f not in field_names]
            if absent:
                raise TypeError(f"algorithm {name!r}: {config.__name__} lacks field(s) {absent}, which every "
                                f"{reader.__name__} reads")
        unknown = set(defaults) - field_names
        if unknown:
            raise ValueError(f"algorithm {name!r}: defaults for unknown config fields {sorted(unknown)}")
        ALGORITHMS[name] = Registered(name, cls, dict(defaults), label or name, colour)
        return cls

    return decorate


def algorithm_config(name: str, settings: dict | None = None, where: str | None = None):
    """The config dataclass of algorithm ``name``: its registered defaults, then ``settings`` over them."""
    if name not in ALGORITHMS:
        raise ConfigError(f"algorithm {name!r}: expected one of {sorted(ALGORITHMS)}")
    entry = ALGORITHMS[name]
    return dataclass_from_mapping(entry.cls.Config, {**entry.defaults, **(settings or {})},
                                  where or f"algorithms.{name}")


def make_algorithm(name: str, spec: LearnerSpec, settings: dict | None = None) -> Algorithm:
    algorithm = ALGORITHMS[name].cls(spec, algorithm_config(name, settings))
    algorithm.name = name
    return algorithm


# -- RLPD: the SAC family ------------------------------------------------------------------


def replay_from(transitions: TransitionDataset, capacity: int, rewards: np.ndarray | None = None) -> ReplayBuffer:
    """A buffer holding ``transitions`` (with ``rewards`` in place of theirs, if given), room for ``capacity`` more."""
    buffer = ReplayBuffer(transitions.observations.shape[1], transitions.actions.shape[1],
                          max(1, len(transitions) + capacity))
    if rewards is not None:
        transitions = replace(transitions, rewards=np.asarray(rewards, np.float32))
    buffer.insert_transitions(transitions)
    return buffer


class SACLearner(Algorithm):
    """RLPD: every executed transition to the replay buffer; minibatches half replay, half offline (demos).

    Subclasses change where transitions go (``route``), their reward
    (``reward``), the demos' rewards (``demo_rewards``), the SAC settings
    (``learner_settings``), when the actor steps (``update_actor``), the
    offline buffer's room to grow (``offline_capacity``), and may add one
    actor-loss term through an ``agent_class`` with its own
    ``extra_actor_loss`` and an ``actor_extra`` batch (STEER).  The critic's
    loss has no hook: a critic-side term overrides ``update`` with an agent of
    its own (PVP).
    """

    agent_class: ClassVar[type] = SACAgent

    def __init__(self, spec: LearnerSpec, config):
        super().__init__(spec, config)
        self.sac = self.learner_settings(spec.sac)
        self.agent = self.agent_class.create(spec.seed, spec.obs_dim, spec.action_dim, self.sac)
        self.replay = ReplayBuffer(spec.obs_dim, spec.action_dim, spec.replay_capacity)
        self.offline = replay_from(spec.demos, self.offline_capacity(), self.demo_rewards(spec.demos))
        self.rng = np.random.default_rng([spec.seed, 7])  # minibatch sampling, apart from the agent's key

    # -- what subclasses override -------------------------------------------------------

    def learner_settings(self, sac: SACConfig) -> SACConfig:
        return sac

    def offline_capacity(self) -> int:
        """Rows the offline buffer may gain beyond the demos (none: only the demos are offline)."""
        return 0

    def update_actor(self, env_step: int) -> bool:
        """Whether this update also steps the actor (the critic's steps always run)."""
        return True

    def demo_rewards(self, demos: TransitionDataset) -> np.ndarray:
        return demos.rewards

    def reward(self, transition: Transition) -> float:
        return transition.reward

    def route(self, transition: Transition) -> None:
        self.store(self.replay, transition)

    def actor_extra(self) -> dict | None:
        return None

    # -- the shared machinery ---------------------------------------------------------

    def store(self, buffer: ReplayBuffer, transition: Transition, reward: float | None = None) -> None:
        """Insert the executed transition with ``reward`` (default: this algorithm's ``reward(transition)``)."""
        reward = self.reward(transition) if reward is None else reward
        buffer.insert(transition.observation, transition.executed_action, reward, transition.terminated,
                      transition.next_observation)

    @property
    def policy(self) -> SACAgent:
        return self.agent

    def act(self, observation: np.ndarray) -> np.ndarray:
        actions, self.agent = self.agent.sample_actions(observation[None])
        return np.asarray(actions)[0]

    def update(self, env_step: int) -> dict:
        if env_step < self.spec.start_training:
            return {}
        batch = sample_symmetric(self.replay, self.offline, self.rng, self.sac.batch_size, self.sac.utd_ratio)
        self.agent, info = self.agent.update(batch, update_actor=self.update_actor(env_step),
                                             actor_extra=self.actor_extra())
        return info

    def data_sizes(self) -> dict[str, int]:
        return {"replay": len(self.replay), "offline": len(self.offline)}

    def state(self) -> dict:
        return {"agent": serialization.to_bytes(self.agent), "replay": self.replay.state(),
                "offline": self.offline.state(), "rng": self.rng.bit_generator.state}

    def load_state(self, state: dict) -> None:
        self.agent = serialization.from_bytes(self.agent, state["agent"])
        self.replay.load_state(state["replay"])
        self.offline.load_state(state["offline"])
        self.rng.bit_generator.state = state["rng"]


# -- behaviour cloning on a growing labelled dataset ----------------------------------------


class LabelledData:
    """(state, action, class label) rows that behaviour cloning fits; grows as the loop runs.

    The label says where a row came from (``DEMO``, ``ROBOT``, ``INTERVENTION``,
    ``PRE_INTERVENTION``), so that an algorithm can give each class its share
    of every minibatch (:meth:`sample_by_class`) or relabel rows later.
    """

    def __init__(self, obs_dim: int, action_dim: int):
        self.observations = np.zeros((1024, obs_dim), np.float32)
        self.actions = np.zeros((1024, action_dim), np.float32)
        self.labels = np.zeros(1024, np.int8)
        self.size = 0

    def __len__(self) -> int:
        return self.size

    def add(self, observation, action, label: int = 0) -> int:
        """Append one row; returns its index."""
        if self.size == len(self.labels):  # double the arrays: amortised O(1) appends
            self.observations = np.concatenate([self.observations, np.zeros_like(self.observations)])
            self.actions = np.concatenate([self.actions, np.zeros_like(self.actions)])
            self.labels = np.concatenate([self.labels, np.zeros_like(self.labels)])
        self.observations[self.size], self.actions[self.size], self.labels[self.size] = observation, action, label
        self.size += 1
        return self.size - 1

    def counts(self) -> dict[int, int]:
        values, counts = np.unique(self.labels[: self.size], return_counts=True)
        return {int(v): int(c) for v, c in zip(values, counts)}

    def sample(self, rng: np.random.Generator, batch_size: int) -> dict[str, np.ndarray]:
        """Uniformly over all rows."""
        return self._rows(rng.integers(0, self.size, size=batch_size))

    def sample_by_class(self, rng: np.random.Generator, batch_size: int, masses: dict[int, float]) -> dict:
        """Each row drawn with probability masses[label] / (count of its label), i.e. class c gets
        ``masses[c]`` of the batch in expectation (masses over the present classes, renormalised)."""
        counts = self.counts()
        present = {label: mass for label, mass in masses.items() if counts.get(label) and mass > 0}
        total = sum(present.values())
        if total == 0:
            raise ValueError("sample_by_class: no row of a class with positive mass")
        per_row = np.zeros(max(counts) + 1 if counts else 1)
        for label, mass in present.items():
            per_row[label] = mass / total / counts[label]
        probabilities = per_row[self.labels[: self.size]]
        return self._rows(rng.choice(self.size, size=batch_size, p=probabilities / probabilities.sum()))

    def _rows(self, rows: np.ndarray) -> dict[str, np.ndarray]:
        return {"observations": self.observations[rows], "actions": self.actions[rows],
                "weights": np.ones(len(rows), np.float32)}

    def keep(self, mask: np.ndarray) -> None:
        """Drop the rows where ``mask`` is false (the others keep their order)."""
        kept = np.flatnonzero(mask[: self.size])
        n = len(kept)
        self.observations[:n], self.actions[:n], self.labels[:n] = (
            self.observations[kept], self.actions[kept], self.labels[kept])
        self.size = n

    def state(self) -> dict:
        n = self.size
        return {"observations": self.observations[:n], "actions": self.actions[:n], "labels": self.labels[:n]}

    def load_state(self, state: dict) -> None:
        self.size = 0
        for obs, action, label in zip(state["observations"], state["actions"], state["labels"]):
            self.add(obs, action, int(label))


# Where a labelled row came from.
DEMO, ROBOT, INTERVENTION, PRE_INTERVENTION = 0, 1, 2, 3


class BCLearner(Algorithm):
    """Behaviour cloning (weighted likelihood, or ``runs.bc.loss``: ``agents/bc.py``) on ``self.data``; acts with
    the policy's mean.

    There is no exploration noise to add: an imitation learner runs its best
    guess, and the human corrects it.  Subclasses decide what joins the data
    (``route``, each row with its class label) and what each update fits
    (``minibatch``: each class's share, as IWR and SIRIUS weight them).
    """

    required_config = ("with_demos", "updates_per_step")  # the demos start the data; gradient steps per env step

    def __init__(self, spec: LearnerSpec, config):
        super().__init__(spec, config)
        self.agent = BCAgent.create(spec.seed, spec.obs_dim, spec.action_dim, spec.bc)
        self.data = LabelledData(spec.obs_dim, spec.action_dim)
        self.rng = np.random.default_rng([spec.seed, 7])
        self.updates_per_step = config.updates_per_step
        if config.with_demos:
            for observation, action in zip(spec.demos.observations, spec.demos.actions):
                self.data.add(observation, action, DEMO)

    @property
    def policy(self) -> BCAgent:
        return self.agent

    def act(self, observation: np.ndarray) -> np.ndarray:
        return np.asarray(self.agent.eval_actions(observation[None]))[0]

    def update(self, env_step: int) -> dict:
        if env_step < self.spec.start_training or len(self.data) == 0:
            return {}
        info = {}
        for _ in range(self.updates_per_step):
            self.agent, info = self.agent.update(self.minibatch())
        return info

    def minibatch(self) -> dict[str, np.ndarray]:
        """The rows one update fits: uniform over the data (subclasses weight the classes)."""
        return self.data.sample(self.rng, self.spec.bc.batch_size)

    def data_sizes(self) -> dict[str, int]:
        return {"labelled": len(self.data)}

    def state(self) -> dict:
        return {"agent": serialization.to_bytes(self.agent), "data": self.data.state(),
                "rng": self.rng.bit_generator.state}

    def load_state(self, state: dict) -> None:
        self.agent = serialization.from_bytes(self.agent, state["agent"])
        self.data.load_state(state["data"])
        self.rng.bit_generator.state = state["rng"]
