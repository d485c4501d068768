"""The algorithms under each model of the human: Figs. 11, 12, 16 and Table 3.

The paper asks whether a simulated human ranks the algorithms as real people
do.  Here the *reference* humans are real people's runs (human ``person``) on a
task where every algorithm has one, and the synthetic panel intervening live in
the loop (human model ``panel``) elsewhere (``plots/reference.py``); every
caption says which was used where.

- Fig. 11: success against env steps, one row of panels per human model
  (a gating model with pi_h correcting), one column per task; Fig. 18 is
  drawn the same way (HG-DAgger with and without the demos beside STEER,
  the reference humans and the default simulated human as its rows).
- Table 3: each algorithm's final success (the last evaluation, mean over
  seeds and tasks) and area under the curve under each human model, and its
  rank by each (1 = best; ties share the mean rank).
- Fig. 12: the Spearman correlation between each model's ranking and the
  reference humans' ranking, by final success and by area under the curve.
- Fig. 16: the intervention rate (share of the last ``runs.rate_window``
  training steps under takeover) against env steps, each simulated model
  beside the reference.

Table 3 and Fig. 12 also show the paper's own Table 3 (``PAPER_TABLE3``) and
the Spearman correlations it implies, beside ours: the paper ranks four
algorithms under real people and four gating models; where our reference is
the synthetic panel, the two reference columns measure different humans.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ..analysis.runs import area_under_curve
from ..errors import InputError
from ..runs.mixture import PERSON
from .common import finish_figure, markdown_page, note_empty_cell, save_figure, shared_legend
from .reference import PANEL, ReferenceHumans, resolve_reference
from .registry import compared_cells
from .run_curves import (TASK_ORDER, algorithm_labels, algorithm_styles, curve_summary, draw_mean_curves,
                         missing_runs_text, parse_run_name, read_run_metrics, runs_caption)

REFERENCE = PANEL  # the reference humans' key in the tables: the panel, or real people where they have runs
HUMAN_LABELS = {"perfect_expert": "perfect expert (pi* corrects)", "stagnation_rates": "stagnation (rates fit)"}


def compared_text(metrics: pd.DataFrame, missing: list[dict]) -> str:
    """The footnote's sentence on what ``Target.drawn_runs`` kept of the grid, where it kept a comparison."""
    shown = metrics[["task", "algorithm", "human"]].drop_duplicates().to_dict("records")
    if not compared_cells([*missing, *shown]):
        return ""
    return (" Shown: each task's algorithms that the grid runs there under two or more of these human models "
            "(the others, under the default human only, are in Figs. 5 and 10).")


def human_label(human: str, reference: ReferenceHumans | None = None) -> str:
    """A human model's name in a legend, row label or column header (the reference's says who it is)."""
    if human == REFERENCE:
        return (reference or ReferenceHumans()).label
    return HUMAN_LABELS.get(human, human)


# The paper's Table 3 (Appendix A.3): the ranks (1 = best) of four algorithms over its two robomimic tasks under
# real people intervening and under four simulated gating models, as printed.  Its reference column is real
# people, keyed here by our reference's name so that `spearman` compares the paper's rankings the way it does ours.
PAPER_TABLE3 = {
    REFERENCE: {"steer": 1, "steer_no_decay": 2, "hg_dagger": 3, "hil": 4},
    "stagnation": {"steer": 1, "steer_no_decay": 2, "hg_dagger": 3, "hil": 4},
    "q_value": {"steer": 3, "steer_no_decay": 1, "hg_dagger": 2, "hil": 4},
    "action_diff": {"steer": 1, "steer_no_decay": 3, "hg_dagger": 2, "hil": 4},
    "random": {"steer": 1, "steer_no_decay": 3, "hg_dagger": 4, "hil": 2},
}
PAPER_ALGORITHMS = tuple(PAPER_TABLE3[REFERENCE])


def paper_rankings() -> pd.DataFrame:
    """The paper's Table 3 as a :func:`rankings` table (success ranks only: it gives no AUC ranks)."""
    rows = [{"human": human, "algorithm": algorithm, "final_success": -float(rank), "auc": np.nan,
             "rank_final": float(rank)} for human, ranks in PAPER_TABLE3.items() for algorithm, rank in ranks.items()]
    return pd.DataFrame(rows)


