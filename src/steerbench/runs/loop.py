"""The one interactive loop: act, let the human gate and act, route, update, evaluate, checkpoint.

Every learning algorithm runs through :class:`InteractiveLoop` unchanged:

1. the learner proposes an action (``algorithm.act``);
2. the supervisor (a simulated human, the synthetic panel, a person at a
   device, or nobody) may take over for a segment
   (:class:`~steerbench.runs.mixture.RolloutMixture`);
3. the environment runs the executed action and the algorithm routes the
   transition (``algorithm.route``);
4. the algorithm learns (``algorithm.update``: one jitted call per env step);
5. at every multiple of ``eval_every`` env steps (and at 0), the policy alone
   plays ``eval_episodes`` seeded episodes in a separate environment, so
   training episodes are never cut, and a metrics row is written.

State (agent, buffers, generators, counters, rows so far) is saved to
``state.pkl`` at the first episode boundary after each evaluation; a run
started again on the same folder continues from there and reaches the same
numbers as one never interrupted.  ``metrics.csv``, ``run.json``,
``takeovers.parquet``, ``final.msgpack`` (and the caller's ``end_tables``) are written only when the run is
complete (``progress.csv`` shows the rows while it runs), so a killed run
never leaves a half-written result that Snakemake could take as complete.

Training episode ``i`` of seed ``s`` resets with ``RUN_SEED_BASE + s * 1_000_003 + i``;
evaluation episode ``j`` with ``eval_seed + j``, the same for every run.
"""

from __future__ import annotations

import json
import pickle
import time
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import jax
import numpy as np
import pandas as pd

from ..errors import DivergedError, InputError
from ..data.interventions import write_interventions
from ..fileio import atomic_write_bytes, atomic_write_csv, atomic_write_text
from .mixture import Decision, MixedStep, RolloutMixture, Supervisor
from .checkpoint import checkpoint_bytes
from .evaluation import evaluate
from .learner import Learner, Transition

METRIC_COLUMNS = ("env_step", "success_rate", "eval_return", "interventions", "intervention_steps",
                  "intervention_rate", "train_episodes", "train_success", "wall_s")
TIMING_PARTS = ("env", "human", "act", "update", "evaluation", "bookkeeping")  # bookkeeping: all the rest
RUN_SEED_BASE = 20_000_000  # apart from the experts' training seeds (10_000_000 + ...) and every eval/test seed
RECENT_EPISODES = 20


@dataclass(frozen=True)
class RunConfig:
    """The loop's half of the ``runs:`` block for one task (its budget picked out): the schedule.

    The block's other half, what every learner shares (``start_training``,
    ``replay_capacity`` and the ``sac`` and ``bc`` cores), is
    :class:`steerbench.algorithms.base.LearnerSettings`; the loop never sees it
    (``settings_check.runs_block`` types the block as the two).
    """

    total_steps: int = 40_000  # env steps (the paper: about 40k in simulation)
    eval_every: int = 2_000
    eval_episodes: int = 20
    eval_seed: int = 300_000  # evaluation episode j resets with eval_seed + j (apart from the experts' seeds)
    rate_window: int = 1_000  # env steps over which intervention_rate is measured
    log_every: int = 1_000

    def __post_init__(self) -> None:
        for name in ("total_steps", "eval_every", "eval_episodes", "rate_window", "log_every"):
            if getattr(self, name) < 1:
                raise ValueError(f"runs.{name}: expected a positive integer, got {getattr(self, name)}")


def scalar_diagnostics(info: dict) -> dict[str, float]:
    """The scalar entries of an update's diagnostics (losses, entropy, temperature, ...), as floats."""
    values = jax.device_get(info)
    return {name: float(value) for name, value in values.items() if np.ndim(value) == 0}


class NoSupervisor:
    """Nobody watching: the learner acts alone (RLPD from demos, or a run without a human)."""

    def reset(self, seed: int) -> None:
        pass

    def decide(self, observation, policy_action) -> Decision:
        return Decision(False)


