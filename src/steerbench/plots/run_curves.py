"""Learning curves of the runs (Fig. 5 and its kin): success against env steps, one panel per task.

Reads only the runs' ``metrics.csv`` files; which run each is comes from its
path, ``.../runs/<task>/<algorithm>/<human>/seed<n>/metrics.csv`` (docs/architecture.md,
"Names").  Each algorithm is drawn as the mean over seeds with a 95 %
Student-t band (:func:`steerbench.analysis.statistics.mean_interval`, its
simulated coverage at the figure's seed count in the caption), in a colour
fixed per algorithm across every figure.  The evaluation episodes per point
come from the ``run.json`` beside each ``metrics.csv``.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd

from ..analysis.statistics import band_coverage, mean_interval
from ..config import NAME
from ..errors import InputError
from ..provenance import RUN_PROTOCOL
from .common import finish_figure, note_empty_cell, save_figure, shared_legend
from .paper_table4 import paper_value
from .reference import PANEL, ReferenceHumans, resolve_reference
from .registry import TASK_ORDER, ordered_tasks, runs_text

# A run's folder under runs/: task/algorithm/human/seed<n>.
RUN_NAME = rf"(?P<task>{NAME})/(?P<algorithm>{NAME})/(?P<human>{NAME})/seed(?P<seed>\d+)"


def run_file_pattern(file: str) -> re.Pattern:
    """Matches the path of one run's ``file`` (metrics.csv, run.json, ...), capturing the run's parts."""
    return re.compile(rf"runs/{RUN_NAME}/{re.escape(file)}$")


RUN_PATH = run_file_pattern("metrics.csv")
METRIC_COLUMNS = ("env_step", "success_rate", "interventions", "intervention_steps")
# name: (legend label, colour) of the registered algorithms (algorithms/, `@register(name, label, colour)`),
# the Okabe-Ito colour-blind-safe palette; a mirror, because plotting cannot import the registry (it would
# load JAX).  A test keeps each entry equal to the registry's and asks for one for every algorithm a target
# of plots/registry.py shows.  Each run also records its algorithm's label and colour in run.json, which
# take precedence, so a figure drawing runs of an algorithm without an entry still labels it right.
ALGORITHM_STYLE = {
    "steer": ("STEER", "#D55E00"),
    "steer_no_decay": ("STEER w/o decay", "#E69F00"),
    "hil": ("HIL", "#0072B2"),
    "hg_dagger": ("HG-DAgger", "#009E73"),
    "hg_dagger_no_offline": ("HG-DAgger (no offline)", "#7FC9B3"),
    "rlif": ("RLIF", "#CC79A7"),
    "rlif_task_reward": ("RLIF + task reward", "#E5B8D3"),
    "pvp": ("PVP", "#56B4E9"),
    "iwr": ("IWR", "#000000"),
    "sirius": ("SIRIUS", "#999999"),
}


def read_run_metrics(paths) -> pd.DataFrame:
    """One tidy table (task, algorithm, human, seed, env_step, success_rate, ...) from runs' metrics.csv files."""
    frames = []
    for path in paths:
        match = RUN_PATH.search(Path(path).as_posix())
        if not match:
            raise InputError(f"{path}: not a run's metrics.csv (expected .../runs/<task>/<algorithm>/<human>/seed<n>/metrics.csv)")
        table = pd.read_csv(path)
        missing = [c for c in METRIC_COLUMNS if c not in table.columns]
        if missing:
            raise InputError(f"{path}: missing column(s) {missing}; expected a run's metrics.csv")
        record = run_record(path)
        frames.append(table.assign(task=match["task"], algorithm=match["algorithm"], human=match["human"],
                                   seed=int(match["seed"]), eval_episodes=evaluation_episodes(record, path),
                                   protocol=int(record.get("protocol", 1)) if record else float("nan"),
                                   pi_star_success=_pi_star_success(record),
                                   rl_core=_rl_core(record), budget=_run_protocol(record).get("total_steps"),
                                   rate_window=_run_protocol(record).get("rate_window"),
                                   label=(record.get("algorithm_style") or {}).get("label") if record else None,
                                   colour=(record.get("algorithm_style") or {}).get("colour") if record else None))
    if not frames:
        raise InputError("no runs' metrics.csv given")
    return pd.concat(frames, ignore_index=True)


