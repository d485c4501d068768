"""Train an RLPD expert: SAC from demonstrations with symmetric sampling, resumable.

The expert trainer is the shared interactive loop (``runs/loop.py``) with
nobody intervening and :class:`RLPDLearner` learning; this module adds only
what differs: the warm start, the evaluation schedule and the records.

Loop: optionally behaviour-clone the actor on the demos first
(``bc_warmstart_steps``, keeping the clone that plays best on the selection
episodes when ``bc_select_every`` is set); act with the stochastic policy (after
``random_steps`` uniform actions), store the transition online, and from
``start_training`` on call the fused ``update`` once per env step on a
``utd_ratio * batch_size`` symmetric batch.  For the first
``critic_warmup_steps`` of those the actor stays frozen, so that a
behaviour-cloned actor is not dragged away from the demos by a critic that has
not yet learned anything.

At the first episode boundary at or past each multiple of ``eval_every``, the
deterministic policy plays the fixed seeded evaluation episodes. A row goes to
``eval.csv``, the policy is saved as ``checkpoints/step_<n>.msgpack``, and the
whole training state (agent, optimiser, buffer, RNGs, counters) goes to
``state.pkl``. Each file is written under a temporary name and renamed. A run
started again with the same output folder continues from ``state.pkl`` and
reaches the same numbers as a run that was never interrupted
(``tests/test_expert_training.py`` checks this).

Episode ``i`` of training resets with seed ``TRAIN_SEED_BASE + seed * 1_000_003 + i``;
evaluation episode ``j`` with ``eval_seed + j``, the same for every checkpoint;
the selected checkpoints are then measured again on held-out test episodes
``test_seed + j`` (:func:`measure_selection`), and those are the numbers that count.

While the curve rises (an evaluation or the recent training episodes reached
``rise_from``, no evaluation yet passed 70 %), evaluations come every ``rise_eval_every`` steps instead of ``eval_every``, so
that a checkpoint near 60 % exists for pi_h even when the curve is steep.
"""

from __future__ import annotations

import dataclasses
import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import jax
import numpy as np

from ..agents.sac import SACAgent, SACConfig
from ..algorithms.base import LearnerSpec, SACLearner
from ..config import job_from_settings
from ..data.demos import TransitionDataset
from ..data.expert_eval import TRAINED, write_eval_table
from ..data.replay import ReplayBuffer
from ..envs.tasks import EnvConfig
from ..errors import InputError
from ..fileio import atomic_write_bytes, atomic_write_csv
from ..runs.checkpoint import checkpoint_bytes
from ..runs.evaluation import evaluate
from ..runs.loop import InteractiveLoop
from .cloning import bc_warmstart
from .distill import DistillConfig

# Training episode i resets with TRAIN_SEED_BASE + seed * 1_000_003 + i: far from
# the demos' seeds (demos.seed + i), the evaluation seeds (eval_seed + j) and the
# test seeds (test_seed + j), so the policy never trains on an episode it is
# scored on, nor replays the demos' own initial states.
TRAIN_SEED_BASE = 10_000_000


