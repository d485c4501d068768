"""The paper's two headline claims, measured on the runs, each with a stratified bootstrap interval.

1. **Success**: STEER's relative improvement in final success, (S - B) / B,
   over each other algorithm B and over the best of them per task (the paper:
   about 52 %).  S and B are the mean over tasks of each task's mean final
   success over seeds, so every task weighs the same whatever its seeds.
   Where B's final success is 0 the ratio does not exist and the absolute
   difference S - B is reported instead (``kind`` says which).
2. **Effort**: for each task, the threshold is a stated share of pi*'s test
   success (``threshold_share``, default one half).  An algorithm's effort is
   its mean cumulative intervention steps at the first evaluation where its
   mean success over seeds reaches the threshold; its ratio to STEER's is the
   paper's "about 2x".  An algorithm that never reaches it within the budget
   is reported as *not reached*, with its total intervention steps as the
   lower bound of its effort (and of the ratio), never dropped.

Intervals: rliable's stratified bootstrap (tasks are the strata; the runs of
each task are resampled with replacement, independently per algorithm, as
``rliable.library.StratifiedIndependentBootstrap``).  It is written out here
because the grid's tasks have different seed counts (5 on Lift, 3 on Can and
Square), which rliable's (runs x tasks) matrices cannot hold.  Percentile
intervals at ``LEVEL``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .statistics import LEVEL

REFERENCE = "steer"
RESAMPLES = 2000


def final_success(metrics: pd.DataFrame) -> pd.DataFrame:
    """Per task, algorithm and seed: the success at the run's last evaluation."""
    last = metrics.sort_values("env_step").groupby(["task", "algorithm", "seed"], sort=True).tail(1)
    return last[["task", "algorithm", "seed", "success_rate", "env_step"]].reset_index(drop=True)


def _by_task(table: pd.DataFrame, algorithm: str, column: str) -> dict[str, np.ndarray]:
    rows = table[table["algorithm"] == algorithm]
    return {task: group[column].to_numpy(float) for task, group in rows.groupby("task", sort=True)}


def _resample(per_task: dict[str, np.ndarray], rng: np.random.Generator) -> dict[str, np.ndarray]:
    return {task: values[rng.integers(0, len(values), len(values))] for task, values in per_task.items()}


def _task_mean(per_task: dict[str, np.ndarray]) -> float:
    return float(np.mean([values.mean() for values in per_task.values()]))


def improvement(s: float, b: float) -> tuple[float, str]:
    """(S - B) / B, or S - B where B is 0."""
    return ((s - b) / b, "relative") if b > 0 else (s - b, "absolute")


def success_improvements(metrics: pd.DataFrame, reference: str = REFERENCE, resamples: int = RESAMPLES,
                         seed: int = 0, level: float = LEVEL, order=()) -> pd.DataFrame:
    """One row per other algorithm, and one for the best other algorithm per task: the improvement and its interval.

    ``order`` lists algorithms in the order their rows should come (others follow as found).
    """
    finals = final_success(metrics)
    tasks = sorted(set(finals.loc[finals["algorithm"] == reference, "task"]))
    finals = finals[finals["task"].isin(tasks)]
    ours = _by_task(finals, reference, "success_rate")
    found = list(dict.fromkeys(finals["algorithm"]))
    others = [a for a in [*[a for a in order if a in found], *found] if a != reference]
    others = list(dict.fromkeys(others))
    samples = {a: _by_task(finals, a, "success_rate") for a in others}
    rows = []
    for name in others:
        if set(samples[name]) != set(ours):
            continue  # compared only on tasks where both ran
        rows.append(_improvement_row(name, ours, lambda draw: samples[name] if draw is None else
                                     _resample(samples[name], draw), resamples, seed, level))
    if others:
        def best_per_task(draw):
            chosen = {}
            for task in ours:
                candidates = [samples[a][task] for a in others if task in samples[a]]
                candidates = candidates if draw is None else [c[draw.integers(0, len(c), len(c))] for c in candidates]
                chosen[task] = max(candidates, key=np.mean)
            return chosen
        rows.append(_improvement_row("best other per task", ours, best_per_task, resamples, seed, level))
    return pd.DataFrame(rows)


def _improvement_row(name, ours, theirs, resamples, seed, level) -> dict:
    s, b = _task_mean(ours), _task_mean(theirs(None))
    value, kind = improvement(s, b)
    rng = np.random.default_rng(seed)
    draws = []
    for _ in range(resamples):
        s_draw, b_draw = _task_mean(_resample(ours, rng)), _task_mean(theirs(rng))
        draws.append((s_draw - b_draw) / b_draw if kind == "relative" and b_draw > 0 else
                     (s_draw - b_draw if kind == "absolute" else np.nan))
    draws = np.asarray(draws)
    low, high = np.nanquantile(draws, [(1 - level) / 2, (1 + level) / 2])
    return {"baseline": name, "steer_success": s, "baseline_success": b, "difference": s - b,
            "improvement": value, "kind": kind,
            "low": float(low), "high": float(high), "tasks": len(ours), "undefined_resamples": int(np.isnan(draws).sum())}