def _shown(target, sources) -> tuple[pd.DataFrame, ReferenceHumans | None]:
    """The runs the target draws, one reference per task (where it shows the reference), and who that is."""
    metrics = read_run_metrics(sources.runs)
    metrics = metrics[metrics["algorithm"].isin(target.algorithms)]
    reference = None
    if REFERENCE in target.humans:
        metrics, reference = resolve_reference(metrics)
    metrics = metrics[metrics["human"].isin(target.humans)]
    if metrics.empty:
        raise InputError(f"{target.name}: none of the runs is of {list(target.algorithms)} under {list(target.humans)}")
    return metrics, reference


def _caption(metrics: pd.DataFrame, scale: str, sources, what: str, reference: ReferenceHumans | None) -> str:
    """The footnote: scale and seeds, what is drawn, who the reference humans are (where shown), the missing runs."""
    missing = [parse_run_name(name) for name in sources.missing]
    missing = missing_runs_text(reference.awaited(missing) if reference else missing, sources.no_expert)
    said = reference.text if reference else None
    return " ".join(filter(None, [runs_caption(metrics, scale, reference), what, said, missing]))


def _order(names, preferred) -> list[str]:
    return [n for n in preferred if n in set(names)] + sorted(set(names) - set(preferred))


def render_fig11(target, sources, out_stem: Path, scale: str) -> list[Path]:
    """Success against env steps: a row per human model and a column per task, or, on one task, a panel per
    human model in rows of at most four (the lite block runs the gating models on Lift alone)."""
    metrics, reference = _shown(target, sources)
    humans = _order(metrics["human"], target.humans)
    tasks = _order(metrics["task"], TASK_ORDER)
    one_task = len(tasks) == 1
    columns = min(4, len(humans)) if one_task else len(tasks)
    cells = ({(human, tasks[0]): divmod(i, columns) for i, human in enumerate(humans)} if one_task else
             {(human, task): (i, j) for i, human in enumerate(humans) for j, task in enumerate(tasks)})
    n_rows = max(i for i, _ in cells.values()) + 1
    styles = algorithm_styles(metrics)
    # one task: every panel has its own step axis, since a panel above an empty slot is its column's lowest
    fig, axes = plt.subplots(n_rows, columns, figsize=(3.6 * columns + 1.8, 2.3 * n_rows + 0.6), squeeze=False,
                             sharex=False if one_task else "col", sharey=True)
    if one_task:
        for ax in axes.flat[len(humans):]:
            ax.set_visible(False)
    rows = []
    for human in humans:
        summary = curve_summary(metrics[metrics["human"] == human])
        for task in tasks:
            i, j = cells[(human, task)]
            ax = axes[i][j]
            drawn = draw_mean_curves(ax, summary, task, target.algorithms, styles, linewidth=1.4, alpha=0.15)
            if not drawn:
                note_empty_cell(ax, f"no {task} runs under\n{human_label(human, reference)}")
            rows += [{"human": human, "task": task, "algorithm": algorithm, "final": float(curve["mean"].iloc[-1]),
                      "seeds": int(curve["seeds"].iloc[-1])} for algorithm, curve in drawn.items()]
            ax.set_ylim(-0.03, 1.03)
            ax.grid(alpha=0.3)
            if one_task:
                ax.set_title(f"{task.capitalize()}: {human_label(human, reference)}", fontsize=8)
            elif i == 0:
                ax.set_title(task.capitalize())
            if j == 0:
                ax.set_ylabel("success" if one_task else f"{human_label(human, reference)}\nsuccess", fontsize=8)
            if (i + 1, j) not in cells.values():  # the lowest panel of its column
                ax.set_xlabel("environment steps")
    shared_legend(fig, axes, fontsize=7)
    panels_text = target.options.get("rows", "Rows: the human model intervening (a gating model deciding when, "
                                     "pi_h correcting).")
    if one_task:
        panels_text = panels_text.replace("Rows:", "Panels:", 1)
    missing = [parse_run_name(name) for name in sources.missing]
    caption = _caption(metrics, scale, sources, panels_text + compared_text(metrics, missing), reference)
    finish_figure(fig, target.title, caption, right=0.84)
    written = save_figure(fig, out_stem)
    labels = algorithm_labels(metrics)
    lines = ["| human model | task | algorithm | final success | seeds |", "|---|---|---|---|---|"]
    lines += [f"| {human_label(r['human'], reference)} | {r['task']} | {labels.get(r['algorithm'], r['algorithm'])} | "
              f"{r['final']:.2f} | {r['seeds']} |" for r in rows]
    markdown = markdown_page(out_stem, target.title, lines, caption)
    return [*written, markdown]


