"""The runs' comparison at a glance: success at the budget's midpoint and end, its rliable summary, the human effort.

Spreads are sample standard deviations over seeds (ddof = 1); the end
success carries its 95 % Student-t interval (the curves' band) and rliable's
interquartile mean with a stratified bootstrap 95 % interval, and the
probability that STEER's run beats this algorithm's (:mod:`.statistics`).
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .statistics import final_performance, mean_interval

REFERENCE = "steer"  # the algorithm whose probability of improvement over each other the table gives


def area_under_curve(runs: pd.DataFrame) -> pd.Series:
    """Per seed: the mean success over the evaluation points (trapezoids over env steps, divided by the span)."""
    def one(seed_rows):
        rows = seed_rows.sort_values("env_step")
        steps, success = rows["env_step"].to_numpy(float), rows["success_rate"].to_numpy(float)
        span = steps[-1] - steps[0]
        area = np.sum((success[1:] + success[:-1]) / 2 * np.diff(steps))
        return float(area / span) if span > 0 else float(success[-1])
    return runs.groupby("seed").apply(one, include_groups=False)


def comparison(metrics: pd.DataFrame, reference: str = REFERENCE) -> pd.DataFrame:
    """Per task and algorithm: success at the midpoint and end (mean, sd, t interval, IQM with its
    stratified bootstrap interval), the area under the curve, P(reference beats it), the intervention
    steps at the end and the run's wall time.

    The midpoint is the evaluation step nearest half the last one; ``metrics`` is the tidy table of
    :func:`steerbench.plots.run_curves.read_run_metrics`.
    """
    rows = []
    for task, task_runs in metrics.groupby("task", sort=False):
        finals = {}
        for algorithm, runs in task_runs.groupby("algorithm", sort=False):
            end = runs["env_step"].max()
            finals[algorithm] = runs[runs["env_step"] == end].sort_values("seed")["success_rate"].to_numpy()[:, None]
        summary = final_performance(finals, reference=reference if reference in finals else None)
        for algorithm, runs in task_runs.groupby("algorithm", sort=False):
            end = runs["env_step"].max()
            steps = sorted(runs["env_step"].unique())
            middle = min(steps, key=lambda step: abs(step - end / 2))
            at = lambda step, column: runs[runs["env_step"] == step][column]  # noqa: E731
            episodes = runs["eval_episodes"].iloc[0] if "eval_episodes" in runs else float("nan")
            _, end_low, end_high = mean_interval(at(end, "success_rate").to_numpy(),
                                                 episodes=None if np.isnan(episodes) else int(episodes))
            auc = area_under_curve(runs)
            stats = dict(summary[algorithm])
            if len(at(end, "success_rate")) < 2:  # one run at the end: no interval, rather than a point posing as one
                end_low = end_high = stats["iqm_low"] = stats["iqm_high"] = float("nan")
                stats["p_improvement_low"] = stats["p_improvement_high"] = float("nan")
            rows.append({
                "task": task, "algorithm": algorithm, "seeds": runs["seed"].nunique(),
                "mid_step": int(middle), "mid_success": at(middle, "success_rate").mean(),
                "mid_success_sd": at(middle, "success_rate").std(ddof=1),
                "end_step": int(end), "end_success": at(end, "success_rate").mean(),
                "end_success_sd": at(end, "success_rate").std(ddof=1),
                "end_success_low": end_low, "end_success_high": end_high,
                "end_iqm": stats["iqm"], "end_iqm_low": stats["iqm_low"], "end_iqm_high": stats["iqm_high"],
                "auc": auc.mean(), "auc_sd": auc.std(ddof=1),
                "p_reference_better": stats.get("p_improvement", float("nan")),
                "p_reference_better_low": stats.get("p_improvement_low", float("nan")),
                "p_reference_better_high": stats.get("p_improvement_high", float("nan")),
                "intervention_steps": at(end, "intervention_steps").mean(),
                "intervention_steps_sd": at(end, "intervention_steps").std(ddof=1),
                "wall_s": at(end, "wall_s").mean() if "wall_s" in runs else float("nan"),
            })
    return pd.DataFrame(rows)


def _pct(value: float) -> str:
    return "n/a" if pd.isna(value) else f"{value:.0%}"


def _fraction(value: float) -> str:
    return "n/a" if pd.isna(value) else f"{value:.2f}"


def _count(value: float) -> str:
    return "n/a" if pd.isna(value) else f"{value:.0f}"


def comparison_markdown(table: pd.DataFrame, labels: dict[str, str], caption: str,
                        reference: str = REFERENCE) -> str:
    """The comparison as a Markdown table, with a legend of its statistics and the figure's caption."""
    ref = labels.get(reference, reference)
    lines = [f"| task | algorithm | seeds | success at mid | success at end [95 % t] | end IQM [95 % bootstrap] "
             f"| AUC | P({ref} better) | intervention steps | wall time per run |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for row in table.itertuples():
        p_better = "—" if pd.isna(row.p_reference_better) else (
            f"{row.p_reference_better:.2f} [{_fraction(row.p_reference_better_low)}, "
            f"{_fraction(row.p_reference_better_high)}]")
        lines.append(
            f"| {row.task} | {labels.get(row.algorithm, row.algorithm)} | {row.seeds} | "
            f"{_pct(row.mid_success)} ± {_pct(row.mid_success_sd)} ({row.mid_step}) | "
            f"{_pct(row.end_success)} ± {_pct(row.end_success_sd)} [{_pct(row.end_success_low)}, "
            f"{_pct(row.end_success_high)}] ({row.end_step}) | "
            f"{_pct(row.end_iqm)} [{_pct(row.end_iqm_low)}, {_pct(row.end_iqm_high)}] | "
            f"{_pct(row.auc)} ± {_pct(row.auc_sd)} | {p_better} | "
            f"{row.intervention_steps:.0f} ± {_count(row.intervention_steps_sd)} | {row.wall_s / 60:.1f} min |")
    legend = (f"Mean ± sd over seeds (ddof 1), step in brackets; the end success's 95 % Student-t interval is "
              f"the curves' band; IQM: rliable's interquartile mean over runs with its stratified bootstrap "
              f"95 % interval (with 3 seeds the IQM is the mean and the interval close to the seeds' min-max, "
              f"docs/statistics.md); AUC: mean success over the curve; P({ref} better): rliable's probability "
              f"that a {ref} run beats a run of this algorithm, with its bootstrap interval.")
    return "\n".join(lines) + f"\n\n{legend}\n\n{caption}\n"


def intervention_rate_thirds(log: pd.DataFrame, total_steps: int) -> dict[str, float]:
    """A run's share of intervening steps in the first and the last third of training, and their ratio.

    ``log`` is the run's ``takeovers.parquet`` (every training step, ``learner_step`` + ``t`` its env
    step); the ratio is above 1 when the human takes over less as the learner improves (Fig. 16's test).
    """
    step = log["learner_step"].to_numpy() + log["t"].to_numpy()
    intervening = log["intervening"].to_numpy(bool)
    first, last = step < total_steps / 3, step >= 2 * total_steps / 3
    rate_first, rate_last = float(intervening[first].mean()), float(intervening[last].mean())
    return {"first_third": rate_first, "last_third": rate_last,
            "ratio": rate_first / rate_last if rate_last > 0 else float("inf")}
