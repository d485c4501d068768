"""The synthetic human panel: simulated participants who supervise a policy the way people do.

The paper's human intervention data are not released, so this is the
embedded default source of "human" data.  Everything it produces carries the
source label ``synthetic panel``; it is a stand-in to exercise the analyses
and the fitting, not evidence about people.

It is deliberately a *different model family* from every gate in
:mod:`steerbench.humans.gates` (which all read V* or Q*), so that fitting a gate
to panel data is a test and not a round trip.  A participant:

- **sees the scene, not V***: its sense of progress is built from what a
  person watching can judge (:class:`TaskView`): how far the gripper is from
  the object, whether it holds it (near and closed), how high the object is,
  how far it is from the goal (bin, peg);
- **perceives it noisily and late**: Gaussian noise, a low-pass filter
  (``perception_smoothing``) and a reaction delay (it acts on what it saw
  ``reaction_delay`` steps ago);
- **has patience**: it takes over once its perceived progress has not beaten
  its best by ``min_improvement`` for more than ``patience`` steps, or at once after a
  perceived drop of ``drop_tolerance`` (the object falls, the arm wanders off);
- **lapses**: now and then it looks away for ``lapse_steps`` steps;
- **corrects through a noisy device**: the operator policy (pi_h, the 50-70 %
  checkpoint, by default) seen through a SpaceMouse-like filter: noise,
  smoothing and per-axis saturation, the gripper as a button (open/closed);
- **sometimes steers to its own solution** (Section 4.3): with ``style_prob``
  per takeover it pushes the hand off toward its preferred side by
  ``style_offset`` for the first ``hold_min`` steps of the correction;
- **hands back** once its correction has raised perceived progress by
  ``handback_gain`` (and it has held at least ``hold_min`` steps), or when it
  tires of correcting: after a limit drawn per takeover between ``hold_min``
  and ``hold_max`` steps.

The protocol follows the paper's data collection (Section 4.1, B.2.1):
participants watch the learner at several stages of learning (the expert
run's checkpoints, until the learning algorithms exist), from a fixed initial
pose, acting in the expert's action space (4-D position actions for the lite
Lift and Can experts, as in the study).
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import jax
import numpy as np
import pandas as pd

from ..envs.tasks import ManipulationEnv
from .episodes import supervised_episode
from ..runs.mixture import Decision, RolloutMixture

SOURCE = "synthetic panel"


# -- what a person sees --------------------------------------------------------


@dataclass(frozen=True)
class TaskView:
    """Visible progress of a task from the flattened observation and where the goal is.

    Observation layout (``envs.tasks``): eef position 0:3, eef quaternion 3:7,
    gripper finger positions 7:9, then robosuite's object state, whose order
    differs by task (:data:`OBJECT_LAYOUT`): Lift's is the cube's position,
    quaternion, then the gripper-to-cube vector; Can's and Square's start with
    the object-to-gripper vector and quaternion, then the object's position.
    """

    task: str
    start_height: float  # the object's height at the start of the episode
    goal: np.ndarray | None  # the bin (Can) or peg (Square) position; None for Lift

    # Where, within the object state, the object's position and the object-gripper vector start.
    OBJECT_LAYOUT = {"lift": (0, 7), "can": (7, 0), "square": (7, 0)}
    CLOSED_WIDTH = 0.065  # finger gap (m) below which the gripper looks closed (open: 0.08; on a can: 0.05)
    REACH_SCALE = 0.3  # metres: beyond this the gripper is "far" from the object
    LIFT_SCALE = 0.05  # metres of height that count as fully lifted
    GOAL_SCALE = 0.4  # metres: beyond this the object is "far" from the goal

    @classmethod
    def from_env(cls, env: ManipulationEnv, observation: np.ndarray) -> "TaskView":
        sim_env = env.sim_env
        goal = None
        if env.task == "can":
            goal = np.array(sim_env.target_bin_placements[sim_env.object_id])
        elif env.task == "square":
            goal = np.array(sim_env.sim.data.body_xpos[sim_env.peg1_body_id])
        position_at, _ = cls.OBJECT_LAYOUT[env.task]
        return cls(env.task, float(observation[9 + position_at + 2]), goal)

    def features(self, observation: np.ndarray) -> dict[str, float]:
        obs = np.asarray(observation, dtype=np.float64)
        position_at, relative_at = self.OBJECT_LAYOUT[self.task]
        object_pos = obs[9 + position_at : 9 + position_at + 3]
        gripper_distance = float(np.linalg.norm(obs[9 + relative_at : 9 + relative_at + 3]))
        finger_gap = float(obs[7] - obs[8])
        holding = gripper_distance < 0.03 and finger_gap < self.CLOSED_WIDTH
        lifted = float(np.clip((object_pos[2] - self.start_height) / self.LIFT_SCALE, 0.0, 1.0))
        goal_distance = 0.0 if self.goal is None else float(np.linalg.norm(object_pos[:2] - self.goal[:2]))
        return {"gripper_distance": gripper_distance, "holding": float(holding), "lifted": lifted, "goal_distance": goal_distance}

    def progress(self, observation: np.ndarray) -> float:
        """A person's sense of how far along the task is, in [0, 1]."""
        f = self.features(observation)
        reach = 1.0 - min(f["gripper_distance"], self.REACH_SCALE) / self.REACH_SCALE
        if self.goal is None:
            return 0.4 * reach + 0.2 * f["holding"] + 0.4 * f["lifted"] * f["holding"]
        placed = 1.0 - min(f["goal_distance"], self.GOAL_SCALE) / self.GOAL_SCALE
        carrying = max(f["holding"], float(f["goal_distance"] < 0.05))
        return 0.3 * reach + 0.15 * f["holding"] + 0.15 * f["lifted"] * f["holding"] + 0.4 * placed * carrying