def ranked_tasks(metrics: pd.DataFrame) -> pd.DataFrame:
    """The runs on the tasks where every algorithm has runs under every human model (else on the fullest task)."""
    cells = metrics.groupby(["human", "algorithm"])["task"].agg(set)
    tasks = set.intersection(*cells)
    if not tasks:
        counts = metrics.groupby("task")[["human", "algorithm"]].apply(lambda m: len(m.drop_duplicates()))
        tasks = {counts.idxmax()}
    return metrics[metrics["task"].isin(tasks)]


def matched_seeds(metrics: pd.DataFrame) -> pd.DataFrame:
    """The runs of each (task, algorithm) on the seeds it has under every human model it ran under.

    The default human's grid has 5 Lift seeds and the human-model block 3, shipped one at a time: ranked on
    all of them, one column's mean would be over seeds 0-4 and the next over seed 0 alone, and a rank could
    move between columns with the seeds rather than with the human model.
    """
    seeds = metrics.groupby(["task", "algorithm", "human"])["seed"].agg(set)
    common = seeds.groupby(level=["task", "algorithm"]).agg(lambda sets: set.intersection(*sets))
    keep = [seed in common[(task, algorithm)]
            for task, algorithm, seed in zip(metrics["task"], metrics["algorithm"], metrics["seed"])]
    return metrics[keep]


def rankings(metrics: pd.DataFrame) -> pd.DataFrame:
    """Per human model and algorithm: final success and AUC (mean over tasks of the mean over seeds), their ranks.

    Only the tasks where every algorithm has runs under every human model count, so that each mean is over the
    same tasks: an algorithm with runs on one task more is not ranked on a different average (the lite grid has
    Can runs under the default human only, and ships them one at a time).  Where no task has them all, the
    task with the most (human, algorithm) cells is used, and the cells without it are left out.
    ``ranked_on`` names the tasks.  Likewise each algorithm is scored on the same seeds under every human model
    (:func:`matched_seeds`).
    """
    metrics = matched_seeds(ranked_tasks(metrics))
    rows = []
    for (human, algorithm, task), runs in metrics.groupby(["human", "algorithm", "task"], sort=True):
        last = runs.sort_values("env_step").groupby("seed").tail(1)
        rows.append({"human": human, "algorithm": algorithm, "task": task,
                     "final_success": float(last["success_rate"].mean()),
                     "auc": float(area_under_curve(runs).mean()), "seeds": int(runs["seed"].nunique())})
    per_task = pd.DataFrame(rows)
    table = per_task.groupby(["human", "algorithm"], as_index=False).agg(
        final_success=("final_success", "mean"), auc=("auc", "mean"), tasks=("task", "nunique"),
        seeds=("seeds", "min"))
    table["ranked_on"] = ", ".join(sorted(set(metrics["task"])))
    table["rank_final"] = table.groupby("human")["final_success"].rank(ascending=False, method="average")
    table["rank_auc"] = table.groupby("human")["auc"].rank(ascending=False, method="average")
    # beside the paper's Table 3: the rank among the paper's four algorithms only, and the paper's rank
    papers_four = table["algorithm"].isin(PAPER_ALGORITHMS)
    table["rank_final_of_paper_four"] = table[papers_four].groupby("human")["final_success"].rank(
        ascending=False, method="average")
    table["paper_rank_final"] = [PAPER_TABLE3.get(h, {}).get(a, np.nan) for h, a in zip(table["human"],
                                                                                      table["algorithm"])]
    return table


def spearman(table: pd.DataFrame, reference: str = REFERENCE) -> pd.DataFrame:
    """Per human model: the Spearman correlation of its ranks with the reference's (over the algorithms both ran)."""
    if reference not in set(table["human"]):
        raise InputError(f"the rankings need the reference humans' runs (human model {reference!r}); none given")
    ref = table[table["human"] == reference].set_index("algorithm")
    rows = []
    for human, ranks in table.groupby("human", sort=False):
        if human == reference:
            continue
        ranks = ranks.set_index("algorithm")
        common = sorted(set(ranks.index) & set(ref.index))
        row = {"human": human, "algorithms": len(common)}
        for key, column in (("final", "final_success"), ("auc", "auc")):  # re-ranked over the common algorithms
            a, b = ranks.loc[common, column], ref.loc[common, column]
            defined = len(common) > 1 and a.nunique() > 1 and b.nunique() > 1
            row[f"spearman_{key}"] = float(a.corr(b, method="spearman")) if defined else np.nan
        rows.append(row)
    return pd.DataFrame(rows)