class StepTimer:
    """Seconds per part of the loop: each ``mark(part)`` charges the time since the last mark to ``part``."""

    def __init__(self, totals: dict | None = None):
        self.totals = dict(totals or {part: 0.0 for part in TIMING_PARTS})
        self._last = time.perf_counter()

    def mark(self, part: str) -> None:
        now = time.perf_counter()
        self.totals[part] += now - self._last
        self._last = now

    def restart(self) -> None:
        """Forget the time since the last mark (it belongs to nothing: a pause, a resume)."""
        self._last = time.perf_counter()

    @property
    def elapsed(self) -> float:
        return sum(self.totals.values())

    def split(self, steps: int) -> dict:
        """Milliseconds per env step per part, and each part's share of the loop's time."""
        total = max(self.elapsed, 1e-12)
        per_step = {f"{part}_ms": round(1000 * seconds / max(steps, 1), 4) for part, seconds in self.totals.items()}
        shares = {f"{part}_share": round(seconds / total, 4) for part, seconds in self.totals.items()}
        return {**per_step, **shares}


class InteractiveLoop:
    """One run of ``algorithm`` with ``supervisor`` in ``env``, writing into ``out_dir``; ``run()`` resumes.

    ``config`` is a :class:`RunConfig` or any settings with its schedule fields
    (``total_steps``, ``eval_every``, ``eval_episodes``, ``eval_seed``,
    ``log_every``).  A subclass changes the schedule and the records through
    the hooks below (the expert trainer, ``experts/train.py``, is one).
    """

    SEED_BASE = RUN_SEED_BASE  # training episode i of seed s resets with SEED_BASE + s * 1_000_003 + i
    ends_mid_episode = True  # the budget ends at exactly total_steps (else at the next episode boundary)
    log_steps = True  # keep every step for the takeover log

    def __init__(self, env, eval_env, algorithm: Learner, supervisor: Supervisor | None, config,
                 out_dir: str | Path, seed: int = 0, record: dict | None = None, source: str = "simulated human: unnamed",
                 participant: str = "simulated",
                 log: Callable = print, end_tables: Callable | None = None, on_step: Callable | None = None):
        self.env, self.eval_env = env, eval_env
        self.algorithm = algorithm
        self.mixture = RolloutMixture(supervisor or NoSupervisor())
        self.config = config
        self.out_dir = Path(out_dir)
        self.seed = seed
        self.record = dict(record or {})  # what run.json says about this run besides the results
        self.source = source  # the takeover log's provenance ("simulated human: stagnation", ...)
        self.participant = participant  # who intervened: the human model's name, or the panel participant's
        self.log = log
        # end_tables(takeover_log, final_policy) -> {file name: DataFrame}: small tables made from the
        # complete run (the takeover points of analysis/takeover_points.py), written before metrics.csv
        self.end_tables = end_tables
        # on_step(): after every training env step; a person in the loop paces it to real time there
        self.on_step = on_step
        self.step = 0
        self.episode = 0
        self.takeovers = 0
        self.intervention_steps = 0
        self.recent_flags: deque = deque(maxlen=getattr(config, "rate_window", 1_000))
        self.recent_success: deque = deque(maxlen=RECENT_EPISODES)
        self.rows: list[dict] = []
        self.diagnostics: list[dict] = []  # the learner's update diagnostics at every progress line
        self.log_columns: dict[str, list] = {name: [] for name in
                                             ("episode", "t", "observation", "policy_action", "executed_action",
                                              "intervening", "learner_step", "episode_success")}
        self.timer = StepTimer()

    # -- state on disk -----------------------------------------------------------------

    @property
    def state_path(self) -> Path:
        return self.out_dir / "state.pkl"

    def _supervisor_identity(self) -> dict:
        """Who supervises (the takeover log's source and participant): a resume must not change it."""
        return {"source": self.source, "participant": self.participant}

    def _counters(self) -> dict:
        return {name: getattr(self, name) for name in ("step", "episode", "takeovers", "intervention_steps",
                                                       "rows", "diagnostics", "log_columns")}

    def save_state(self) -> None:
        self.check_finite_parameters()  # never overwrite a good checkpoint with a diverged one
        state = {**self._counters(), "recent_flags": list(self.recent_flags),
                 "recent_success": list(self.recent_success), "timing": self.timer.totals,
                 "algorithm": self.algorithm.state(), "settings": self.record.get("settings"),
                 "supervisor": self._supervisor_identity(), "extra": self.extra_state()}
        atomic_write_bytes(self.state_path, pickle.dumps(state))

    def load_state(self) -> bool:
        if not self.state_path.is_file():
            return False
        try:
            state = pickle.loads(self.state_path.read_bytes())
        except (pickle.UnpicklingError, EOFError) as error:
            raise InputError(f"{self.state_path}: unreadable resume state ({error}); delete it to start afresh") from None
        if not isinstance(state, dict) or "algorithm" not in state:
            raise InputError(f"{self.state_path}: saved by an older version of this loop; delete it to start afresh")
        self.check_settings(state.get("settings"))
        saved_supervisor = state.get("supervisor")  # absent in states saved before it was recorded
        if saved_supervisor is not None and saved_supervisor != self._supervisor_identity():
            raise InputError(f"{self.state_path}: holds a run supervised by {saved_supervisor}, not by "
                             f"{self._supervisor_identity()}; resume it with the same human (and participant), or "
                             "move the folder away to start afresh")
        for name, value in state.items():
            if name in self._counters():
                setattr(self, name, value)
        self.recent_flags.extend(state["recent_flags"])
        self.recent_success.extend(state["recent_success"])
        self.timer = StepTimer(state["timing"])
        self.algorithm.load_state(state["algorithm"])
        self.load_extra_state(state.get("extra") or {})
        return True

    # -- hooks for subclasses -----------------------------------------------------------------

    def check_settings(self, saved) -> None:
        """Refuse a saved state made under other settings (here: any difference)."""
        if saved != self.record.get("settings"):
            raise InputError(f"{self.state_path}: holds a run with other settings than these; move the folder "
                             f"away (or delete state.pkl) to start afresh")

    def extra_state(self) -> dict:
        return {}

    def load_extra_state(self, state: dict) -> None:
        pass

    def prepare(self) -> None:
        """Once before the first step (after a resume too): e.g. a warm start that the state records."""

    def evaluation_due(self, episode_over: bool) -> bool:
        """At step 0 and at every multiple of ``eval_every`` (mid-episode: evaluation has its own env)."""
        return not self.rows or (self.step % self.config.eval_every == 0 and self.rows[-1]["env_step"] != self.step)

    def record_evaluation(self) -> None:
        """Evaluate the policy alone and append a metrics row (written to progress.csv)."""
        self._evaluate()

    def _write_rows(self, name: str) -> None:
        atomic_write_csv(self.out_dir / name, self.rows, METRIC_COLUMNS)

    # -- divergence: stop at the first non-finite value --------------------------------------

    def diverged(self, quantity: str, value) -> DivergedError:
        kept = (f"{self.state_path} holds the last finite checkpoint" if self.state_path.is_file()
                else "no checkpoint was written")
        return DivergedError(f"run diverged at env step {self.step}: {quantity} is {value}; stopped ({kept}). "
                             f"Lower the learning rates or check the settings, then rerun (it resumes from there)")

    def check_finite_action(self, name: str, action: np.ndarray) -> None:
        if not np.all(np.isfinite(action)):
            raise self.diverged(name, np.asarray(action).tolist())

    def check_finite_info(self, info: dict) -> None:
        """Every scalar diagnostic of an update (losses, temperature, ...) must be finite."""
        for name, value in jax.device_get(info).items():  # one transfer for all of them
            value = np.asarray(value)
            if value.dtype.kind == "f" and not np.all(np.isfinite(value)):
                raise self.diverged(name, value.tolist())

    def check_finite_parameters(self) -> None:
        leaves = jax.tree_util.tree_leaves_with_path(self.algorithm.policy)
        for path, leaf in leaves:
            array = np.asarray(leaf)
            if array.dtype.kind == "f" and not np.all(np.isfinite(array)):
                raise self.diverged(f"parameter {jax.tree_util.keystr(path)}", "non-finite")

    # -- the pieces of a step -------------------------------------------------------------

    def _evaluate(self) -> None:
        result = evaluate(self.algorithm.policy, self.eval_env, self.config.eval_episodes, self.config.eval_seed)
        row = {
            "env_step": self.step,
            "success_rate": result["success_rate"],
            "eval_return": result["return"],
            "interventions": self.takeovers,
            "intervention_steps": self.intervention_steps,
            "intervention_rate": round(float(np.mean(self.recent_flags)), 6) if self.recent_flags else 0.0,
            "train_episodes": self.episode,
            "train_success": round(float(np.mean(self.recent_success)), 4) if self.recent_success else 0.0,
            "wall_s": round(self.timer.elapsed, 2),
        }
        self.rows.append(row)
        self._write_rows("progress.csv")
        self.log(f"[eval] step {self.step}/{self.config.total_steps}: success {row['success_rate']:.0%} "
                 f"over {self.config.eval_episodes} episodes, return {row['eval_return']:.2f}, "
                 f"{self.takeovers} takeovers ({self.intervention_steps} steps) so far")

    def _log_step(self, t: int, observation, routed: MixedStep) -> None:
        columns = self.log_columns
        columns["episode"].append(self.episode)
        columns["t"].append(t)
        columns["observation"].append(observation)
        columns["policy_action"].append(routed.policy_action)
        columns["executed_action"].append(routed.executed_action)
        columns["intervening"].append(routed.intervening)
        columns["learner_step"].append(self.step - t)  # the schema's learner step: the episode's first env step

    def progress_line(self, window_start: float, window_steps: int, info: dict) -> None:
        """One ``[train]`` line: the loop's counters, then the learner's buffer sizes (``data_sizes``) and
        the scalar diagnostics of its last update (``info``), each by the name the learner gave it; those
        also become a row of ``diagnostics.csv``."""
        seconds = max(time.perf_counter() - window_start, 1e-9)
        success = np.mean(self.recent_success) if self.recent_success else 0.0
        sizes = ", ".join(f"{name} {size}" for name, size in self.algorithm.data_sizes().items())
        scalars = scalar_diagnostics(info)
        if scalars:
            self.diagnostics.append({"env_step": self.step, **scalars})
        losses = "".join(f", {name} {value:.3g}" for name, value in scalars.items())
        self.log(f"[train] step {self.step}/{self.config.total_steps}: training success {success:.0%} "
                 f"(last {len(self.recent_success)} episodes), {self.takeovers} takeovers, intervention rate "
                 f"{np.mean(self.recent_flags) if self.recent_flags else 0:.1%}, {window_steps / seconds:.1f} env "
                 f"steps/s; {sizes}{losses}")

    # -- the loop -------------------------------------------------------------------------------

    def run(self) -> list[dict]:
        config, timer = self.config, self.timer
        self.out_dir.mkdir(parents=True, exist_ok=True)
        if self.load_state():
            self.log(f"[resume] from {self.state_path}: step {self.step}, {len(self.rows)} evaluations done")
            timer = self.timer
        self.prepare()
        timer.restart()
        window_start, window_steps, info = time.perf_counter(), 0, {}
        checkpoint_due = False
        episode_over, t = True, 0
        while True:
            if self.evaluation_due(episode_over):
                timer.mark("bookkeeping")
                self.record_evaluation()
                timer.mark("evaluation")
                checkpoint_due = True
            if episode_over:
                if checkpoint_due:
                    timer.mark("bookkeeping")
                    self.save_state()
                    checkpoint_due = False
                if self.step >= config.total_steps:
                    break
                seed = self.SEED_BASE + self.seed * 1_000_003 + self.episode
                timer.mark("bookkeeping")
                observation, _ = self.env.reset(seed=seed)
                timer.mark("env")
                self.mixture.reset(seed)
                timer.mark("human")
                episode_over, t = False, 0
            if self.ends_mid_episode and self.step >= config.total_steps:  # after its last evaluation
                break
            observation = np.asarray(observation, np.float32)
            timer.mark("bookkeeping")
            proposed = self.algorithm.act(observation)
            self.check_finite_action("the learner's action", proposed)
            timer.mark("act")
            routed = self.mixture.step(observation, proposed)
            timer.mark("human")
            next_observation, reward, terminated, truncated, env_info = self.env.step(routed.executed_action)
            timer.mark("env")
            if self.on_step is not None:
                self.on_step()
                timer.mark("human")  # a person's pacing is the human's time, not the environment's
            next_observation = np.asarray(next_observation, np.float32)
            self.algorithm.route(Transition(
                observation=observation, policy_action=routed.policy_action, executed_action=routed.executed_action,
                reward=float(reward), terminated=bool(terminated), next_observation=next_observation,
                intervening=routed.intervening, onset=routed.onset, env_step=self.step, episode_step=t,
            ))
            if self.log_steps:
                self._log_step(t, observation, routed)
            self.step += 1
            t += 1
            window_steps += 1
            self.takeovers += int(routed.onset)
            self.intervention_steps += int(routed.intervening)
            self.recent_flags.append(routed.intervening)
            timer.mark("bookkeeping")
            info = self.algorithm.update(self.step) or info
            # JAX returns before the computation ends; wait here, so its time is the update's and not
            # the next action's (the next action would wait for it anyway).
            jax.block_until_ready(info)
            self.check_finite_info(info)
            timer.mark("update")
            observation = next_observation
            if terminated or truncated:
                success = bool(env_info.get("success", terminated))
                self.recent_success.append(success)
                if self.log_steps:
                    self.log_columns["episode_success"].extend([success] * t)
                self.episode += 1
                episode_over = True
            if self.step % config.log_every == 0:
                self.progress_line(window_start, window_steps, info)
                window_start, window_steps = time.perf_counter(), 0
        timer.mark("bookkeeping")
        return self.finish()

    def finish(self) -> list[dict]:
        """Write the complete run: final checkpoint, takeover log, run.json, then metrics.csv last."""
        self.save_state()
        policy = self.algorithm.policy
        atomic_write_bytes(self.out_dir / "final.msgpack", checkpoint_bytes(policy, with_critic=hasattr(policy, "critic")))
        takeover_log = self.takeover_log()
        write_interventions(takeover_log, self.out_dir / "takeovers.parquet")
        for name, table in (self.end_tables(takeover_log, policy) if self.end_tables else {}).items():
            atomic_write_text(self.out_dir / name, table.to_csv(index=False))
        record = {**self.record, "seed": self.seed, "env_steps": self.step, "episodes": self.episode,
                  "takeovers": self.takeovers, "intervention_steps": self.intervention_steps,
                  "wall_s": self.rows[-1]["wall_s"] if self.rows else 0.0,
                  "time_per_step": self.timer.split(self.step)}
        atomic_write_text(self.out_dir / "run.json", json.dumps(record, indent=2, default=str) + "\n")
        if self.diagnostics:
            columns = list(dict.fromkeys(name for row in self.diagnostics for name in row))
            atomic_write_csv(self.out_dir / "diagnostics.csv", self.diagnostics, columns)
        self._write_rows("metrics.csv")
        return self.rows

    def takeover_log(self) -> pd.DataFrame:
        """Every training step in the intervention schema (``data/interventions.py``); finished episodes only."""
        columns = self.log_columns
        n = len(columns["episode_success"])
        table = pd.DataFrame({name: values[:n] for name, values in columns.items()})
        table.insert(0, "task", getattr(self.env, "task", "unknown"))
        table.insert(1, "participant", self.participant)
        table["source"] = self.source
        for name in ("observation", "policy_action", "executed_action"):
            table[name] = table[name].map(lambda v: np.asarray(v, np.float32))
        return table