# -- one participant ---------------------------------------------------------------


@dataclass(frozen=True)
class Participant:
    """One simulated person's traits (drawn from :class:`PanelConfig.population`)."""

    name: str
    reaction_delay: int = 3  # steps between seeing and acting
    perception_noise: float = 0.03  # std of the noise on perceived progress
    perception_smoothing: float = 0.5  # weight of the newest glimpse in the running estimate (1: no lag)
    patience: int = 15  # steps without visible improvement before taking over
    min_improvement: float = 0.02  # gain over the best so far that counts as improvement
    drop_tolerance: float = 0.1  # a perceived drop this large triggers a takeover at once
    lapse_rate: float = 0.01  # per-step probability of looking away
    lapse_steps: int = 10  # how long a lapse lasts
    hold_min: int = 6  # shortest correction
    hold_max: int = 30  # longest correction (each takeover's limit is drawn between hold_min and this)
    handback_gain: float = 0.15  # perceived progress the correction must add before handing back
    operator_noise: float = 0.1  # std of the hand's noise on the device, action units
    saturation: float = 0.8  # the device's per-axis limit on position commands
    device_smoothing: float = 0.4  # weight of the previous command (SpaceMouse inertia)
    style_prob: float = 0.2  # chance per takeover of steering to its own solution
    style_offset: float = 0.3  # how hard it steers there, action units
    seed: int = 0


