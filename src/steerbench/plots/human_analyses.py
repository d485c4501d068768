"""Figures 2 and 4: how good takeovers are, and when they come, on intervention data.

Both read the *signals* tables only (one row per logged step with V*, from
``steerbench human-signals``), so they re-render in seconds.

- Fig. 2: the distribution of the progress score over takeover segments
  (:mod:`steerbench.analysis.progress`), median and mean printed on it, the
  optimal value 1 marked.
- Fig. 4: V*(s_t) along example episodes with takeovers shaded and their
  onsets marked, Can and Square where they exist (as in the paper), another
  task with data in place of a missing one.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import seaborn as sns

from ..analysis.progress import segment_progress
from ..data.interventions import EPISODE_KEY, runs_of_true
from ..data.signals_table import read_signals
from .common import footnote, save_figure
from ..errors import InputError
from .registry import TASK_ORDER

FIG4_PREFERRED = ("can", "square")


def provenance(signals: pd.DataFrame) -> str:
    return ", ".join(sorted(set(signals["source"])))


def plot_fig2(signals: pd.DataFrame, out_stem: str | Path, scale: str, experts: str) -> list[Path]:
    segments = segment_progress(signals)
    if segments.empty:
        raise InputError("fig2: the intervention data contain no takeover segment")
    median, mean = float(segments["progress"].median()), float(segments["progress"].mean())
    low, high = np.quantile(segments["progress"], [0.02, 0.98])
    low, high = min(low, -1.0), max(high, 1.5)
    shown = segments[(segments["progress"] >= low) & (segments["progress"] <= high)]
    fig, ax = plt.subplots(figsize=(5.5, 3.4))
    order = [t for t in TASK_ORDER if t in set(shown["task"])]
    sns.histplot(shown, x="progress", hue="task", hue_order=order, multiple="stack", bins=40, ax=ax, edgecolor="white", linewidth=0.3)
    for value, label, style in ((median, "median", "-"), (mean, "mean", "--"), (1.0, "optimal", ":")):
        ax.axvline(value, color="black", ls=style, lw=1)
    ax.text(0.02, 0.95, f"median {median:.3f}\nmean {mean:.3f}\noptimal 1\n{len(segments)} takeovers",
            transform=ax.transAxes, va="top", fontsize=8)
    ax.set_xlabel(r"progress $\frac{1}{k}\log_\gamma(V^*(s_t)/V^*(s_{t+k}))$ over a takeover (higher is better)")
    ax.set_ylabel("takeover segments")
    outside = len(segments) - len(shown)
    fig.tight_layout()  # before the footnote, which then grows the figure below the laid-out axes
    footnote(fig, f"scale: {scale}; data: {provenance(signals)}; V* from {experts}"
             + (f"; {outside} segments outside the axis" if outside else ""))
    return save_figure(fig, out_stem)


def example_episodes(signals: pd.DataFrame, task: str, count: int) -> list[tuple]:
    """``count`` episodes of ``task`` with takeovers: successes with the most takeovers, and one failure.

    Earliest first among equals, so the choice is deterministic.
    """
    rows = signals[signals["task"] == task]
    groups = rows.groupby(EPISODE_KEY, sort=True)
    takeovers = groups["intervening"].apply(lambda s: len(runs_of_true(s.to_numpy())[0]))
    success = groups["episode_success"].first()
    ranked = takeovers[takeovers > 0].sort_values(ascending=False, kind="stable")
    successes = [key for key in ranked.index if success[key]]
    failures = [key for key in ranked.index if not success[key]]
    chosen = successes[: count - 1] if failures else successes[:count]
    return chosen + failures[: count - len(chosen)]


def fig4_panels(signals: pd.DataFrame) -> tuple[list[str], str]:
    """Fig. 4's tasks, Can and Square as in the paper, another task with signals standing in for a missing one;
    and a sentence naming the substitution ("" when there is none)."""
    available = [t for t in TASK_ORDER if t in set(signals["task"])]
    tasks = [t for t in FIG4_PREFERRED if t in available]
    absent = [t for t in FIG4_PREFERRED if t not in tasks]
    stand_in = [t for t in available if t not in tasks][: len(absent)]
    if not absent:
        return tasks, ""
    note = (f"the paper shows {' and '.join(FIG4_PREFERRED)}; {' and '.join(absent)} "
            f"{'has' if len(absent) == 1 else 'have'} no signals here")
    if stand_in:
        note += f", so {' and '.join(stand_in)} stands in"
    return tasks + stand_in, note


def plot_fig4(signals: pd.DataFrame, out_stem: str | Path, scale: str, experts: str, examples: int = 3) -> list[Path]:
    tasks, substitution = fig4_panels(signals)
    fig, axes = plt.subplots(examples, len(tasks), figsize=(4.2 * len(tasks), 1.8 * examples), squeeze=False, sharey=True)
    for column, task in enumerate(tasks):
        episodes = example_episodes(signals, task, examples)
        for row in range(examples):
            ax = axes[row][column]
            if row >= len(episodes):
                ax.axis("off")
                continue
            key = episodes[row]
            episode = signals.set_index(EPISODE_KEY).loc[key].sort_values("t")
            t, v, flags = episode["t"].to_numpy(), episode["v_star"].to_numpy(), episode["intervening"].to_numpy()
            ax.plot(t, v, color="C0", lw=1.2)
            starts, lengths = runs_of_true(flags)
            for start, length in zip(starts, lengths):
                ax.axvspan(t[start], t[min(start + length, len(t) - 1)], color="C3", alpha=0.15, lw=0)
                ax.axvline(t[start], color="C3", lw=1)
            success = "success" if bool(episode["episode_success"].iloc[0]) else "failure"
            ax.set_title(f"{task}, {key[1]} episode {key[2]} (learner step {int(episode['learner_step'].iloc[0])}, {success})", fontsize=7)
            if column == 0:
                ax.set_ylabel("V*(s_t)")
            if row == examples - 1:
                ax.set_xlabel("t (steps)")
    fig.suptitle("V* along episodes; red lines: takeover onsets, shaded: takeovers", fontsize=9)
    fig.tight_layout()  # before the footnote, which then grows the figure below the laid-out axes
    footnote(fig, f"scale: {scale}; data: {provenance(signals)}; V* from {experts}"
             + (f"; {substitution}" if substitution else ""))
    return save_figure(fig, out_stem)


def experts_note(signals: pd.DataFrame) -> str:
    """Which expert gave each task's V* and Q* (the signals tables record it)."""
    if "expert" not in signals:
        return "unknown experts"
    return "; ".join(f"{task}: {rows['expert'].iloc[0]}" for task, rows in signals.groupby("task", sort=False))