def complete_cells(metrics: pd.DataFrame, missing: list[dict], reference: ReferenceHumans | None = None
                   ) -> tuple[pd.DataFrame, str]:
    """The runs of the (human model, task) cells none of whose grid runs is missing, and a sentence on the rest.

    A cell ranked while some of its runs have not shipped would be ranked on the seeds that have, and
    :func:`matched_seeds` would then cut every other column of those algorithms to the same seeds: one
    shipped run of a new gate would turn a table of 3-seed ranks into 1-seed ranks.  So a column waits
    for all its runs (the caption says which wait, and how many have shipped).
    """
    waiting: dict[tuple[str, str], int] = {}
    for run in reference.awaited(missing) if reference else missing:
        waiting[(run["human"], run["task"])] = waiting.get((run["human"], run["task"]), 0) + 1
    cells = pd.Series(list(zip(metrics["human"], metrics["task"])), index=metrics.index)
    shipped = metrics.drop_duplicates(["human", "task", "algorithm", "seed"]).groupby(["human", "task"]).size()
    held = [f"{human_label(human, reference)} on {task} ({shipped[(human, task)]} of {shipped[(human, task)] + n} runs)"
            for (human, task), n in sorted(waiting.items()) if (human, task) in shipped.index]
    text = f"Not ranked until all their runs have shipped: {', '.join(held)}." if held else ""
    return metrics[~cells.isin(list(waiting))], text


def _ranked(target, sources) -> tuple[pd.DataFrame, pd.DataFrame, ReferenceHumans | None, str]:
    """(rankings, the runs they were made on (tasks and seeds): what the caption's seed counts describe,
    who the reference humans are, which columns wait for runs still missing)."""
    metrics, reference = _shown(target, sources)
    metrics, waiting = complete_cells(metrics, [parse_run_name(name) for name in sources.missing], reference)
    if metrics.empty:
        raise InputError(f"{target.name}: no human model has all its runs yet ({waiting})")
    ranked = matched_seeds(ranked_tasks(metrics))
    reference = reference.on_tasks(set(ranked["task"])) if reference else None  # the caption speaks of these only
    table = rankings(ranked)
    if reference:
        table = table.assign(reference_humans=table["human"].map({REFERENCE: reference.who}))
    return table, ranked, reference, waiting


def render_table3(target, sources, out_stem: Path, scale: str) -> list[Path]:
    from ..fileio import atomic_write_text

    table, metrics, reference, waiting = _ranked(target, sources)
    humans = _order(table["human"], target.humans)
    styles = algorithm_styles(metrics)
    labels = algorithm_labels(metrics)
    csv = out_stem.with_suffix(".csv")
    atomic_write_text(csv, table.assign(scale=scale).to_csv(index=False))
    algorithms = _order(table["algorithm"], target.algorithms)
    header = "| algorithm | " + " | ".join(human_label(h, reference) for h in humans) + " |"
    lines = [header, "|---|" + "---|" * len(humans)]
    for algorithm in algorithms:
        cells = []
        for human in humans:
            row = table[(table["human"] == human) & (table["algorithm"] == algorithm)]
            if row.empty:
                cells.append("")
                continue
            r = row.iloc[0]
            seeds = f"{r['seeds']} seed" + ("" if r["seeds"] == 1 else "s")
            cells.append(f"{r['rank_final']:g} ({r['final_success']:.2f}, {seeds}; AUC rank {r['rank_auc']:g})")
        lines.append(f"| {labels.get(algorithm, algorithm)} | " + " | ".join(cells) + " |")
    lines += ["", *_beside_the_paper(table, labels, reference)]
    caption = _caption(metrics, scale, sources,
                       "Rank by final success (1 = best; the mean final success over tasks and its seed count in "
                       "brackets) and rank by area under the curve, under each human model, over the tasks with runs "
                       f"of every algorithm under every human model ({table['ranked_on'].iloc[0]}) and, per "
                       "algorithm, the seeds it has under every one of them. Beside the paper: our rank among the "
                       "paper's four algorithms, then the paper's rank (its Table 3, over its two robomimic tasks; its "
                       f"reference is real people, ours {(reference or ReferenceHumans()).who}); - where our runs are "
                       f"missing. {waiting}".strip(), reference)
    markdown_page(out_stem, target.title, lines, caption)
    return [csv, out_stem.with_suffix(".md")]