class ParticipantSupervisor:
    """A :class:`Participant` watching one episode: a :class:`~steerbench.runs.mixture.Supervisor`."""

    def __init__(self, participant: Participant, operator, view_for_episode):
        self.p = participant
        self.operator = operator  # observation batch -> action batch (pi_h)
        self.view_for_episode = view_for_episode  # observation -> TaskView, at each reset
        self.style_direction = np.array([0.0, 1.0, 0.0])
        self.reset(0)

    def reset(self, seed: int) -> None:
        self.rng = np.random.default_rng([self.p.seed, seed])
        angle = self.rng.uniform(0, 2 * np.pi) if self.p.seed else 0.0
        self.style_direction = np.array([np.cos(angle), np.sin(angle), 0.0])
        self.view: TaskView | None = None
        self.estimate: float | None = None
        self.seen: list[float] = []
        self.best = -np.inf
        self.stall = 0
        self.lapse_left = 0
        self.holding_for = 0  # steps into the current takeover (0: not intervening)
        self.onset_progress = 0.0
        self.hold_limit = self.p.hold_max  # this takeover's longest hold
        self.styled = False
        self.command: np.ndarray | None = None

    # perception -----------------------------------------------------------------
    def _perceive(self, observation: np.ndarray) -> float:
        if self.view is None:
            self.view = self.view_for_episode(observation)
        glimpse = self.view.progress(observation) + self.rng.normal(scale=self.p.perception_noise)
        w = self.p.perception_smoothing
        self.estimate = glimpse if self.estimate is None else w * glimpse + (1 - w) * self.estimate
        self.seen.append(self.estimate)
        return self.seen[max(0, len(self.seen) - 1 - self.p.reaction_delay)]  # what it reacts to now

    # correction -----------------------------------------------------------------
    def _correction(self, observation: np.ndarray, width: int) -> np.ndarray:
        target = np.asarray(self.operator(np.asarray(observation, np.float32)[None])[0], dtype=np.float64)
        target = target + self.rng.normal(scale=self.p.operator_noise, size=target.shape)
        if self.styled and self.holding_for <= self.p.hold_min:
            target[:3] += self.p.style_offset * self.style_direction
        if self.command is None:
            self.command = target
        else:
            s = self.p.device_smoothing
            self.command = s * self.command + (1 - s) * target
        action = self.command.copy()
        action[:-1] = np.clip(action[:-1], -self.p.saturation, self.p.saturation)
        action[-1] = 1.0 if action[-1] > 0 else -1.0  # the gripper is a button
        return action[:width].astype(np.float32)

    def decide(self, observation: np.ndarray, policy_action: np.ndarray) -> Decision:
        seen = self._perceive(observation)
        width = len(policy_action)
        if self.holding_for:
            gained = seen - self.onset_progress
            done = (gained >= self.p.handback_gain and self.holding_for >= self.p.hold_min) or self.holding_for >= self.hold_limit
            if not done:
                self.holding_for += 1
                return Decision(True, self._correction(observation, width))
            # Hand back and give the robot a fresh chance.
            self.holding_for, self.best, self.stall, self.command = 0, seen, 0, None
            return Decision(False)
        if seen > self.best + self.p.min_improvement:
            self.best, self.stall = seen, 0
        else:
            self.stall += 1
        if self.lapse_left > 0:
            self.lapse_left -= 1
            return Decision(False)
        if self.rng.random() < self.p.lapse_rate:
            self.lapse_left = self.p.lapse_steps
            return Decision(False)
        if self.stall > self.p.patience or self.best - seen > self.p.drop_tolerance:
            self.holding_for, self.onset_progress = 1, seen
            self.hold_limit = int(self.rng.integers(self.p.hold_min, self.p.hold_max + 1))
            self.styled = bool(self.rng.random() < self.p.style_prob)
            return Decision(True, self._correction(observation, width))
        return Decision(False)


# -- the panel -------------------------------------------------------------------

INTEGER_TRAITS = ("reaction_delay", "patience", "lapse_steps", "hold_min", "hold_max")


def _default_population() -> dict:
    return {
        "reaction_delay": [2, 6],
        "perception_noise": [0.005, 0.02],
        "perception_smoothing": [0.3, 0.8],
        "patience": [15, 40],
        "min_improvement": [0.01, 0.03],
        "drop_tolerance": [0.1, 0.2],
        "lapse_rate": [0.0, 0.03],
        "lapse_steps": [5, 15],
        "hold_min": [4, 10],
        "hold_max": [20, 45],
        "handback_gain": [0.08, 0.25],
        "operator_noise": [0.05, 0.2],
        "saturation": [0.6, 1.0],
        "device_smoothing": [0.2, 0.6],
        "style_prob": [0.0, 0.5],
        "style_offset": [0.2, 0.5],
    }