def _run_protocol(record: dict | None) -> dict:
    """The ``settings.runs`` block of a run's record (budget, RL core, ...); {} without a record."""
    return ((record or {}).get("settings") or {}).get("runs") or {}


def _rl_core(record: dict | None) -> str | None:
    """The SAC core a run's settings give (what every SAC-based learner of the run's scale uses)."""
    sac = _run_protocol(record).get("sac")
    if not sac:
        return None
    widths = "x".join(str(w) for w in sac.get("hidden_dims", []))
    return f"UTD {sac.get('utd_ratio')}, {sac.get('num_qs')} critics, {widths} MLPs"


FALLBACK_COLOURS = ("#332288", "#88CCEE", "#44AA99", "#117733", "#DDCC77", "#882255", "#AA4499")  # Tol's muted


def algorithm_styles(metrics: pd.DataFrame | None = None) -> dict[str, tuple[str, str]]:
    """name -> (label, colour) for every algorithm of ``metrics``: what its runs recorded in run.json,
    else the registry's mirror above, else its name and the next colour of a fallback palette."""
    styles = dict(ALGORITHM_STYLE)
    if metrics is not None and "label" in metrics:
        for name, rows in metrics.groupby("algorithm", sort=False):
            label, colour = rows["label"].dropna(), rows["colour"].dropna()
            if len(label) and len(colour):
                styles[name] = (str(label.iloc[0]), str(colour.iloc[0]))
    unknown = [] if metrics is None else [a for a in dict.fromkeys(metrics["algorithm"]) if a not in styles]
    for i, name in enumerate(unknown):
        styles[name] = (name, FALLBACK_COLOURS[i % len(FALLBACK_COLOURS)])
    return styles


def _pi_star_success(record: dict) -> float:
    """pi*'s success on the expert's test episodes, as the run's run.json records it (NaN if unknown)."""
    value = (record.get("experts") or {}).get("pi_star_test_success") if record else None
    return float(value) if value is not None else float("nan")


def run_record(metrics_path) -> dict:
    """The run.json beside a run's metrics.csv ({} where there is none)."""
    path = Path(metrics_path).with_name("run.json")
    if not path.is_file():
        return {}
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as error:
        raise InputError(f"{path}: not valid JSON ({error})") from None


def evaluation_episodes(record: dict, metrics_path) -> float:
    """Evaluation episodes per point of a run, from its run.json (NaN without one)."""
    if not record:
        return float("nan")
    try:
        return float(record["settings"]["runs"]["eval_episodes"])
    except (KeyError, TypeError, ValueError):
        raise InputError(f"{Path(metrics_path).with_name('run.json')}: expected settings.runs.eval_episodes "
                         f"(a run's run.json)") from None


def episodes_per_point(metrics: pd.DataFrame) -> int | None:
    """The evaluation episodes behind each success rate (None where unknown or mixed)."""
    known = metrics["eval_episodes"].dropna().unique() if "eval_episodes" in metrics else []
    return int(known[0]) if len(known) == 1 and metrics["eval_episodes"].notna().all() else None


def curve_summary(metrics: pd.DataFrame, value: str = "success_rate", x: str = "env_step") -> pd.DataFrame:
    """Mean and 95 % Student-t interval over seeds per (task, algorithm, env_step); ``x``: the mean of that column."""
    rows = []
    episodes = episodes_per_point(metrics) if value == "success_rate" else None
    bounds = (0.0, 1.0) if value == "success_rate" else None
    for (task, algorithm, step), group in metrics.groupby(["task", "algorithm", "env_step"], sort=True):
        mean, low, high = mean_interval(group[value].to_numpy(), episodes=episodes, bounds=bounds)
        rows.append({"task": task, "algorithm": algorithm, "env_step": step, "x": float(group[x].mean()),
                     "mean": mean, "low": low, "high": high, "seeds": len(group)})
    return pd.DataFrame(rows)


