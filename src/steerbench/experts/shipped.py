"""Experts shipped with the repository: packing a trained one, installing and verifying it.

Training an expert takes tens of minutes to hours here; its checkpoints take a
few megabytes.  So the ``lite`` experts are committed under ``experts/<scale>/<task>/``:

- ``selected.json``: pi* and pi_h (chosen on the evaluation seeds, measured on
  the test seeds), the run's settings, the demos' provenance, versions and git
  revision, and ``stages``: the checkpoints kept to span the learning curve;
- ``eval.csv``: the whole learning curve;
- ``checkpoints/step_<n>.msgpack``: actor and critics of pi* and pi_h, and the
  actor alone of every other stage (the synthetic human panel watches policies
  at several stages of learning).

Installing copies that folder into ``results/<scale>/experts/<task>/`` and
re-measures pi* on the test seeds.  A success rate further from the recorded
one than binomial noise allows (a new simulator version, a changed
observation) fails the install with a message, rather than letting every
simulated human downstream inherit a broken expert.
"""

from __future__ import annotations

import csv
import json
import math
import shutil
from pathlib import Path
from typing import Callable

from ..data.expert_eval import DISTILLED, is_trained, write_eval_table
from ..errors import InputError
from ..fileio import atomic_write_bytes
from ..runs.checkpoint import agent_from_checkpoint, checkpoint_bytes
from ..runs.evaluation import evaluate
from .distill import RECORD as DISTILL_RECORD
from .train import ExpertConfig, write_selection

STAGE_COUNT = 6  # checkpoints kept per shipped expert, spanning its learning curve (pi* and pi_h among them)


class ShippedExpertError(InputError):
    """A shipped expert that is missing, was trained with other settings, or no longer performs as recorded."""


def pick_stages(eval_rows: list[dict], keep: list[int], count: int = STAGE_COUNT) -> list[int]:
    """Steps of ``count`` checkpoints spread over the range of success rates seen, always including ``keep``.

    Spread by success rather than by step, so that a curve that sits at 0 % for
    most of training and then jumps still gives policies at several levels of skill.
    A level of skill that a kept checkpoint already shows (within half the spacing
    of the levels) takes no second checkpoint, and a checkpoint whose success rate
    one already chosen has is taken only when no other is left: Square's curve sits
    at the clone's 38 % for its first 10k steps, and six checkpoints there would
    leave the levels near 80 % without one.
    """
    steps = [int(row["step"]) for row in eval_rows]
    rates = {int(row["step"]): float(row["success_rate"]) for row in eval_rows}
    chosen = list(dict.fromkeys(int(k) for k in keep))
    half_spacing = 0.5 / max(1, count - 1)

    def unchosen() -> list[int]:
        seen = {rates[s] for s in chosen if s in rates}
        fresh = [s for s in steps if s not in chosen and rates[s] not in seen]
        return fresh or [s for s in steps if s not in chosen]

    for target in (i / max(1, count - 1) for i in range(count)):
        if len(chosen) >= count:
            break
        if any(abs(rates[s] - target) <= half_spacing for s in chosen if s in rates):
            continue
        if candidates := unchosen():
            chosen.append(min(candidates, key=lambda s: (abs(rates[s] - target), s)))
    # Fewer distinct levels than targets: fill with the checkpoints farthest in success from those chosen.
    while len(chosen) < count and (candidates := unchosen()):
        distance = lambda s: min((abs(rates[s] - rates[c]) for c in chosen if c in rates), default=1.0)  # noqa: E731
        chosen.append(min(candidates, key=lambda s: (-distance(s), s)))
    return sorted(chosen)


def ship_expert(trained_dir: str | Path, shipped_dir: str | Path, load_agent: Callable, count: int = STAGE_COUNT) -> dict:
    """Copy a trained expert's selection, curve and chosen checkpoints (compactly) into ``shipped_dir``."""
    trained_dir, shipped_dir = Path(trained_dir), Path(shipped_dir)
    selection = json.loads((trained_dir / "selected.json").read_text())
    rows = eval_rows_with_kinds(trained_dir)
    full = {selection["pi_star"]["step"], selection["pi_h"]["step"]}
    # the other stages spread over the learning curve; a distilled student is only shipped as pi* or pi_h
    stages = pick_stages([row for row in rows if is_trained(row)], sorted(full), count)
    if shipped_dir.exists():
        shutil.rmtree(shipped_dir)
    (shipped_dir / "checkpoints").mkdir(parents=True)
    rates = {int(row["step"]): float(row["success_rate"]) for row in rows}
    selection["stages"] = []
    for step in stages:
        relative = f"checkpoints/step_{step}.msgpack"
        agent = load_agent(relative)
        atomic_write_bytes(shipped_dir / relative, checkpoint_bytes(agent, with_critic=step in full))
        selection["stages"].append({"step": step, "checkpoint": relative, "eval_success_rate": rates[step],
                                    "has_critic": step in full})
    write_eval_table(shipped_dir, rows)
    write_selection(shipped_dir, selection)
    return selection


