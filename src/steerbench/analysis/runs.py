"""The runs' comparison at a glance: success at the budget's midpoint and end, and the human effort."""

from __future__ import annotations

import pandas as pd


def comparison(metrics: pd.DataFrame) -> pd.DataFrame:
    """Per task and algorithm: mean and standard deviation over seeds of success at the midpoint and at
    the end of the budget, of the intervention steps at the end, and of the run's wall time.

    The midpoint is the evaluation step nearest half the last one; ``metrics`` is the tidy table of
    :func:`steerbench.plots.run_curves.read_run_metrics`.
    """
    rows = []
    for (task, algorithm), runs in metrics.groupby(["task", "algorithm"], sort=False):
        end = runs["env_step"].max()
        steps = sorted(runs["env_step"].unique())
        middle = min(steps, key=lambda step: abs(step - end / 2))
        at = lambda step, column: runs[runs["env_step"] == step][column]  # noqa: E731
        rows.append({
            "task": task, "algorithm": algorithm, "seeds": runs["seed"].nunique(),
            "mid_step": int(middle), "mid_success": at(middle, "success_rate").mean(),
            "mid_success_sd": at(middle, "success_rate").std(ddof=0),
            "end_step": int(end), "end_success": at(end, "success_rate").mean(),
            "end_success_sd": at(end, "success_rate").std(ddof=0),
            "intervention_steps": at(end, "intervention_steps").mean(),
            "intervention_steps_sd": at(end, "intervention_steps").std(ddof=0),
            "wall_s": at(end, "wall_s").mean() if "wall_s" in runs else float("nan"),
        })
    return pd.DataFrame(rows)


def comparison_markdown(table: pd.DataFrame, labels: dict[str, str], caption: str) -> str:
    """The comparison as a Markdown table (mean ± sd over seeds), with its caption."""
    lines = ["| task | algorithm | seeds | success at mid | success at end | intervention steps | wall time per run |",
             "|---|---|---|---|---|---|---|"]
    for row in table.itertuples():
        lines.append(
            f"| {row.task} | {labels.get(row.algorithm, row.algorithm)} | {row.seeds} | "
            f"{row.mid_success:.0%} ± {row.mid_success_sd:.0%} ({row.mid_step}) | "
            f"{row.end_success:.0%} ± {row.end_success_sd:.0%} ({row.end_step}) | "
            f"{row.intervention_steps:.0f} ± {row.intervention_steps_sd:.0f} | {row.wall_s / 60:.1f} min |")
    return "\n".join(lines) + f"\n\n{caption}\n"