@dataclass(frozen=True)
class ExpertConfig:
    """``experts:`` block.  Defaults follow RLPD and the paper's Table 4 (``sac``)."""

    total_steps: int = 100_000
    random_steps: int = 0  # uniform random actions first (demos make them unnecessary)
    start_training: int = 1_000  # env steps before the first update
    eval_every: int = 5_000
    eval_episodes: int = 50
    eval_seed: int = 100_000  # evaluation episode j resets with eval_seed + j
    rise_eval_every: int | None = None  # shorter spacing while the curve rises (see rise_from)
    rise_from: float = 0.2  # "rising": an evaluation or the recent training episodes reached this success
    test_episodes: int = 100  # held-out episodes on which the selected pi* and pi_h are measured again
    test_seed: int = 200_000  # test episode j resets with test_seed + j (disjoint from the evaluation seeds)
    replay_capacity: int = 1_000_000
    bc_warmstart_steps: int = 0  # behaviour-cloning steps of the actor on the demos before RL (0: off)
    bc_lr: float = 3e-4  # Adam learning rate of the warm start (its own: sac.actor_lr may be lower for fine-tuning)
    # Every bc_select_every warm-start steps (0: never) the clone plays bc_select_episodes seeded episodes
    # (bc_select_seed + j, disjoint from the evaluation and test seeds) and the warm start ends with the
    # best of those clones, as robomimic keeps its best rollout checkpoint: a clone's success swings
    # between nearby steps (and, for one seed, between machines: docs/expert_recipes.md, Square R10b)
    bc_select_every: int = 0
    bc_select_episodes: int = 20
    bc_select_seed: int = 150_000
    critic_warmup_steps: int = 0  # env steps after start_training with critic-only updates (actor frozen)
    # pi_h's candidates (the checkpoints inside the band on the evaluation seeds) each play pi_h_select_episodes
    # more episodes (pi_h_select_seed + j) and pi_h is chosen on the pooled rate: on 50 episodes a 58 %
    # checkpoint can play 48 % on the test seeds (Square, R10b); 0: chosen on the evaluation seeds alone
    pi_h_select_episodes: int = 0
    pi_h_select_seed: int = 250_000
    distill: DistillConfig = field(default_factory=DistillConfig)  # after training: one actor from the best few
    log_every: int = 1_000
    seed: int = 0
    sac: SACConfig = field(default_factory=SACConfig)

    def __post_init__(self) -> None:
        for name in ("total_steps", "eval_every", "eval_episodes", "test_episodes", "replay_capacity", "log_every",
                     "bc_select_episodes"):
            if getattr(self, name) < 1:
                raise ValueError(f"experts.{name}: expected a positive integer, got {getattr(self, name)}")
        for name in ("random_steps", "start_training", "bc_warmstart_steps", "critic_warmup_steps", "bc_select_every",
                     "pi_h_select_episodes"):
            if getattr(self, name) < 0:
                raise ValueError(f"experts.{name}: expected a non-negative integer, got {getattr(self, name)}")
        if self.bc_select_every > self.bc_warmstart_steps:
            raise ValueError(f"experts.bc_select_every: expected at most bc_warmstart_steps "
                             f"({self.bc_warmstart_steps}), got {self.bc_select_every}")
        if self.rise_eval_every is not None and not 1 <= self.rise_eval_every <= self.eval_every:
            raise ValueError(f"experts.rise_eval_every: expected 1..eval_every ({self.eval_every}) or null, "
                             f"got {self.rise_eval_every}")
        self.check_seed_ranges()

    def check_seed_ranges(self) -> None:
        """Every set of seeded episodes in use (evaluation, test, the clone's selection, pi_h's selection, the
        distillation's collection) is disjoint from each one before it: no policy is scored on an episode that
        chose or taught it."""
        in_use = [  # field, what its episodes are called, first seed, count, whether the step runs
            ("eval_seed", "evaluation", self.eval_seed, self.eval_episodes, True),
            ("test_seed", "test", self.test_seed, self.test_episodes, True),
            ("bc_select_seed", "selection", self.bc_select_seed, self.bc_select_episodes, self.bc_select_every > 0),
            ("pi_h_select_seed", "pi_h's selection", self.pi_h_select_seed, self.pi_h_select_episodes,
             self.pi_h_select_episodes > 0),
            ("distill.seed", "collection", self.distill.seed, self.distill.episodes, self.distill.teachers > 0),
        ]
        earlier = []
        for field_name, label, first, count, used in in_use:
            if not used:
                continue
            for other, other_first, other_count in earlier:
                if seed_ranges_overlap(first, count, other_first, other_count):
                    raise ValueError(f"experts.{field_name}: {label} episodes {first}.. overlap the {other} episodes "
                                     f"{other_first}..{other_first + other_count - 1}")
            earlier.append((label, first, count))