@dataclass(frozen=True)
class PanelConfig:
    """``humans.panel``: who is on the panel and what they watch."""

    participants: int = 4  # the paper's study had four
    seed: int = 0  # draws the participants' traits and seeds their episodes
    stages: int | None = 6  # learning stages (expert checkpoints) each participant supervises; null: all
    episodes_per_stage: int = 3
    fixed_init: bool = True  # the study fixed the initial poses
    max_steps: int | None = None  # cap on episode length (null: the task's horizon)
    operator: str = "pi_h"  # the corrective policy behind the device: pi_h or pi_star
    stochastic_learner: bool = True  # the learner samples its actions, as while training
    population: dict = field(default_factory=_default_population)  # trait: [low, high], drawn uniformly

    def __post_init__(self) -> None:
        if self.participants < 1:
            raise ValueError(f"panel.participants: expected at least 1, got {self.participants}")
        if self.operator not in ("pi_h", "pi_star"):
            raise ValueError(f"panel.operator: expected pi_h or pi_star, got {self.operator!r}")
        known = {f.name for f in dataclasses.fields(Participant)} - {"name", "seed"}
        for trait, bounds in self.population.items():
            if trait not in known:
                raise ValueError(f"panel.population: unknown trait {trait!r}; expected some of {sorted(known)}")
            if not (isinstance(bounds, (list, tuple)) and len(bounds) == 2 and bounds[0] <= bounds[1]):
                raise ValueError(f"panel.population.{trait}: expected [low, high] with low <= high, got {bounds!r}")

    def draw_participants(self) -> list[Participant]:
        rng = np.random.default_rng(self.seed)
        people = []
        for i in range(self.participants):
            traits = {}
            for trait, (low, high) in sorted(self.population.items()):
                value = rng.uniform(low, high)
                traits[trait] = int(round(value)) if trait in INTEGER_TRAITS else float(value)
            traits["hold_max"] = max(traits.get("hold_max", 30), traits.get("hold_min", 6))
            people.append(Participant(name=f"P{i + 1}", seed=int(rng.integers(1, 2**31)), **traits))
        return people


def pick_stages(stages: list[dict], count: int | None) -> list[dict]:
    """``count`` stages evenly spread over the list (ordered by step); all of them when count is None."""
    stages = sorted(stages, key=lambda s: s["step"])
    if count is None or count >= len(stages):
        return stages
    index = np.unique(np.round(np.linspace(0, len(stages) - 1, count)).astype(int))
    return [stages[i] for i in index]


def run_panel(bundle, config: PanelConfig, log=print) -> pd.DataFrame:
    """Every participant supervises every chosen stage for ``episodes_per_stage`` episodes; the log as a table."""
    env_config = bundle.env.replace(randomize_init=not config.fixed_init)
    env = ManipulationEnv(env_config)
    operator = bundle.pi_h if config.operator == "pi_h" else bundle.pi_star
    max_steps = min(config.max_steps or env.horizon, env.horizon)
    rows: list[dict] = []
    started = time.time()
    people = config.draw_participants()
    episodes_of = {person.name: 0 for person in people}
    for stage in pick_stages(bundle.stages(), config.stages):
        learner = bundle.load_stage(stage["checkpoint"])
        for index, person in enumerate(people):
            supervisor = ParticipantSupervisor(person, operator, lambda obs: TaskView.from_env(env, obs))
            mixture = RolloutMixture(supervisor)
            first_row = len(rows)
            for _ in range(config.episodes_per_stage):
                episode = episodes_of[person.name]
                episodes_of[person.name] += 1
                # Every participant sees its own rollouts of the learner (its own action samples).
                seed = int(np.random.SeedSequence([config.seed, stage["step"], index, episode]).generate_state(1)[0])
                policy = LearnerPolicy(learner, seed, config.stochastic_learner)
                steps, success = supervised_episode(env, policy, mixture, seed, max_steps)
                shared = {"participant": person.name, "episode": episode, "learner_step": int(stage["step"]),
                          "episode_success": success}
                rows.extend({**shared, **step} for step in steps)
            mine = rows[first_row:]
            log(
                f"[panel] {bundle.task} stage {stage['step']} ({stage['eval_success_rate']:.0%}) {person.name}: "
                f"{len(mine)} steps, {np.mean([r['intervening'] for r in mine]):.0%} intervening, "
                f"{len(rows) / max(time.time() - started, 1e-9):.0f} steps/s",
                flush=True,
            )
    env.close()
    table = pd.DataFrame(rows)
    table["task"] = bundle.task
    table["source"] = SOURCE
    return table


class LearnerPolicy:
    """A learning stage acting as it would while training: sampled actions, its key seeded per episode."""

    def __init__(self, agent, seed: int, stochastic: bool):
        self.agent = agent.replace(rng=jax.random.PRNGKey(seed))
        self.stochastic = stochastic

    def __call__(self, observation: np.ndarray) -> np.ndarray:
        if self.stochastic:
            actions, self.agent = self.agent.sample_actions(observation[None])
        else:
            actions = self.agent.eval_actions(observation[None])
        return np.asarray(actions)[0]