def plot_run_curves(metrics: pd.DataFrame, out_stem, algorithms, title: str, caption: str,
                    value: str = "success_rate", ylabel: str = "success rate", tasks=(),
                    missing=(), x: str = "env_step", xlabel: str = "environment steps", no_expert=()) -> list[Path]:
    """:func:`draw_run_curves`, saved as ``<out_stem>.pdf`` and ``.png``."""
    return save_figure(draw_run_curves(metrics, algorithms, title, caption, value, ylabel, tasks, missing, x, xlabel,
                                       no_expert), out_stem)


def draw_mean_curves(ax, summary: pd.DataFrame, task: str, algorithms, styles: dict, linewidth: float = 1.6,
                     alpha: float = 0.18) -> dict[str, pd.DataFrame]:
    """Each algorithm's mean curve on ``task`` (a ``curve_summary``) with its band, in its colour; the curves drawn."""
    drawn = {}
    for algorithm in algorithms:
        curve = summary[(summary["task"] == task) & (summary["algorithm"] == algorithm)]
        if curve.empty:
            continue
        label, colour = styles[algorithm]
        ax.plot(curve["x"], curve["mean"], color=colour, label=label, linewidth=linewidth)
        ax.fill_between(curve["x"], curve["low"], curve["high"], color=colour, alpha=alpha, linewidth=0)
        drawn[algorithm] = curve
    return drawn


def draw_run_curves(metrics: pd.DataFrame, algorithms, title: str, caption: str,
                    value: str = "success_rate", ylabel: str = "success rate", tasks=(), missing=(),
                    x: str = "env_step", xlabel: str = "environment steps", no_expert=()):
    """One panel per task: ``value`` against env steps (or the mean over seeds of column ``x`` at each
    evaluation, Fig. 14's cumulative interventions) for each of ``algorithms`` present; the figure.

    ``tasks`` are the panels the figure should have (default: the tasks of ``metrics``); a panel
    whose runs are all in ``missing`` (runs not computed or shipped yet, :func:`parse_run_name`)
    says so instead of staying silently blank.
    """
    metrics = metrics[metrics["algorithm"].isin(algorithms)]
    if metrics.empty:
        raise InputError(f"{title}: none of the runs is of {list(algorithms)}")
    tasks = ordered_tasks(set(metrics["task"]) | set(tasks))
    summary = curve_summary(metrics, value, x)
    styles = algorithm_styles(metrics)
    fig, axes = plt.subplots(1, len(tasks), figsize=(4.2 * len(tasks) + 1.0, 3.6), squeeze=False)
    for ax, task in zip(axes[0], tasks):
        if task not in set(metrics["task"]):
            empty_panel(ax, task, missing, no_expert)
        draw_mean_curves(ax, summary, task, algorithms, styles)
        ax.set_title(task.capitalize())
        ax.set_xlabel(xlabel)
        ax.grid(alpha=0.3)
        if value == "success_rate":
            ax.set_ylim(-0.03, 1.03)
    axes[0][0].set_ylabel(ylabel)
    shared_legend(fig, axes)
    finish_figure(fig, title, caption, right=0.82)
    return fig


def empty_panel(ax, task: str, missing, no_expert=()) -> None:
    """A task's panel without runs says why: no expert for the task yet, or how many runs are still missing."""
    waiting = sum((run["task"] if isinstance(run, dict) else parse_run_name(run)["task"]) == task for run in missing)
    if task in no_expert:
        text = f"no {task} expert yet,\nso no {task} runs\n(docs/expert_recipes.md)"
    else:
        text = f"no {task} runs yet\n({waiting} of the grid's runs missing)" if waiting else f"no {task} runs"
    note_empty_cell(ax, text, fontsize=9)
    ax.set_xticks([]), ax.set_yticks([])


