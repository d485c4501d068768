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

import warnings
import zlib

import numpy as np
import pandas as pd

from .statistics import LEVEL

REFERENCE = "steer"
RESAMPLES = 10_000


def final_success(metrics: pd.DataFrame) -> pd.DataFrame:
    """Per task, algorithm and seed: the success at the run's last evaluation."""
    # sorted by seed too, so each cell's values come in seed order, and a resample picks the same seeds,
    # whatever order the runs were read in
    ordered = metrics.sort_values(["task", "algorithm", "seed", "env_step"], kind="stable")
    last = ordered.groupby(["task", "algorithm", "seed"], sort=True).tail(1)
    return last[["task", "algorithm", "seed", "success_rate", "env_step"]].reset_index(drop=True)


def _by_task(table: pd.DataFrame, algorithm: str, column: str) -> dict[str, np.ndarray]:
    rows = table[table["algorithm"] == algorithm]
    return {task: group[column].to_numpy(float) for task, group in rows.groupby("task", sort=True)}


def _stream(seed: int, *names: str) -> np.random.Generator:
    """The random stream of one (algorithm, task) cell, keyed by their names rather than by its place in a loop.

    So the resamples of a cell never change when runs of another task or
    another algorithm are added: a headline interval moves only where its own
    runs changed (one shared stream made every interval shift a little with
    each shipped run).
    """
    return np.random.default_rng([seed, *(zlib.crc32(name.encode()) for name in names)])


def _resampled_means(values: np.ndarray, resamples: int, rng: np.random.Generator) -> np.ndarray:
    """(resamples,): the mean of ``values`` resampled with replacement, ``resamples`` times."""
    return values[rng.integers(0, len(values), (resamples, len(values)))].mean(axis=1)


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
    found = list(dict.fromkeys(finals["algorithm"]))
    others = list(dict.fromkeys(a for a in [*[a for a in order if a in found], *found] if a != reference))
    samples = {a: _by_task(finals, a, "success_rate") for a in [reference, *others]}
    # per algorithm and task: the point (mean over seeds) and its resampled means
    points = {a: {t: v.mean() for t, v in per_task.items()} for a, per_task in samples.items()}
    draws = {a: {t: _resampled_means(v, resamples, _stream(seed, a, t)) for t, v in per_task.items()}
             for a, per_task in samples.items()}

    def over_tasks(name: str, on: list[str]) -> tuple[float, np.ndarray]:
        """(point, draws) of ``name``'s mean over the tasks ``on``, every task weighing the same."""
        return float(np.mean([points[name][t] for t in on])), np.mean([draws[name][t] for t in on], axis=0)

    rows = []
    for name in others:
        # on the tasks where both ran (a baseline whose runs on a task have not shipped yet keeps its row)
        common = [t for t in tasks if t in samples[name]]
        if common:
            rows.append(_improvement_row(name, over_tasks(reference, common), over_tasks(name, common), level, common))
    # the best other algorithm of each task, chosen afresh in every resample, on the tasks where another one ran
    # (a task whose baselines' runs have not shipped yet has none to be best)
    contested = [t for t in tasks if any(t in points[a] for a in others)]
    if contested:
        best = "best other per task"
        points[best] = {t: max(points[a][t] for a in others if t in points[a]) for t in contested}
        draws[best] = {t: np.max([draws[a][t] for a in others if t in draws[a]], axis=0) for t in contested}
        rows.append(_improvement_row(best, over_tasks(reference, contested), over_tasks(best, contested), level,
                                     contested))
    return pd.DataFrame(rows)


def _improvement_row(name: str, ours: tuple[float, np.ndarray], theirs: tuple[float, np.ndarray], level: float,
                     tasks: list[str]) -> dict:
    (s, s_draws), (b, b_draws) = ours, theirs
    value, kind = improvement(s, b)
    with np.errstate(divide="ignore", invalid="ignore"):
        draws = np.where(b_draws > 0, (s_draws - b_draws) / b_draws, np.nan) if kind == "relative" else s_draws - b_draws
    low, high = np.nanquantile(draws, [(1 - level) / 2, (1 + level) / 2])
    return {"baseline": name, "steer_success": s, "baseline_success": b, "difference": s - b,
            "improvement": value, "kind": kind,
            "low": float(low), "high": float(high), "tasks": ", ".join(tasks), "undefined_resamples": int(np.isnan(draws).sum())}


# success rates are multiples of 1/episodes and a mean over seeds of them may land a rounding error below a
# threshold it equals
TOLERANCE = 1e-9