def effort_to_threshold(runs: pd.DataFrame) -> tuple[float, bool]:
    """(intervention steps, reached) of one algorithm on one task: its mean curve over seeds against the threshold.

    ``runs`` holds the task's metrics rows of one algorithm with a ``threshold`` column.
    """
    curve = runs.groupby("env_step", sort=True)[["success_rate", "intervention_steps"]].mean()
    threshold = float(runs["threshold"].iloc[0])
    reached = curve[curve["success_rate"] >= threshold]
    if len(reached):
        return float(reached["intervention_steps"].iloc[0]), True
    return float(curve["intervention_steps"].iloc[-1]), False


def effort_ratios(metrics: pd.DataFrame, thresholds: dict[str, float], reference: str = REFERENCE,
                  resamples: int = RESAMPLES, seed: int = 0, level: float = LEVEL, order=()) -> pd.DataFrame:
    """Per task and algorithm: intervention steps to the task's threshold, and the ratio to STEER's with its interval."""
    rank = {name: i for i, name in enumerate(order)}
    metrics = metrics.sort_values("algorithm", key=lambda names: names.map(lambda n: rank.get(n, len(rank))),
                                  kind="stable")
    rows = []
    for task, threshold in thresholds.items():
        task_rows = metrics[metrics["task"] == task].assign(threshold=threshold)
        if reference not in set(task_rows["algorithm"]):
            continue
        per_seed = {a: dict(list(g.groupby("seed"))) for a, g in task_rows.groupby("algorithm", sort=False)}
        ours, ours_reached = effort_to_threshold(task_rows[task_rows["algorithm"] == reference])
        rng = np.random.default_rng(seed)
        for name, seeds in per_seed.items():
            steps, reached = effort_to_threshold(pd.concat(seeds.values()))
            ratio = steps / ours if ours > 0 else np.nan
            draws = []
            if reached and ours_reached:
                for _ in range(resamples):
                    draw = lambda runs: pd.concat([runs[k] for k in rng.choice(list(runs), len(runs))])  # noqa: E731
                    theirs_steps, theirs_hit = effort_to_threshold(draw(seeds))
                    our_steps, our_hit = effort_to_threshold(draw(per_seed[reference]))
                    draws.append(theirs_steps / our_steps if theirs_hit and our_hit and our_steps > 0 else np.nan)
            draws = np.asarray(draws, float)
            finite = draws[np.isfinite(draws)]
            low, high = np.quantile(finite, [(1 - level) / 2, (1 + level) / 2]) if len(finite) else (np.nan, np.nan)
            rows.append({"task": task, "algorithm": name, "threshold": threshold, "reached": reached,
                         "intervention_steps": steps, "steer_reached": ours_reached, "ratio_to_steer": ratio,
                         "ratio_is_lower_bound": not reached, "low": float(low), "high": float(high),
                         "resamples_not_reaching": int(len(draws) - len(finite)), "seeds": len(seeds)})
    return pd.DataFrame(rows)


def headline_markdown(improvements: pd.DataFrame, efforts: pd.DataFrame, labels: dict, share: float,
                      caption: str) -> str:
    """The two claims as a Markdown page."""
    lines = ["## Success: STEER's improvement in final success", "",
             "| over | STEER | baseline | S - B | improvement | 95 % interval |", "|---|---|---|---|---|---|"]
    for row in improvements.itertuples():
        label = labels.get(row.baseline, row.baseline)
        if row.kind == "relative":
            value, interval = f"{row.improvement:+.0%}", f"[{row.low:+.0%}, {row.high:+.0%}]"
        else:
            value = "no ratio (baseline at 0)"
            interval = f"[{row.low:+.2f}, {row.high:+.2f}]"
        lines.append(f"| {label} | {row.steer_success:.2f} | {row.baseline_success:.2f} | {row.difference:+.2f} | "
                     f"{value} | {interval} |")
    lines += ["", f"## Effort: intervention steps to reach {share:.0%} of pi*'s test success", "",
              "| task | algorithm | threshold | intervention steps | ratio to STEER | 95 % interval |",
              "|---|---|---|---|---|---|"]
    for row in efforts.itertuples():
        label = labels.get(row.algorithm, row.algorithm)
        if not row.reached:
            steps, ratio = f"not reached (> {row.intervention_steps:.0f})", (
                f"> {row.ratio_to_steer:.2f}" if row.steer_reached and np.isfinite(row.ratio_to_steer) else "n/a")
        elif not row.steer_reached:
            steps, ratio = f"{row.intervention_steps:.0f}", "STEER not reached"
        else:
            steps, ratio = f"{row.intervention_steps:.0f}", f"{row.ratio_to_steer:.2f}"
        interval = f"[{row.low:.2f}, {row.high:.2f}]" if np.isfinite(row.low) else ""
        lines.append(f"| {row.task} | {label} | {row.threshold:.2f} | {steps} | {ratio} | {interval} |")
    legend = ("Final success: the last evaluation of each run; S and B are means over tasks of the mean over seeds. "
              "Intervals: stratified bootstrap over tasks and seeds (runs resampled within each task, independently "
              f"per algorithm), {RESAMPLES} resamples, percentile. Effort: the mean curve over seeds first at or "
              "above the threshold; 'not reached' gives the total intervention steps of the budget as a lower bound.")
    return "\n".join(lines) + f"\n\n{legend}\n\n{caption}\n"