def eval_rows_with_kinds(trained_dir: Path) -> list[dict]:
    """``eval.csv``'s rows, a distilled student marked as such (a row without ``kind`` is a training row).

    A run whose distillation was written before ``eval.csv`` had the column (Square's R14, at
    ``2d90661``) holds the student as an unmarked row; its ``distill.json`` names the student's step,
    so that row is marked ``distilled`` here rather than shipped as a point of the learning curve.
    """
    with open(trained_dir / "eval.csv") as handle:
        rows = list(csv.DictReader(handle))
    record = trained_dir / DISTILL_RECORD
    if rows and "kind" not in rows[0] and record.exists():
        student = int(json.loads(record.read_text())["row"]["step"])
        rows = [{**row, "kind": DISTILLED} if int(row["step"]) == student else row for row in rows]
    return rows


def binomial_tolerance(recorded: float, episodes: int, z: float = 3.0) -> float:
    """How far a re-measured success rate may lie from ``recorded`` over ``episodes`` episodes.

    z standard deviations of the difference of two binomial proportions, with
    the rate kept off 0 and 1 so that a recorded 100 % still allows a failure
    or two.
    """
    p = min(max(recorded, 0.05), 0.95)
    return z * math.sqrt(2 * p * (1 - p) / episodes)


def with_defaults(block: dict, defaults: dict) -> dict:
    """``block`` with every field it does not have (one added to the code since it was recorded) at its default.

    A recorded expert behaved as that default does, provided new fields default to the old behaviour.
    """
    filled = dict(block)
    for key, default in defaults.items():
        if key not in filled:
            filled[key] = default
        elif isinstance(default, dict) and isinstance(filled[key], dict):
            filled[key] = with_defaults(filled[key], default)
    return filled


def comparable_settings(run: dict) -> dict:
    """What must match between a shipped expert and the config asking for it (as JSON: tuples become lists)."""
    from ..config import to_jsonable
    from ..envs.tasks import TASKS, EnvConfig

    env = run["env"]
    if env.get("task") in TASKS:  # a robosuite task's env settings (the tests' point mass has its own)
        env = with_defaults(env, to_jsonable(EnvConfig(task=env["task"])))
    experts = with_defaults(run["experts"], to_jsonable(ExpertConfig()))
    experts = {k: v for k, v in experts.items() if k != "log_every"}
    return json.loads(json.dumps({"env": env, "experts": experts}))


def install_expert(shipped_dir: str | Path, out_dir: str | Path, settings: dict, env, config: ExpertConfig,
                   template, log=print) -> dict:
    """Copy the shipped expert into ``out_dir``, check its settings and re-measure pi* on the test seeds."""
    shipped_dir, out_dir = Path(shipped_dir), Path(out_dir)
    selected = shipped_dir / "selected.json"
    if not selected.is_file():
        raise ShippedExpertError(f"{selected}: no shipped expert here; train one with retrain_experts=True")
    selection = json.loads(selected.read_text())
    wanted, recorded = comparable_settings(settings), comparable_settings(selection["run"])
    if wanted != recorded:
        differing = sorted(
            f"{block}.{key}" for block in wanted for key in set(wanted[block]) | set(recorded[block])
            if wanted[block].get(key) != recorded[block].get(key)
        )
        raise ShippedExpertError(
            f"{selected}: the shipped expert was trained with other settings than the config asks for "
            f"(differing: {', '.join(differing)}); run with --config retrain_experts=True to train one for "
            "these settings"
        )
    out_dir.mkdir(parents=True, exist_ok=True)
    (out_dir / "checkpoints").mkdir(exist_ok=True)
    for stage in selection.get("stages", []):
        shutil.copy(shipped_dir / stage["checkpoint"], out_dir / stage["checkpoint"])
    shutil.copy(shipped_dir / "eval.csv", out_dir / "eval.csv")

    star = selection["pi_star"]
    agent = agent_from_checkpoint(template, (out_dir / star["checkpoint"]).read_bytes(), str(out_dir / star["checkpoint"]))
    result = evaluate(agent, env, config.test_episodes, config.test_seed)
    tolerance = binomial_tolerance(star["test_success_rate"], config.test_episodes)
    difference = result["success_rate"] - star["test_success_rate"]
    log(f"[install] pi* (step {star['step']}) re-measured: {result['success_rate']:.1%} on {config.test_episodes} "
        f"test seeds; recorded {star['test_success_rate']:.1%} (tolerance +-{tolerance:.1%})")
    if abs(difference) > tolerance:
        raise ShippedExpertError(
            f"{selected}: pi* reaches {result['success_rate']:.1%} on the test seeds here, against "
            f"{star['test_success_rate']:.1%} recorded (more than the binomial tolerance of {tolerance:.1%}): "
            "the simulator or the observations differ from where it was trained (versions recorded there: "
            f"{selection['run'].get('versions')}); retrain with --config retrain_experts=True"
        )
    selection["install"] = {"from": str(shipped_dir), "pi_star_test_success_rate": result["success_rate"],
                            "tolerance": tolerance}
    write_selection(out_dir, selection)
    return selection