def effort_to_threshold(runs: pd.DataFrame) -> tuple[float, bool]:
    """(intervention steps, reached) of one algorithm on one task: its mean curve over seeds against the threshold.

    ``runs`` holds the task's metrics rows of one algorithm with a ``threshold`` column.
    """
    curve = runs.groupby("env_step", sort=True)[["success_rate", "intervention_steps"]].mean()
    threshold = float(runs["threshold"].iloc[0])
    reached = curve[curve["success_rate"] >= threshold - TOLERANCE]
    if len(reached):
        return float(reached["intervention_steps"].iloc[0]), True
    return float(curve["intervention_steps"].iloc[-1]), False


def _resampled_efforts(runs: pd.DataFrame, threshold: float, resamples: int,
                       rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """(steps, reached), each (resamples,): :func:`effort_to_threshold` of the runs' seeds resampled with replacement."""
    # one (seed x env_step) grid for both columns, so they stay aligned where a seed lacks an evaluation
    grid = runs.groupby(["seed", "env_step"])[["success_rate", "intervention_steps"]].mean().unstack("env_step")
    success, steps = grid["success_rate"].to_numpy(float), grid["intervention_steps"].to_numpy(float)
    picks = rng.integers(0, len(success), (resamples, len(success)))
    with warnings.catch_warnings():  # an evaluation none of the picked seeds has: NaN, never reached there
        warnings.simplefilter("ignore", RuntimeWarning)
        mean_success, mean_steps = np.nanmean(success[picks], axis=1), np.nanmean(steps[picks], axis=1)
    hits = mean_success >= threshold - TOLERANCE
    first = hits.argmax(axis=1)
    return mean_steps[np.arange(resamples), first], hits.any(axis=1)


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
        by_algorithm = dict(list(task_rows.groupby("algorithm", sort=False)))
        ours, ours_reached = effort_to_threshold(by_algorithm[reference])
        our_steps, our_hits = _resampled_efforts(by_algorithm[reference], threshold, resamples,
                                                 _stream(seed, "effort", reference, task))
        for name, runs in by_algorithm.items():
            steps, reached = effort_to_threshold(runs)
            ratio = steps / ours if ours > 0 else np.nan
            finite = np.array([])
            if reached and ours_reached:
                their_steps, their_hits = (our_steps, our_hits) if name == reference else _resampled_efforts(
                    runs, threshold, resamples, _stream(seed, "effort", name, task))
                with np.errstate(divide="ignore", invalid="ignore"):
                    draws = np.where(their_hits & our_hits & (our_steps > 0), their_steps / our_steps, np.nan)
                finite = draws[np.isfinite(draws)]
            low, high = np.quantile(finite, [(1 - level) / 2, (1 + level) / 2]) if len(finite) else (np.nan, np.nan)
            rows.append({"task": task, "algorithm": name, "threshold": threshold, "reached": reached,
                         "intervention_steps": steps, "steer_reached": ours_reached, "ratio_to_steer": ratio,
                         "ratio_is_lower_bound": not reached, "low": float(low), "high": float(high),
                         "resamples_not_reaching": int(resamples - len(finite)) if reached and ours_reached else 0,
                         "seeds": runs["seed"].nunique()})
    return pd.DataFrame(rows)


def headline_markdown(improvements: pd.DataFrame, efforts: pd.DataFrame, labels: dict, share: float,
                      caption: str) -> str:
    """The two claims as a Markdown page."""
    lines = ["## Success: STEER's improvement in final success", "",
             "| over | tasks | STEER | baseline | S - B | improvement | 95 % interval |",
             "|---|---|---|---|---|---|---|"]
    for row in improvements.itertuples():
        label = labels.get(row.baseline, row.baseline)
        if row.kind == "relative":
            value, interval = f"{row.improvement:+.0%}", f"[{row.low:+.0%}, {row.high:+.0%}]"
        else:
            value = "no ratio (baseline at 0)"
            interval = f"[{row.low:+.2f}, {row.high:+.2f}]"
        lines.append(f"| {label} | {row.tasks} | {row.steer_success:.2f} | {row.baseline_success:.2f} | "
                     f"{row.difference:+.2f} | {value} | {interval} |")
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
    legend = ("Final success: the last evaluation of each run; S and B are means over tasks of the mean over seeds, "
              "on the tasks where both have runs (the row's tasks; the best other per task: every task where STEER "
              "and another algorithm have runs). "
              "Intervals: stratified bootstrap over tasks and seeds (runs resampled within each task, independently "
              f"per algorithm), {RESAMPLES} resamples, percentile. Effort: the mean curve over seeds first at or "
              "above the threshold; 'not reached' gives the total intervention steps of the budget as a lower bound.")
    return "\n".join(lines) + f"\n\n{legend}\n\n{caption}\n"
