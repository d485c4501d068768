"""Learning curves of the RLPD experts: success and Q calibration against env steps, one column per task.

Top row: evaluation success, with the 50-70 % band from which pi_h is taken,
and the selected pi* and pi_h marked (their success on the held-out test seeds
in the legend).  Bottom row: the critic's calibration over the evaluation
episodes, the mean of Q(s_t, pi(s_t)) minus the discounted return observed from
s_t (bias) and its mean absolute value.  A distilled student (``kind``
``distilled`` in ``eval.csv``) is a marker just right of the curve's end, its env steps (training's
and the distillation's, Square's 244k against 50k of training) in the legend: at its own step it
would squeeze the curve into the left fifth of the axis.  Tables without calibration columns (older
runs) show the top row only.
"""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd

from .common import footnote, save_figure
from ..data.expert_eval import DISTILLED, TRAINED, read_eval_table, with_kinds
from ..errors import InputError

REQUIRED_COLUMNS = ("step", "success_rate")
CALIBRATION_COLUMNS = ("q_bias", "q_abs_error")
STUDENT_GAP = 0.08  # a student sits this fraction of the training curve's span right of its end


def read_eval_tables(paths: dict[str, str | Path]) -> pd.DataFrame:
    """Tidy table (task, step, success_rate, ...) from each task's eval.csv."""
    frames = []
    for task, path in paths.items():
        table = read_eval_table(path)
        missing = [c for c in REQUIRED_COLUMNS if c not in table.columns]
        if missing:
            raise InputError(f"{path}: missing column(s) {missing}; expected an expert eval.csv")
        frames.append(table.assign(task=task))
    return pd.concat(frames, ignore_index=True)


def read_selections(paths: dict[str, str | Path]) -> dict[str, dict]:
    """The ``selected.json`` beside each task's eval.csv, where there is one."""
    selections = {}
    for task, path in paths.items():
        selected = Path(path).with_name("selected.json")
        if selected.is_file():
            selections[task] = json.loads(selected.read_text())
    return selections


def with_drawn_steps(rows: pd.DataFrame) -> pd.DataFrame:
    """One task's rows with ``x``, where each is drawn: its step, or for a student just past the curve's end."""
    trained = rows.loc[rows["kind"] == TRAINED, "step"]
    end = trained.max() if not trained.empty else 0
    student_x = end + STUDENT_GAP * max(end - (trained.min() if not trained.empty else 0), 1)
    return rows.assign(x=rows["step"].where(rows["kind"] == TRAINED, student_x))


def _mark(ax, rows: pd.DataFrame, entry: dict, label: str, style: dict) -> None:
    at = rows[rows["step"] == entry["step"]]
    if at.empty:
        return
    test = entry.get("test_success_rate")
    suffix = f" (test {test:.0%})" if test is not None else ""
    ax.plot(at["x"], at["success_rate"], linestyle="none", label=f"{label}{suffix}", **style)


def plot_expert_curves(table: pd.DataFrame, out_stem: str | Path, scale: str,
                       selections: dict[str, dict] | None = None) -> list[Path]:
    """Write ``<out_stem>.pdf`` and ``.png``; the footnote names the scale and the data's origin."""
    selections = selections or {}
    table = with_kinds(table)  # also a table made without read_eval_tables
    tasks = list(dict.fromkeys(table["task"]))
    calibrated = all(c in table.columns for c in CALIBRATION_COLUMNS) and table["q_bias"].notna().any()
    rows_n = 2 if calibrated else 1
    fig, axes = plt.subplots(rows_n, len(tasks), figsize=(3.6 * len(tasks), 2.8 * rows_n + 0.4),
                             sharex="col", squeeze=False)
    for column, task in enumerate(tasks):
        rows = with_drawn_steps(table[table["task"] == task])
        curve, students = rows[rows["kind"] == TRAINED], rows[rows["kind"] == DISTILLED]
        ax = axes[0][column]
        ax.axhspan(0.5, 0.7, color="grey", alpha=0.15, lw=0)
        ax.plot(curve["x"], curve["success_rate"], marker="o", markersize=3, color="C0", label="evaluation")
        if not students.empty:
            steps = ", ".join(f"{int(step):,}" for step in students["step"])
            ax.plot(students["x"], students["success_rate"], linestyle="none", marker="s", markersize=6,
                    color="C5", label=f"distilled student ({steps} env steps)")
        if task in selections:
            _mark(ax, rows, selections[task]["pi_star"], "pi*", {"marker": "*", "markersize": 13, "color": "C3"})
            _mark(ax, rows, selections[task]["pi_h"], "pi_h", {"marker": "D", "markersize": 7, "color": "C2"})
        ax.set_title(task)
        ax.set_ylim(-0.02, 1.05)
        ax.legend(frameon=False, fontsize=7, loc="lower right")  # the curves rise: their lower right is empty
        if column == 0:
            ax.set_ylabel("success rate")
        if calibrated:
            cal = axes[1][column]
            cal.axhline(0, color="grey", lw=0.6)
            cal.plot(curve["x"], curve["q_bias"], marker="o", markersize=3, color="C1", label="bias")
            cal.plot(curve["x"], curve["q_abs_error"], marker="s", markersize=3, color="C4", label="mean |error|")
            if not students.empty:
                cal.plot(students["x"], students["q_bias"], linestyle="none", marker="s", markersize=6, color="C5",
                         label="student's bias")
            cal.legend(frameon=False, fontsize=7)
            if column == 0:
                cal.set_ylabel("Q(s,pi(s)) - observed return")
        axes[-1][column].set_xlabel("env steps")
    fig.suptitle("RLPD experts (shaded: the 50-70 % band for pi_h)", fontsize=9)
    fig.tight_layout()  # before the footnote, which then grows the figure below the laid-out axes
    footnote(fig, f"scale: {scale}; data: RLPD training from {demos_origin(selections, tasks)}")
    return save_figure(fig, out_stem)


def demos_origin(selections: dict[str, dict], tasks: list[str]) -> str:
    """Which demonstrations each expert was trained from, as its ``selected.json`` recorded them."""
    def origin(task: str) -> str:
        record = ((selections.get(task) or {}).get("run") or {}).get("demos") or {}
        demos = (record.get("steerbench") or {}).get("demos") or {}
        if demos.get("source") == "scripted":
            return "scripted demonstrations"
        if demos.get("source") == "file" or (record and not record.get("steerbench")):
            return f"imported demonstrations ({demos.get('file') or record.get('file')})"
        return "demonstrations (origin not recorded)"

    origins = {task: origin(task) for task in tasks}
    if len(set(origins.values())) <= 1:
        return next(iter(origins.values()), "demonstrations (origin not recorded)")
    return "; ".join(f"{task}: {text}" for task, text in origins.items())