def _render(plot, target, sources, out_stem: Path, scale: str) -> list[Path]:
    from ..fileio import atomic_write_text

    signals = read_signals(sources.signals)
    note = experts_note(signals)
    written = plot(signals, out_stem, scale, note)
    markdown = out_stem.with_suffix(".md")
    atomic_write_text(markdown, f"# {target.title}\n\n{target.shows}.\n\n{_numbers(target.name, signals)}"
                                f"scale: {scale}; data: {provenance(signals)}; V* from {note}\n")
    return [*written, markdown]


def _numbers(name: str, signals: pd.DataFrame) -> str:
    """The numbers behind a signals figure, as Markdown (Fig. 2: progress per task; Fig. 4: its panels)."""
    if name == "fig4":
        tasks, substitution = fig4_panels(signals)
        return f"Panels: {', '.join(tasks)}" + (f" ({substitution})" if substitution else "") + ".\n\n"
    if name != "fig2":
        return ""
    segments = segment_progress(signals)
    lines = ["| task | takeovers | median progress | mean progress |", "|---|---|---|---|"]
    for task, rows in segments.groupby("task", sort=False):
        lines.append(f"| {task} | {len(rows)} | {rows['progress'].median():.3f} | {rows['progress'].mean():.3f} |")
    lines.append(f"| all | {len(segments)} | {segments['progress'].median():.3f} | {segments['progress'].mean():.3f} |")
    return "\n".join(lines) + "\n\n"


def render_fig2(target, sources, out_stem: Path, scale: str) -> list[Path]:
    return _render(plot_fig2, target, sources, out_stem, scale)


def render_fig4(target, sources, out_stem: Path, scale: str) -> list[Path]:
    return _render(plot_fig4, target, sources, out_stem, scale)

