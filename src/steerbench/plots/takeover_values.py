"""Figures 3 and 15: how good the human's corrective actions are, at the runs' takeover onsets.

Both read each run's ``takeover_points.csv`` (``analysis/takeover_points.py``:
one row per takeover onset, with the expert critic's and the run's own final
critic's values), found beside its ``metrics.csv``.

- Fig. 15: Q*(s, a_h) / Q*(s, pi*(s)) over training, under the expert's critic:
  1 means the human's action is as good as pi*'s.  Per task, algorithm and
  tenth of the budget, the mean over seeds of each seed's mean ratio.
- Fig. 3: Q(s, a_final) - Q(s, a_h) at the same states, the converged
  learner's action against the human's.  Two rows: under the run's own final
  critic (the SAC-based learners only: the paper's "converged critic") and
  under the expert's critic Q* (every learner).  Above 0: the learner ends up
  preferring an action its critic values more than the human's.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ..errors import InputError
from .common import finish_figure, markdown_page, save_figure, shared_legend
from .registry import ordered_tasks
from .run_curves import algorithm_labels, algorithm_styles, empty_panel, missing_runs_text, parse_run_name, run_file_pattern

POINTS_PATH = run_file_pattern("takeover_points.csv")
POINT_COLUMNS = ("env_step", "q_star_human", "q_star_pi_star", "q_star_final", "q_final_final", "q_final_human")
MIN_REFERENCE = 1e-3  # Q*(s, pi*(s)) below this gives no ratio (a state from which pi* almost never succeeds)
BINS = 10


def read_takeover_points(paths) -> pd.DataFrame:
    """One table of every run's takeover points, with task, algorithm, human, seed from each path."""
    frames = []
    for path in paths:
        match = POINTS_PATH.search(Path(path).as_posix())
        if not match:
            raise InputError(f"{path}: not a run's takeover_points.csv "
                             f"(expected .../runs/<task>/<algorithm>/<human>/seed<n>/takeover_points.csv)")
        table = pd.read_csv(path)
        absent = [c for c in POINT_COLUMNS if c not in table.columns]
        if absent:
            raise InputError(f"{path}: missing column(s) {absent}; expected a run's takeover_points.csv")
        frames.append(table.assign(task=match["task"], algorithm=match["algorithm"], human=match["human"],
                                   seed=int(match["seed"])))
    if not frames:
        raise InputError("no runs' takeover_points.csv given")
    return pd.concat(frames, ignore_index=True)


def run_budgets(paths) -> dict[tuple[str, str, int], int]:
    """(task, algorithm, seed) -> the run's env-step budget, from the run.json beside each file."""
    import json

    budgets = {}
    for path in paths:
        record_path = Path(path).with_name("run.json")
        match = POINTS_PATH.search(Path(path).as_posix())
        if record_path.is_file() and match:
            record = json.loads(record_path.read_text())
            budgets[(match["task"], match["algorithm"], int(match["seed"]))] = int(record["env_steps"])
    return budgets