def seed_ranges_overlap(first_a: int, count_a: int, first_b: int, count_b: int) -> bool:
    """Whether episodes first_a.. (count_a of them) and first_b.. (count_b) share a seed."""
    return first_a < first_b + count_b and first_b < first_a + count_a


# -- small pieces ------------------------------------------------------------------


def settings_compatible(saved, current: dict, defaults: dict) -> bool:
    """Whether a saved run's settings equal ``current``.

    A field the saved run does not know (added to the code since) matches when
    its current value is its default: the saved run behaved as the default does,
    provided new fields default to the old behaviour.
    """
    if not isinstance(saved, dict):
        return False
    for name, value in current.items():
        if name not in saved:
            if value != defaults.get(name):
                return False
        elif isinstance(value, dict) and isinstance(saved[name], dict):
            if not settings_compatible(saved[name], value, defaults.get(name, {})):
                return False
        elif saved[name] != value:
            return False
    return set(saved) <= set(current)


# -- the learner: RLPD from demos ------------------------------------------------------


class RLPDLearner(SACLearner):
    """SAC with symmetric sampling of demos and online data (RLPD), with the expert recipe's two extras:
    uniform random actions for the first ``random_steps``, and the actor frozen for
    ``critic_warmup_steps`` after ``start_training`` (so a behaviour-cloned actor is not dragged away
    by a critic that has not learned anything yet)."""

    def __init__(self, spec: LearnerSpec, config: ExpertConfig):
        super().__init__(spec, config)
        # One generator for the warm start, the random actions and the minibatches, seeded by the seed
        # alone, drawn in a fixed order: an expert retrains to the numbers the shipped experts were
        # trained to (benchmarks/point_mass_identity.py checks that a restructuring keeps this).
        self.rng = np.random.default_rng(spec.seed)
        self.acted = 0

    def act(self, observation: np.ndarray) -> np.ndarray:
        self.acted += 1
        if self.acted <= self.config.random_steps:
            return self.rng.uniform(-1, 1, size=self.spec.action_dim).astype(np.float32)
        return super().act(observation)

    def update_actor(self, env_step: int) -> bool:
        return env_step >= self.config.start_training + self.config.critic_warmup_steps

    def state(self) -> dict:
        return {**super().state(), "acted": self.acted}

    def load_state(self, state: dict) -> None:
        super().load_state(state)
        self.acted = int(state["acted"])


# -- the trainer ---------------------------------------------------------------------