def parse_run_name(name: str) -> dict:
    """``task/algorithm/human/seed<n>`` (a run's folder under ``runs/``) as a dict."""
    match = re.fullmatch(RUN_NAME, name)
    if match is None:
        raise InputError(f"--missing: {name!r} is not a run name (expected task/algorithm/human/seed<n>)")
    return {**match.groupdict(), "seed": int(match["seed"])}


def missing_runs_text(missing, no_expert=()) -> str:
    """The runs a figure still lacks, for its footnote ('' when none): :func:`~.registry.runs_text` per task,
    and for a task without an expert, how many wait for one."""
    missing = list(missing)
    if not missing:
        return ""
    labels = algorithm_styles()
    name_humans = len({run["human"] for run in missing}) > 1  # then each entry names its human models too
    parts = []
    for task in ordered_tasks(run["task"] for run in missing):
        rows = [run for run in missing if run["task"] == task]
        if task in no_expert:
            parts.append(f"{task}: all {len(rows)}, which wait for a {task} expert (none yet)")
        else:
            parts.append(runs_text(rows, lambda algorithm: labels.get(algorithm, (algorithm,))[0], name_humans))
    return f"Runs not yet shipped ({len(missing)}): " + " | ".join(parts) + "."


def band_coverage_text(seed_counts: list[int], episodes: int | None) -> str:
    """The bands' simulated coverage at each seed count the curves have; a one-seed curve has no band."""
    if not episodes:
        return "coverage not simulated (evaluation episodes unknown)"
    parts = [band_coverage(n, episodes).text() for n in seed_counts if n > 1]
    if 1 in seed_counts:
        parts.append("a curve of 1 seed has no band")
    return "; ".join(parts)


def runs_caption(metrics: pd.DataFrame, scale: str, reference: ReferenceHumans | None = None) -> str:
    """Scale, seeds per curve and the human model(s), for the footnote (``reference``: who the runs of
    human ``panel`` are, from :func:`~steerbench.plots.reference.resolve_reference`)."""
    seeds = metrics.groupby(["task", "algorithm", "human"])["seed"].nunique()  # a curve: one human model's runs
    names = sorted(set(metrics["human"]))
    reference_source = (reference or ReferenceHumans()).source
    if names == [PANEL]:
        source = reference_source
    elif len(names) == 1:
        source = f"simulated human: {names[0]}"
    else:
        source = "human models: " + ", ".join(reference_source if h == PANEL else h for h in names)
    seed_text = f"{seeds.min()}" if seeds.min() == seeds.max() else f"{seeds.min()}-{seeds.max()}"
    episodes = episodes_per_point(metrics)
    coverage = band_coverage_text(sorted({int(n) for n in seeds}), episodes)
    band = "95 % Student-t band of the mean (SE floored at the pooled episodes' binomial SE)"
    caption = (f"scale: {scale}; {seed_text} seed(s) per curve, mean with a {band}, {coverage}; "
               f"{source}; success of the policy alone on {f'{episodes} ' if episodes else ''}seeded evaluation episodes "
               "per point.")
    cores = sorted(set(metrics["rl_core"].dropna())) if "rl_core" in metrics else []
    if cores:
        caption += (f" Every SAC-based learner uses the scale's RL core ({'; '.join(cores)}; the paper's Table 4: UTD "
                    f"{paper_value('settings.runs.sac.utd_ratio')}; "
                    f"table4 has every setting).")
    budgets = metrics.dropna(subset=["budget"]).groupby("task")["budget"].max() if "budget" in metrics else []
    if len(budgets):
        caption += (" Budget: " + ", ".join(f"{task} {int(steps)}" for task, steps in budgets.items())
                    + f" env steps; the paper's Table 4: {paper_value('settings.runs.total_steps')}.")
    protocols = set(metrics["protocol"].dropna().astype(int)) if "protocol" in metrics else set()
    if protocols and min(protocols) < RUN_PROTOCOL:
        caption += (f" Runs of protocol {min(protocols)} (before the faithful-comparison fixes: RLIF penalised the "
                    f"onset step, PVP's TD was unmasked at takeover starts, IWR/SIRIUS imitated failed episodes); "
                    f"the three-task grid replaces them.")
    return caption