def ratio_over_training(points: pd.DataFrame, budget: int, bins: int = BINS) -> pd.DataFrame:
    """Per task, algorithm and tenth of the budget: mean over seeds of the seed's mean Q*(s, a_h) / Q*(s, pi*(s))."""
    usable = points[points["q_star_pi_star"] > MIN_REFERENCE].copy()
    usable["ratio"] = usable["q_star_human"] / usable["q_star_pi_star"]
    usable["bin"] = np.minimum((usable["env_step"] * bins // max(budget, 1)).astype(int), bins - 1)
    per_seed = usable.groupby(["task", "algorithm", "seed", "bin"], as_index=False)["ratio"].mean()
    summary = per_seed.groupby(["task", "algorithm", "bin"], as_index=False).agg(
        mean=("ratio", "mean"), sd=("ratio", "std"), seeds=("seed", "nunique"))
    summary["env_step"] = (summary["bin"] + 0.5) * budget / bins
    return summary


def render_fig15(target, sources, out_stem: Path, scale: str) -> list[Path]:
    points = read_takeover_points(sources.runs)
    points = points[(points["human"] == target.human) & points["algorithm"].isin(target.algorithms)]
    budgets = run_budgets(sources.runs)
    tasks = _tasks(points, sources.tasks)
    styles = algorithm_styles(points)
    fig, axes = plt.subplots(1, len(tasks), figsize=(4.2 * len(tasks) + 2.4, 3.4), squeeze=False)
    tables = []
    for ax, task in zip(axes[0], tasks):
        rows = points[points["task"] == task]
        budget = max([b for (t, _, _), b in budgets.items() if t == task] or [int(rows["env_step"].max() + 1)
                                                                           if len(rows) else 1])
        summary = ratio_over_training(rows, budget) if len(rows) else pd.DataFrame()
        tables.append(summary)
        for algorithm in target.algorithms:
            curve = summary[summary["algorithm"] == algorithm] if len(summary) else summary
            if len(curve) == 0:
                continue
            label, colour = styles[algorithm]
            ax.plot(curve["env_step"], curve["mean"], color=colour, label=label, marker="o", ms=3, lw=1.4)
        ax.axhline(1.0, color="black", ls=":", lw=1)
        ax.set_title(task.capitalize())
        ax.set_xlabel("environment steps")
        ax.grid(alpha=0.3)
        if len(rows) == 0:
            empty_panel(ax, task, sources.missing, sources.no_expert)
    axes[0][0].set_ylabel(r"$Q^*(s, a_h)\,/\,Q^*(s, \pi^*(s))$")
    caption = _caption(points, scale, sources, "Under the expert's critic at each takeover onset (1: the human's "
                       f"first corrective action is as good as pi*'s); states with Q*(s, pi*(s)) <= {MIN_REFERENCE} "
                       "left out; mean over seeds of each seed's mean per tenth of the budget.")
    _finish(fig, axes, target.title, caption)
    written = save_figure(fig, out_stem)
    table = pd.concat(tables, ignore_index=True) if tables else pd.DataFrame()
    lines = ["| task | algorithm | tenth | env step | mean ratio | sd over seeds | seeds |", "|---|---|---|---|---|---|---|"]
    labels = algorithm_labels(points)
    for row in table.itertuples():
        lines.append(f"| {row.task} | {labels.get(row.algorithm, row.algorithm)} | {row.bin + 1} | {row.env_step:.0f} | "
                     f"{row.mean:.3f} | {row.sd:.3f} | {row.seeds} |")
    markdown = markdown_page(out_stem, target.title, lines, caption)
    return [*written, markdown]


def final_advantages(points: pd.DataFrame) -> pd.DataFrame:
    """Per takeover point: Q(s, a_final) - Q(s, a_h) under the run's own critic and under Q*, long format."""
    own = points.assign(critic="run's final critic", advantage=points["q_final_final"] - points["q_final_human"])
    star = points.assign(critic="expert's critic Q*", advantage=points["q_star_final"] - points["q_star_human"])
    both = pd.concat([own, star], ignore_index=True)
    return both[np.isfinite(both["advantage"])][["task", "algorithm", "seed", "critic", "advantage"]]


def render_fig3(target, sources, out_stem: Path, scale: str) -> list[Path]:
    points = read_takeover_points(sources.runs)
    points = points[(points["human"] == target.human) & points["algorithm"].isin(target.algorithms)]
    advantages = final_advantages(points)
    tasks = _tasks(points, sources.tasks)
    critics = ("run's final critic", "expert's critic Q*")
    fig, axes = plt.subplots(2, len(tasks), figsize=(max(7.0, 4.2 * len(tasks) + 1.0), 5.6), squeeze=False)
    styles = algorithm_styles(points)
    labels = algorithm_labels(points)
    for column, task in enumerate(tasks):
        for row, critic in enumerate(critics):
            ax = axes[row][column]
            shown = advantages[(advantages["task"] == task) & (advantages["critic"] == critic)]
            names = [a for a in target.algorithms if a in set(shown["algorithm"])]
            if names:
                data = [shown.loc[shown["algorithm"] == a, "advantage"].to_numpy() for a in names]
                parts = ax.boxplot(data, showfliers=False, patch_artist=True, widths=0.6)
                for patch, name in zip(parts["boxes"], names):
                    patch.set_facecolor(styles[name][1])
                    patch.set_alpha(0.6)
                ax.set_xticks(range(1, len(names) + 1), [labels.get(a, a) for a in names], rotation=30,
                              ha="right", fontsize=7)
            else:
                empty_panel(ax, task, sources.missing, sources.no_expert)
            ax.axhline(0.0, color="black", ls=":", lw=1)
            ax.grid(alpha=0.3, axis="y")
            if row == 0:
                ax.set_title(task.capitalize())
            if column == 0:
                ax.set_ylabel(f"Q(s, a_final) - Q(s, a_h)\n{critic}", fontsize=8)
    caption = _caption(points, scale, sources, "At every takeover onset of the runs: the converged learner's "
                       "deterministic action a_final against the human's first corrective action a_h. Top: under the "
                       "run's own final critic (SAC-based learners; the behaviour-cloning ones have none); bottom: "
                       "under the expert's critic. Boxes: quartiles over onsets of all seeds, whiskers 1.5 IQR.")
    finish_figure(fig, target.title, caption)
    written = save_figure(fig, out_stem)
    summary = advantages.groupby(["task", "critic", "algorithm"], sort=False)["advantage"].agg(
        ["count", "median", "mean", lambda v: float(np.mean(v > 0))]).reset_index()
    lines = ["| task | critic | algorithm | onsets | median | mean | share > 0 |", "|---|---|---|---|---|---|---|"]
    for row in summary.itertuples(index=False):
        lines.append(f"| {row[0]} | {row[1]} | {labels.get(row[2], row[2])} | {row[3]} | {row[4]:+.3f} | "
                     f"{row[5]:+.3f} | {row[6]:.0%} |")
    markdown = markdown_page(out_stem, target.title, lines, caption)
    return [*written, markdown]


def _tasks(points: pd.DataFrame, expected) -> list[str]:
    return ordered_tasks(set(points["task"]) | set(expected))


def _caption(points: pd.DataFrame, scale: str, sources, what: str) -> str:
    seeds = points.groupby(["task", "algorithm"])["seed"].nunique()
    humans = ", ".join(sorted(set(points["human"]))) or "none"
    seed_text = "no" if seeds.empty else (f"{seeds.min()}" if seeds.min() == seeds.max() else f"{seeds.min()}-{seeds.max()}")
    missing = missing_runs_text([parse_run_name(name) for name in sources.missing], sources.no_expert)
    return " ".join(filter(None, [f"scale: {scale}; {seed_text} seed(s) per algorithm; {len(points)} takeover onsets; "
                                  f"simulated human: {humans}.", what, missing]))


def _finish(fig, axes, title: str, caption: str) -> None:
    shared_legend(fig, axes)
    finish_figure(fig, title, caption, right=0.82)