def _beside_the_paper(table: pd.DataFrame, labels: dict, reference: ReferenceHumans | None) -> list[str]:
    """Table 3's second part: per paper algorithm and paper column, 'ours / the paper's' rank among its four."""
    humans = list(PAPER_TABLE3)
    ours = human_label(REFERENCE, reference).removeprefix("reference (").removesuffix(")")
    header = ["**Beside the paper's Table 3** (rank among its four algorithms: ours / the paper's)", "",
              "| algorithm | " + " | ".join(f"reference (ours: {ours}; the paper: real people)"
                                          if h == REFERENCE else human_label(h) for h in humans) + " |",
              "|---|" + "---|" * len(humans)]
    ours = table.set_index(["human", "algorithm"])["rank_final_of_paper_four"]
    rows = []
    for algorithm in PAPER_ALGORITHMS:
        cells = [f"{ours[(h, algorithm)]:g}" if (h, algorithm) in ours.index else "-" for h in humans]
        rows.append(f"| {labels.get(algorithm, algorithm)} | "
                    + " | ".join(f"{mine} / {PAPER_TABLE3[h][algorithm]}" for mine, h in zip(cells, humans)) + " |")
    return header + rows


def render_fig12(target, sources, out_stem: Path, scale: str) -> list[Path]:
    def no_reference(given: str) -> InputError:
        not_shipped = [name for name in sources.missing if f"/{REFERENCE}/" in name]
        return InputError(f"{target.name}: the correlations need the reference humans' runs (human model "
                          f"{REFERENCE!r}), and {given} ({len(not_shipped)} not shipped yet"
                          + (f", e.g. {not_shipped[0]}" if not_shipped else "") + "); recompute them with: snakemake "
                          f"--cores 2 {out_stem}.pdf --config scale={scale}")

    if not any(f"/{REFERENCE}/" in str(run) or f"/{PERSON}/" in str(run) for run in sources.runs):
        raise no_reference("none is among the runs given")
    table, metrics, reference, waiting = _ranked(target, sources)
    if REFERENCE not in set(table["human"]):
        raise no_reference(f"they are not all there yet: {waiting or 'none on the ranked tasks'}")
    correlations = spearman(table)
    humans = _order(correlations["human"], target.humans)
    correlations = correlations.set_index("human").loc[humans].reset_index()
    fig, ax = plt.subplots(figsize=(max(5.0, 0.9 * len(humans) + 2.0), 3.4))
    x = np.arange(len(humans))
    ax.bar(x - 0.2, correlations["spearman_final"].fillna(0), 0.4, label="by final success", color="#0072B2")
    ax.bar(x + 0.2, correlations["spearman_auc"].fillna(0), 0.4, label="by area under the curve", color="#E69F00")
    papers = spearman(paper_rankings()).set_index("human")["spearman_final"]
    paper_x = [i for i, human in enumerate(humans) if human in papers.index]
    ax.scatter([x[i] - 0.2 for i in paper_x], [papers[humans[i]] for i in paper_x], marker="D", s=22, color="black",
               zorder=3, label="the paper (by success; reference: real people)")
    ax.set_xticks(x, [human_label(h, reference) for h in humans], rotation=30, ha="right", fontsize=8)
    ax.set_ylim(-1.05, 1.05)
    ax.axhline(0, color="black", lw=0.8)
    ax.set_ylabel("Spearman rank correlation\nwith the reference ranking")
    shared_legend(fig, [ax], fontsize=7)  # beside the axes: a negative bar would run under a legend inside
    ax.grid(alpha=0.3, axis="y")
    caption = _caption(metrics, scale, sources, "Each simulated model's ranking of the algorithms against the "
                       f"reference humans' ranking (Table 3), on {table['ranked_on'].iloc[0]}, each algorithm "
                       "on the seeds it has under every human model; an undefined "
                       "correlation (all tied, or fewer than two algorithms in common) is drawn at 0. Diamonds: the "
                       "correlations the paper's Table 3 gives (four algorithms, its two robomimic tasks, real people "
                       f"as the reference). {waiting}".strip(), reference)
    finish_figure(fig, target.title, caption)
    written = save_figure(fig, out_stem)
    lines = ["| human model | algorithms | Spearman (final success) | Spearman (AUC) | the paper (final success) |",
             "|---|---|---|---|---|"]
    def shown(value, algorithms):
        if not np.isnan(value):
            return f"{value:+.2f}"
        return "undefined (fewer than 2 algorithms in common)" if algorithms < 2 else "undefined (ties)"

    def paper(human):
        return f"{papers[human]:+.2f}" if human in papers.index else "not in the paper"

    lines += [f"| {human_label(r.human, reference)} | {r.algorithms} | {shown(r.spearman_final, r.algorithms)} | "
              f"{shown(r.spearman_auc, r.algorithms)} | {paper(r.human)} |" for r in correlations.itertuples()]
    markdown = markdown_page(out_stem, target.title, lines, caption)
    return [*written, markdown]


