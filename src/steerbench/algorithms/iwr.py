"""IWR: Intervention-Weighted Regression (Mandlekar et al. 2020, "Human-in-the-Loop Imitation Learning
using Remote Teleoperation").

Behaviour cloning on all the data: the demos, the learner's own executed
steps and the human's corrections.  The intervention samples are re-weighted
so that they carry a fixed share of the sampling mass, ``intervention_share``
(the original: one half), and the rest (demos and robot steps) share the other
half in proportion to their counts.  The original retrains on the growing
dataset after each round of collection; here the policy is refitted
continually, ``updates_per_step`` likelihood steps per env step on
minibatches drawn with those weights, so it always fits the current dataset.
The learner acts with its policy's mean.

Which robot samples enter.  In the original (and in SIRIUS, which builds on
it) the person keeps every deployment successful, so the robot's own steps
are, by construction, steps of successful episodes: IWR imitates them as
good behaviour.  A simulated human cannot guarantee success, and imitating the
learner's steps of a failed episode would teach the failure.  So by default
(``robot_samples: successful``) the learner's steps of an episode are held
until it ends and join the data only if it succeeded; the human's corrections
join at once, from every episode.  ``robot_samples: all`` keeps the robot's
steps of every episode (what the literal algorithm does on our data).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..runs.learner import Transition
from .base import DEMO, INTERVENTION, ROBOT, BCLearner, LearnerSpec, register

ROBOT_SAMPLES = ("successful", "all")


@dataclass(frozen=True)
class IWRConfig:
    intervention_share: float = 0.5  # share of every minibatch's sampling mass on intervention samples
    updates_per_step: int = 1  # behaviour-cloning gradient steps per env step
    with_demos: bool = True
    robot_samples: str = "successful"  # the learner's steps of successful episodes only (the originals' data), or all

    def __post_init__(self) -> None:
        if not 0.0 < self.intervention_share < 1.0:
            raise ValueError(f"iwr.intervention_share: expected a share in (0, 1), got {self.intervention_share}")
        if self.robot_samples not in ROBOT_SAMPLES:
            raise ValueError(f"iwr.robot_samples: expected one of {list(ROBOT_SAMPLES)}, got {self.robot_samples!r}")
        if self.updates_per_step < 1:
            raise ValueError(f"iwr.updates_per_step: expected a positive integer, got {self.updates_per_step}")


def class_masses(intervention_share: float, counts: dict[int, int], others=(DEMO, ROBOT)) -> dict[int, float]:
    """``intervention_share`` on the intervention class; the rest over ``others`` by their counts."""
    rest = sum(counts.get(label, 0) for label in others)
    masses = {label: (1.0 - intervention_share) * counts.get(label, 0) / rest for label in others} if rest else {}
    masses[INTERVENTION] = intervention_share
    return masses


@register("iwr", label="IWR", colour="#000000")
class IWR(BCLearner):
    """Routing: corrections to the data at once; the episode's robot steps held in :attr:`episode_robot`."""

    Config = IWRConfig

    def __init__(self, spec: LearnerSpec, config):
        super().__init__(spec, config)
        self.episode_robot: list[list] = []  # [observation, action, label] of this episode's robot steps

    def route(self, transition: Transition) -> None:
        if transition.episode_step == 0:
            self.end_episode(success=False)  # whatever is still held belongs to an episode that failed
            self.start_episode()
        if transition.intervening:
            self.on_intervention(transition)
            self.data.add(transition.observation, transition.executed_action, INTERVENTION)
        else:
            self.episode_robot.append([transition.observation, transition.executed_action, ROBOT])
        if transition.terminated:  # the tasks end early only on success
            self.end_episode(success=True)

    def start_episode(self) -> None:
        """A new episode begins (SIRIUS applies its memory bound here)."""

    def on_intervention(self, transition: Transition) -> None:
        """A takeover step arrives (SIRIUS relabels the steps before an onset)."""

    def end_episode(self, success: bool) -> None:
        """Commit the held robot steps if the episode succeeded (or every episode's, with ``robot_samples: all``)."""
        if success or self.config.robot_samples == "all":
            for observation, action, label in self.episode_robot:
                self.data.add(observation, action, label)
        self.episode_robot = []

    def minibatch(self) -> dict:
        masses = class_masses(self.config.intervention_share, self.data.counts())
        return self.data.sample_by_class(self.rng, self.spec.bc.batch_size, masses)

    def state(self) -> dict:
        return {**super().state(), "episode_robot": [list(entry) for entry in self.episode_robot]}

    def load_state(self, state: dict) -> None:
        super().load_state(state)
        self.episode_robot = [list(entry) for entry in state["episode_robot"]]