def render_run_curves(target, sources, out_stem: Path, scale: str) -> list[Path]:
    """A runs figure of the registry (fig5, fig7, fig10): the curves, and a Markdown page with the comparison."""
    from ..analysis.runs import comparison, comparison_markdown
    from ..fileio import atomic_write_text

    metrics = read_run_metrics(sources.runs)
    reference = None
    if target.human == PANEL:  # the reference humans: real people's runs where complete, the panel elsewhere
        metrics, reference = resolve_reference(metrics[metrics["algorithm"].isin(target.algorithms)])
    metrics = metrics[metrics["human"] == target.human]
    missing = [parse_run_name(name) for name in sources.missing]
    missing = reference.awaited(missing) if reference else missing
    options = target.options
    caption = " ".join(filter(None, [runs_caption(metrics, scale, reference), options.get("note"),
                                     reference.text if reference else None,
                                     missing_runs_text(missing, sources.no_expert)]))
    written = plot_run_curves(metrics, out_stem, target.algorithms, target.title, caption,
                              value=options.get("value", "success_rate"), ylabel=options.get("ylabel", "success rate"),
                              tasks=sources.tasks, missing=missing, x=options.get("x", "env_step"),
                              xlabel=options.get("xlabel", "environment steps"), no_expert=sources.no_expert)
    shown = metrics[metrics["algorithm"].isin(target.algorithms)]
    order = {name: i for i, name in enumerate(target.algorithms)}
    table = comparison(shown.sort_values("algorithm", key=lambda names: names.map(order), kind="stable"))
    markdown = out_stem.with_suffix(".md")
    atomic_write_text(markdown, comparison_markdown(table, algorithm_labels(metrics), caption))
    return [*written, markdown]


def algorithm_labels(metrics: pd.DataFrame | None = None) -> dict[str, str]:
    return {name: label for name, (label, _) in algorithm_styles(metrics).items()}


def render_headline(target, sources, out_stem: Path, scale: str) -> list[Path]:
    """The headline table of the registry: STEER's success improvement and the effort ratio (analysis/headline.py)."""
    from ..analysis.headline import effort_ratios, headline_markdown, success_improvements
    from ..fileio import atomic_write_text

    metrics = read_run_metrics(sources.runs)
    metrics = metrics[metrics["human"] == target.human]
    share = float(target.options["threshold_share"])
    pi_star = metrics.groupby("task")["pi_star_success"].first()
    unknown = sorted(pi_star[pi_star.isna()].index)
    if unknown:
        raise InputError(f"run.json of the {unknown} runs: experts.pi_star_test_success is missing; "
                         f"the effort threshold is a share of it")
    thresholds = {task: share * float(value) for task, value in pi_star.items()}
    order = list(algorithm_styles(metrics))
    improvements = success_improvements(metrics, order=order)
    efforts = effort_ratios(metrics, thresholds, order=order)
    table = out_stem.with_suffix(".csv")
    tidy = pd.concat([improvements.assign(claim="success"), efforts.assign(claim="effort")], ignore_index=True)
    atomic_write_text(table, tidy.to_csv(index=False))
    missing = missing_runs_text([parse_run_name(name) for name in sources.missing], sources.no_expert)
    fewest = int(metrics.groupby(["task", "algorithm"])["seed"].nunique().min())
    warning = (f"With {fewest} seed(s) for some algorithm, a bootstrap over seeds has (almost) nothing to resample: "
               f"these intervals do not yet measure the spread between runs." if fewest < 3 else "")
    caption = " ".join(filter(None, [runs_caption(metrics, scale), warning, missing]))
    markdown = out_stem.with_suffix(".md")
    atomic_write_text(markdown, headline_markdown(improvements, efforts, algorithm_labels(metrics), share, caption))
    return [table, markdown]