class ExpertTrainer(InteractiveLoop):
    """One expert's training run on the shared loop (``runs/loop.py``), writing into ``out_dir``; resumable.

    What differs from a learning run: nobody intervenes; evaluation comes at
    episode boundaries, on the rise schedule, in the training env itself; each
    evaluation saves a policy checkpoint and a row of ``eval.csv``; the budget
    ends at the first episode boundary past ``total_steps``; and a resume may
    grow the budget.
    """

    SEED_BASE = TRAIN_SEED_BASE
    ends_mid_episode = False
    log_steps = False

    def __init__(self, env, demos: TransitionDataset, config: ExpertConfig, out_dir: str | Path, log: Callable = print):
        obs_dim = env.observation_space.shape[0]
        action_dim = env.action_space.shape[0]
        if demos.observations.shape[1] != obs_dim or demos.actions.shape[1] != action_dim:
            raise InputError(
                f"demos: observations/actions are {demos.observations.shape[1]}-D/{demos.actions.shape[1]}-D, "
                f"the environment's {obs_dim}-D/{action_dim}-D (made with another env.action_mode?)"
            )
        spec = LearnerSpec(obs_dim=obs_dim, action_dim=action_dim, demos=demos, seed=config.seed, sac=config.sac,
                           replay_capacity=config.replay_capacity, start_training=config.start_training)
        super().__init__(env, env, RLPDLearner(spec, config), None, config, out_dir, seed=config.seed,
                         record={"settings": self._resumable_settings(config)}, log=log)
        self.next_eval = 0  # evaluate the untrained policy first: the curve starts at step 0
        self.bc_done = False
        self._window_updates_from = 0

    # -- what the trainer's callers and tests look at ---------------------------------------

    @property
    def agent(self) -> SACAgent:
        return self.algorithm.agent

    @property
    def online(self) -> ReplayBuffer:
        return self.algorithm.replay

    @property
    def rng(self) -> np.random.Generator:
        return self.algorithm.rng

    @property
    def eval_rows(self) -> list[dict]:
        return self.rows

    @eval_rows.setter
    def eval_rows(self, rows: list[dict]) -> None:
        self.rows = rows

    @property
    def recent(self):
        return self.recent_success

    # -- settings and state -----------------------------------------------------------

    @staticmethod
    def _resumable_settings(config: ExpertConfig) -> dict:
        """The settings a resume must share with the saved run (the budget may grow)."""
        settings = dataclasses.asdict(config)
        settings.pop("total_steps")
        for after_training in ("distill", "pi_h_select_episodes", "pi_h_select_seed"):
            settings.pop(after_training)  # they act on the finished run's checkpoints
        return settings

    def check_settings(self, saved) -> None:
        defaults = self._resumable_settings(ExpertConfig())
        current = self.record["settings"]
        if not settings_compatible(saved, current, defaults):
            raise InputError(
                f"{self.state_path}: holds a run with other experts settings than these (only total_steps may "
                f"change between a run and its resume); move the folder away to start afresh. "
                f"Saved: {saved}; now: {current}"
            )

    def extra_state(self) -> dict:
        return {"next_eval": self.next_eval, "bc_done": self.bc_done}

    def load_extra_state(self, state: dict) -> None:
        self.next_eval = state["next_eval"]
        self.bc_done = state["bc_done"]

    def prepare(self) -> None:
        if not self.bc_done:
            config = self.config
            def score(agent):
                return evaluate(agent, self.env, config.bc_select_episodes, config.bc_select_seed)["success_rate"]

            self.algorithm.agent, selection = bc_warmstart(
                self.agent, self.algorithm.offline, config.bc_warmstart_steps, config.sac.batch_size, config.bc_lr,
                self.rng, self.log, select_every=config.bc_select_every, score=score)
            if selection:
                atomic_write_csv(self.out_dir / "bc_selection.csv", selection, ("bc_step", "success_rate"))
            self.bc_done = True

    # -- evaluation: at episode boundaries, on the rise schedule ----------------------------

    def evaluation_due(self, episode_over: bool) -> bool:
        if not episode_over:
            return False
        last = self.rows[-1]["step"] if self.rows else None
        finished = self.step >= self.config.total_steps
        return self.step >= self._next_evaluation() or (finished and last != self.step)

    def record_evaluation(self) -> None:
        result = evaluate(self.agent, self.env, self.config.eval_episodes, self.config.eval_seed)
        self.save_policy()
        row = {"step": self.step, **result, "wall_s": round(self.timer.elapsed, 2), "kind": TRAINED}
        self.rows.append(row)
        self.write_eval_csv()
        # the next multiple of the spacing, so that curves of different runs share their x values
        spacing = self._eval_spacing()
        self.next_eval = (self.step // spacing + 1) * spacing
        self.log(
            f"[eval] step {self.step}: success {result['success_rate']:.1%} over {self.config.eval_episodes} "
            f"episodes, Q(s0, pi(s0)) {result['q_mean']:.3f}, Q bias {result['q_bias']:+.3f} "
            f"(mean |error| {result['q_abs_error']:.3f}), episode length {result['episode_length']:.0f}"
        )

    def _next_evaluation(self) -> int:
        """The step of the next evaluation: the scheduled one, or sooner if a rise has begun since."""
        if not self.rows:
            return self.next_eval
        spacing = self._eval_spacing()
        return min(self.next_eval, (self.rows[-1]["step"] // spacing + 1) * spacing)

    def _eval_spacing(self) -> int:
        """``rise_eval_every`` while the curve rises, else ``eval_every``.

        The rise starts when an evaluation, or the recent training episodes
        (whose stochastic policy tends to succeed first), reach ``rise_from``:
        with a BC term a curve can go from 0 to 100 % between two evaluations
        ``eval_every`` apart.  It ends when an evaluation passes 70 %.
        """
        rates = [row["success_rate"] for row in self.rows]
        recent = self.recent_success
        training = float(np.mean(recent)) if len(recent) == recent.maxlen else 0.0
        started = training >= self.config.rise_from or any(rate >= self.config.rise_from for rate in rates)
        rising = started and not any(rate > 0.7 for rate in rates)
        if rising and self.config.rise_eval_every is not None:
            return self.config.rise_eval_every
        return self.config.eval_every

    # -- records ----------------------------------------------------------------------

    def save_policy(self) -> Path:
        path = self.out_dir / "checkpoints" / f"step_{self.step}.msgpack"
        path.parent.mkdir(parents=True, exist_ok=True)
        atomic_write_bytes(path, checkpoint_bytes(self.agent))
        return path

    def write_eval_csv(self) -> None:
        write_eval_table(self.out_dir, self.rows)

    def progress_line(self, window_start: float, window_steps: int, info: dict) -> None:
        seconds = max(time.perf_counter() - window_start, 1e-9)
        updating = max(0, min(window_steps, self.step - self.config.start_training + 1))
        recent = self.recent_success
        q = (
            f", Q mean {float(info['q_mean']):.3f} max {float(info['q_max']):.3f}, "
            f"temperature {float(info['temperature']):.4f}"
            if info else ""
        )
        self.log(
            f"[train] step {self.step}/{self.config.total_steps}: recent success "
            f"{np.mean(recent) if recent else 0:.0%} ({len(recent)} episodes), "
            f"{window_steps / seconds:.1f} env steps/s, "
            f"{updating * self.config.sac.utd_ratio / seconds:.1f} critic updates/s{q}"
        )

    def finish(self) -> list[dict]:
        self.save_state()
        # Written again even when nothing was trained: a job rerun over a complete state.pkl (Snakemake's
        # --forcerun deletes eval.csv, not state.pkl) must still leave its outputs.
        self.write_eval_csv()
        jax.block_until_ready(self.agent.actor.params)
        return self.rows


# -- selection ----------------------------------------------------------------------------

PI_H_BAND = (0.5, 0.7)  # pi_h succeeds about 60 % of the time: good enough to help, bad enough to need help


def closest_to_middle(rates: dict[int, float], band: tuple[float, float]) -> tuple[int, bool]:
    """The step whose rate is closest to the middle of ``band``, among those inside it where any is (the earliest
    among equally close ones), and whether it is inside."""
    low, high = band
    inside = [step for step, rate in rates.items() if low <= rate <= high]
    middle = (low + high) / 2
    return min(inside or list(rates), key=lambda step: (abs(rates[step] - middle), step)), bool(inside)


def select_checkpoints(eval_rows: list[dict], band: tuple[float, float] = PI_H_BAND) -> dict:
    """pi* = the best checkpoint (latest among ties); pi_h = the one closest to the band's middle.

    pi_h is taken inside ``band`` where a checkpoint falls in it (the earliest
    among equally close ones); otherwise the closest overall, and the record
    says so.  Both are chosen on the evaluation seeds; :func:`measure_selection`
    then measures them on the held-out test seeds.
    """
    if not eval_rows:
        raise ValueError("select: no evaluated checkpoints")
    best = max(eval_rows, key=lambda row: (row["success_rate"], row["step"]))
    low, high = band
    middle = (low + high) / 2
    step, in_band = closest_to_middle({int(row["step"]): row["success_rate"] for row in eval_rows}, band)
    human = next(row for row in eval_rows if int(row["step"]) == step)
    if in_band:
        note = f"checkpoint closest to {middle:.0%} success among those in [{low}, {high}]"
    else:
        note = f"no checkpoint had success in [{low}, {high}]; took the closest to {middle}"

    def entry(row):
        return {
            "step": int(row["step"]),
            "checkpoint": f"checkpoints/step_{int(row['step'])}.msgpack",
            "eval_success_rate": float(row["success_rate"]),
        }

    return {"pi_star": entry(best), "pi_h": {**entry(human), "in_band": bool(in_band), "note": note}}


def remeasure_pi_h(selection: dict, eval_rows: list[dict], load_agent: Callable[[str], SACAgent], env,
                   config: ExpertConfig, band: tuple[float, float] = PI_H_BAND, log: Callable = print) -> dict:
    """``selection`` with pi_h chosen again on more episodes (``config.pi_h_select_episodes``; 0: unchanged).

    Every checkpoint inside ``band`` on the evaluation seeds plays the pi_h selection episodes; pi_h is the one
    whose success pooled over both sets of episodes is closest to the band's middle, among those whose pooled
    success is inside the band (else among all of them; the earliest among equally close ones).
    """
    low, high = band
    candidates = [row for row in eval_rows if low <= row["success_rate"] <= high]
    if config.pi_h_select_episodes == 0 or not candidates:
        return selection
    middle, n_eval, n_more = (low + high) / 2, config.eval_episodes, config.pi_h_select_episodes
    pooled = {}
    for row in candidates:
        step = int(row["step"])
        more = evaluate(load_agent(f"checkpoints/step_{step}.msgpack"), env, n_more,
                        config.pi_h_select_seed)["success_rate"]
        pooled[step] = (row["success_rate"] * n_eval + more * n_more) / (n_eval + n_more)
        log(f"[select] pi_h candidate step {step}: {row['success_rate']:.1%} on the evaluation seeds, {more:.1%} on "
            f"{n_more} more; pooled {pooled[step]:.1%}")
    chosen, inside = closest_to_middle(pooled, band)
    rate = next(row["success_rate"] for row in candidates if int(row["step"]) == chosen)
    note = (f"of the checkpoints in [{low}, {high}] on the evaluation seeds, the one closest to {middle:.0%} over "
            f"those and {n_more} more episodes (seeds {config.pi_h_select_seed}..)")
    if not inside:
        note += f"; none stayed inside [{low}, {high}] over the pooled episodes"
    return {**selection, "pi_h": {
        "step": chosen, "checkpoint": f"checkpoints/step_{chosen}.msgpack", "eval_success_rate": float(rate),
        "pooled_success_rate": float(pooled[chosen]), "pooled_episodes": n_eval + n_more, "in_band": inside,
        "note": note,
    }}


def measure_selection(selection: dict, load_agent: Callable[[str], SACAgent], env, config: ExpertConfig,
                      log: Callable = print) -> dict:
    """``selection`` with pi* and pi_h measured again on the ``test_episodes`` held-out test seeds."""
    measured = dict(selection)
    for role in ("pi_star", "pi_h"):
        result = evaluate(load_agent(selection[role]["checkpoint"]), env, config.test_episodes, config.test_seed)
        measured[role] = {
            **selection[role],
            "test_success_rate": result["success_rate"],
            "test_episodes": config.test_episodes,
            "test_seeds": [config.test_seed, config.test_seed + config.test_episodes - 1],
            "test_q_bias": result["q_bias"],
            "test_q_abs_error": result["q_abs_error"],
        }
        log(f"[test] {role} (step {selection[role]['step']}): {result['success_rate']:.1%} over "
            f"{config.test_episodes} held-out episodes (evaluation seeds: {selection[role]['eval_success_rate']:.1%}), "
            f"Q bias {result['q_bias']:+.3f}")
    return measured


def write_selection(out_dir: str | Path, selection: dict) -> dict:
    path = Path(out_dir) / "selected.json"
    atomic_write_bytes(path, (json.dumps(selection, indent=2) + "\n").encode())
    return selection


@dataclass(frozen=True)
class ExpertJob:
    """What one ``steerbench train-expert`` call needs."""

    env: EnvConfig
    experts: ExpertConfig


def expert_job_from_settings(settings, where: str = "--settings") -> ExpertJob:
    return job_from_settings(ExpertJob, settings, where)