def render_fig16(target, sources, out_stem: Path, scale: str) -> list[Path]:
    """Intervention rate against env steps: per task and algorithm, a curve per human model, the reference dashed.

    The algorithms wrap into rows of at most four panels, one block of rows per task, so that eight algorithms
    on three tasks stay a page tall rather than eight panels tall.
    """
    metrics, reference = _shown(target, sources)
    tasks = _order(metrics["task"], TASK_ORDER)
    # each task's block: the algorithms it has runs of, or is waiting for
    missing = [parse_run_name(name) for name in sources.missing]
    algorithms_on = {task: _order(set(metrics.loc[metrics["task"] == task, "algorithm"])
                                  | {run["algorithm"] for run in missing if run["task"] == task}, target.algorithms)
                     for task in tasks}
    humans = _order(metrics["human"], target.humans)
    palette = ["#000000", "#D55E00", "#0072B2", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#999999", "#F0E442"]
    colour = {human: ("#000000" if human == REFERENCE else palette[1 + i % (len(palette) - 1)])
              for i, human in enumerate(h for h in humans)}
    columns = min(4, max(len(algorithms) for algorithms in algorithms_on.values()))
    rows_of = {task: -(-len(algorithms_on[task]) // columns) for task in tasks}
    n_rows = sum(rows_of.values())
    fig, axes = plt.subplots(n_rows, columns, squeeze=False, sharey=True,
                             figsize=(2.6 * columns + 2.0, 2.1 * n_rows + 0.6))
    styles = algorithm_styles(metrics)
    rows = []
    first_row = 0
    for task in tasks:
        algorithms = algorithms_on[task]
        for k in range(rows_of[task] * columns):
            ax = axes[first_row + k // columns][k % columns]
            if k >= len(algorithms):
                ax.set_visible(False)
                continue
            algorithm = algorithms[k]
            shown = metrics[(metrics["algorithm"] == algorithm) & (metrics["task"] == task)]
            if shown.empty:
                note_empty_cell(ax, f"no {task} runs of\n{styles[algorithm][0]}")
                ax.set_xticks([])  # no steps to show (x is not shared here, so the other panels keep theirs)
            for human in humans:
                runs = shown[shown["human"] == human]
                curve = curve_summary(runs, value="intervention_rate") if len(runs) else pd.DataFrame()
                if curve.empty:
                    continue
                ax.plot(curve["x"], curve["mean"], color=colour[human], lw=1.4, ls="--" if human == REFERENCE else "-",
                        label=human_label(human, reference))
                rows.append({"algorithm": algorithm, "task": task, "human": human,
                             "first": float(curve["mean"].iloc[1] if len(curve) > 1 else curve["mean"].iloc[0]),
                             "last": float(curve["mean"].iloc[-1])})
            ax.grid(alpha=0.3)
            ax.set_title(f"{task.capitalize()}: {styles[algorithm][0]}", fontsize=8)
            if k % columns == 0:
                ax.set_ylabel("intervention rate", fontsize=8)
            if k + columns >= len(algorithms):  # the lowest panel of its column in this task's block
                ax.set_xlabel("environment steps", fontsize=8)
        first_row += rows_of[task]
    shared_legend(fig, axes, fontsize=7)
    windows = sorted(set(metrics["rate_window"].dropna().astype(int)))
    window = "/".join(str(w) for w in windows) or "rate_window"
    caption = _caption(metrics, scale, sources, f"Intervention rate: the share of the last {window} training "
                       f"steps under a takeover, at each evaluation; mean over seeds.{compared_text(metrics, missing)}",
                       reference)
    finish_figure(fig, target.title, caption, right=0.8)
    written = save_figure(fig, out_stem)
    labels = algorithm_labels(metrics)
    lines = ["| algorithm | task | human model | rate at the first evaluation after 0 | rate at the end |",
             "|---|---|---|---|---|"]
    lines += [f"| {labels.get(r['algorithm'], r['algorithm'])} | {r['task']} | {human_label(r['human'], reference)} | "
              f"{r['first']:.3f} | {r['last']:.3f} |" for r in rows]
    markdown = markdown_page(out_stem, target.title, lines, caption)
    return [*written, markdown]
