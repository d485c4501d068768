"""The one list of the paper's tables and figures: what each reads, what draws it, what it shows.

A target's name (``fig5``) is its file name under ``figures/`` (the shipped
reproduction) and ``results/<scale>/figures/`` (a scale's own results).  Its
entry says what it reads (``signals``: the intervention data's per-step
signals tables, one per task; ``runs``: the learning runs' ``metrics.csv``;
``takeover_points``: their ``takeover_points.csv``; ``run_settings``: their
``run.json``, the resolved settings each run used), which runs it shows
(algorithms, human models, optionally tasks), and the function that draws it
(``module:function``, imported only when it renders, so that the Snakefile
reads this list without importing matplotlib).  Two hops from a target's name
to its code: this entry, then its ``draw`` function.

Every draw function has the signature ``draw(target, sources, out_stem,
scale) -> list[Path]`` and writes ``<out_stem>.pdf``, ``.png`` and ``.md`` (a
figure: the Markdown has the numbers behind it and its caption) or
``<out_stem>.csv`` and ``.md`` (a table).  ``table1`` and ``human_candidates``
come out of fitting the gates (``steerbench fit-humans``, which also writes
``fitted.json``), so they are listed here but drawn by that job.

No plotting or JAX imports here.
"""

from __future__ import annotations

import importlib
from dataclasses import KW_ONLY, dataclass, field
from pathlib import Path

TASK_ORDER = ("lift", "can", "square")  # the order of tasks in every figure and list of runs
FIG5_ALGORITHMS = ("steer", "steer_no_decay", "hil", "hg_dagger", "rlif")
FIG10_ALGORITHMS = ("steer", "pvp", "sirius", "iwr")
ALL_ALGORITHMS = FIG5_ALGORITHMS + ("pvp", "iwr", "sirius")
FIG11_ALGORITHMS = ("steer", "steer_no_decay", "hg_dagger", "hil")
FIG18_ALGORITHMS = ("hg_dagger", "hg_dagger_no_offline", "steer")
FIG19_ALGORITHMS = ("rlif", "rlif_task_reward", "steer")
# the paper's four gating models, two beyond it, and the stagnation gate fitted to the per-stage onset rates
# instead of the onsets' likelihood (does the ranking depend on how the default human was fitted?)
GATE_MODELS = ("stagnation", "q_value", "action_diff", "random", "boltzmann", "probit", "stagnation_rates")
# The reference humans' runs: the synthetic panel live in the loop, replaced on a task by real people's runs
# (human `person`, found on disk: never in the grid) once every algorithm has one there (plots/reference.py).
REFERENCE_HUMANS = "panel"


@dataclass(frozen=True)
class Target:
    name: str
    kind: str  # "figure" (pdf, png, md) or "table" (csv, md)
    reads: str  # "signals", "runs" (metrics.csv), "takeover_points" (takeover_points.csv), "run_settings" (run.json)
    draw: str  # "module:function" under steerbench, or "fit-humans" for the fit's own tables
    title: str
    shows: str  # what the paper's figure or table shows, for the caption and the docs
    algorithms: tuple[str, ...] = ()  # the runs shown (reads == "runs")
    human: str | None = None  # the human model of the runs shown
    _: KW_ONLY  # the rest by name only (a dict given by position once landed in `humans`)
    humans: tuple[str, ...] = ()  # or several (the figures that compare human models), in display order
    tasks: tuple[str, ...] = ()  # the tasks shown; empty: every task of the grid
    options: dict = field(default_factory=dict)  # passed to the draw function (value column, axis label, ...)

    @property
    def shows_reference(self) -> bool:
        """Whether it shows the reference humans (whose runs may be real people's)."""
        return REFERENCE_HUMANS in (self.human, *self.humans)

    def draws_run(self, run: dict) -> bool:
        """Whether a grid run (a dict with task, algorithm, human, seed) is one this target draws."""
        return (run["algorithm"] in self.algorithms and (run["human"] == self.human or run["human"] in self.humans)
                and (not self.tasks or run["task"] in self.tasks))

    def drawn_runs(self, runs: list[dict], others=()) -> list[dict]:
        """The runs of a grid (dicts as ``draws_run`` takes) this target draws.

        A target that compares human models draws a task's algorithm only where the grid runs it there under
        at least two of them (``others``, such as real people's runs found on disk, count too but are not
        returned): the lite grid runs the gating models on Lift alone, and a Can or Square panel under the
        default human only would compare nothing (Figs. 5 and 10 show those runs).  Where nothing is run
        under two, it draws every run it has.
        """
        mine = [run for run in runs if self.draws_run(run)]
        if not self.compares_humans:
            return mine
        compared = compared_cells([*mine, *others])
        return [run for run in mine if (run["task"], run["algorithm"]) in compared] if compared else mine

    @property
    def compares_humans(self) -> bool:
        """Whether it shows several human models side by side (Figs. 11, 12, 16, 18, Table 3)."""
        return len(self.humans) > 1

    @property
    def run_file(self) -> str:
        """The file of each run this target reads."""
        return {"runs": "metrics.csv", "takeover_points": "takeover_points.csv", "run_settings": "run.json"}[self.reads]

    def render(self, sources: "Sources", out_stem: str | Path, scale: str) -> list[Path]:
        """Draw this target from ``sources`` into ``out_stem``.* (imports its module now)."""
        if self.draw == "fit-humans":
            raise ValueError(f"{self.name} is written by `steerbench fit-humans` (it comes out of the fit)")
        module, _, function = self.draw.partition(":")
        return getattr(importlib.import_module(f"steerbench.{module}"), function)(self, sources, Path(out_stem), scale)


@dataclass(frozen=True)
class Sources:
    """What a target is drawn from: signals tables per task, runs' metrics.csv files, the panels expected."""

    signals: dict = field(default_factory=dict)  # task -> signals table path
    runs: tuple = ()  # files of run folders (.../runs/<task>/<algorithm>/<human>/seed<n>/metrics.csv, ...)
    tasks: tuple = ()  # the panels a runs figure should have, whether or not their runs exist yet
    missing: tuple = ()  # runs of the grid not computed or shipped yet, as task/algorithm/human/seed<n>
    no_expert: tuple = ()  # tasks without an expert at the scale, whose runs cannot exist yet


_TARGETS = (
    Target("table1", "table", "signals", "fit-humans", "Gating models against the intervention data (Table 1)",
           "precision, recall and F1 of predicting takeover onsets, per gating model, leave-one-task-out"),
    Target("human_candidates", "table", "signals", "fit-humans", "Stagnation candidates against the reference rate",
           "onsets per 100 decision steps per learner stage, reference against each stagnation parametrisation"),
    Target("fig2", "figure", "signals", "plots.human_analyses:render_fig2", "Progress over takeovers (Fig. 2)",
           "the distribution of progress toward the goal made during each takeover, under V*"),
    Target("fig4", "figure", "signals", "plots.human_analyses:render_fig4", "V* along episodes (Fig. 4)",
           "V*(s_t) along example episodes (the paper: Can and Square), takeovers shaded"),
    Target("fig5", "figure", "runs", "plots.run_curves:render_run_curves",
           "Success rate against environment steps, simulated humans (Fig. 5)",
           "success of the policy alone against env steps, STEER against the four baselines",
           FIG5_ALGORITHMS, "stagnation"),
    Target("fig7", "figure", "runs", "plots.run_curves:render_run_curves",
           "Cumulative intervention steps against environment steps, simulated humans (Fig. 7)",
           "the human's cumulative intervention steps against env steps, Fig. 5's runs",
           FIG5_ALGORITHMS, "stagnation",
           options={"value": "intervention_steps", "ylabel": "cumulative intervention steps",
            "note": "The paper's Fig. 7 counts real people's intervention steps; these are the simulated human's."}),
    Target("fig3", "figure", "takeover_points", "plots.takeover_values:render_fig3",
           "The converged learner's action against the human's at takeover states (Fig. 3)",
           "Q(s, a_final) - Q(s, a_h) at the takeover onsets, under the run's final critic and under Q*",
           ALL_ALGORITHMS, "stagnation"),
    Target("fig14", "figure", "runs", "plots.run_curves:render_run_curves",
           "Success rate against cumulative intervention steps, simulated humans (Fig. 14)",
           "success of the policy alone against the human effort spent so far, Fig. 5's runs",
           FIG5_ALGORITHMS, "stagnation",
           options={"x": "intervention_steps", "xlabel": "cumulative intervention steps (mean over seeds)"}),
    Target("fig15", "figure", "takeover_points", "plots.takeover_values:render_fig15",
           "How good the human's corrective actions are over training (Fig. 15)",
           "Q*(s, a_h) / Q*(s, pi*(s)) at the takeover onsets against env steps, under the expert's critic",
           ALL_ALGORITHMS, "stagnation"),
    Target("fig10", "figure", "runs", "plots.run_curves:render_run_curves",
           "STEER beside PVP, SIRIUS and IWR, simulated humans (Fig. 10)",
           "success against env steps of STEER and the additional baselines",
           FIG10_ALGORITHMS, "stagnation"),
    Target("fig6", "figure", "runs", "plots.run_curves:render_run_curves",
           "Success rate against environment steps, reference humans in the loop (Fig. 6)",
           "success against env steps with the reference humans intervening live (the paper: real people; "
           "here real people's runs on a task where every algorithm has one, the synthetic panel elsewhere)",
           ALL_ALGORITHMS, REFERENCE_HUMANS, options={"note": "The paper's Fig. 6 has real people intervening."}),
    Target("fig11", "figure", "runs", "plots.human_models:render_fig11",
           "Success under each simulated gating model (Fig. 11)",
           "success against env steps of STEER, STEER w/o decay, HG-DAgger and HIL under each gating model",
           FIG11_ALGORITHMS, humans=GATE_MODELS),
    Target("table3", "table", "runs", "plots.human_models:render_table3",
           "Each algorithm's rank under the reference humans and under each gating model (Table 3)",
           "ranks by final success and by area under the curve, per human model",
           ALL_ALGORITHMS, humans=(REFERENCE_HUMANS,) + GATE_MODELS),
    Target("fig12", "figure", "runs", "plots.human_models:render_fig12",
           "How well each simulated model ranks the algorithms as the reference humans do (Fig. 12)",
           "Spearman rank correlation between each model's ranking and the reference ranking",
           ALL_ALGORITHMS, humans=(REFERENCE_HUMANS,) + GATE_MODELS),
    Target("fig13", "figure", "runs", "plots.run_curves:render_run_curves",
           "Success rate against environment steps with a perfect expert intervening (Fig. 13)",
           "every algorithm with pi_h = pi* (the stagnation gate's timing, the expert's actions)",
           ALL_ALGORITHMS, "perfect_expert"),
    Target("fig16", "figure", "runs", "plots.human_models:render_fig16",
           "Intervention rate against environment steps, simulated against reference humans (Fig. 16)",
           "the share of steps under takeover as training goes, each simulated model beside the reference",
           ALL_ALGORITHMS, humans=(REFERENCE_HUMANS,) + GATE_MODELS + ("perfect_expert",)),
    Target("fig18", "figure", "runs", "plots.human_models:render_fig11",
           "HG-DAgger with and without offline data beside STEER (Fig. 18)",
           "success against env steps of HG-DAgger, HG-DAgger without the demos and STEER, with the reference "
           "humans live and with the default simulated human", FIG18_ALGORITHMS, humans=(REFERENCE_HUMANS, "stagnation"),
           options={"rows": "Rows: who intervenes (the reference humans live, or the default simulated human: the "
                    "stagnation gate deciding when, pi_h correcting)."}),
    Target("fig19", "figure", "runs", "plots.run_curves:render_run_curves",
           "RLIF without and with the task reward against STEER, perfect expert intervening (Fig. 19)",
           "success against env steps of RLIF (intervention penalty only), RLIF with the task reward added, and "
           "STEER, with pi_h = pi* intervening, on Lift and Can (the paper's two settings)",
           FIG19_ALGORITHMS, "perfect_expert", tasks=("lift", "can")),
    Target("table4", "table", "run_settings", "plots.hyperparameters:render_table4",
           "The hyper-parameters the runs used (Table 4)",
           "every setting of the shipped grid runs, from their recorded resolved settings, beside the paper's Table 4",
           ALL_ALGORITHMS, "stagnation"),
    Target("headline", "table", "runs", "plots.run_curves:render_headline",
           "STEER's improvement in final success and the human effort to a success threshold",
           "the paper's two claims: about 52 % higher final success, about half the intervention effort",
           ALL_ALGORITHMS, "stagnation", options={"threshold_share": 0.5}),
)

TARGETS: dict[str, Target] = {target.name: target for target in _TARGETS}
FIGURES = tuple(name for name, t in TARGETS.items() if t.kind == "figure")
TABLES = tuple(name for name, t in TARGETS.items() if t.kind == "table")
RENDERED = tuple(name for name, t in TARGETS.items() if t.draw != "fit-humans")  # what `steerbench figure` draws


def target(name: str) -> Target:
    if name not in TARGETS:
        raise KeyError(f"{name!r} is not a registered figure or table; registered: {sorted(TARGETS)}")
    return TARGETS[name]


def compared_cells(runs) -> set[tuple[str, str]]:
    """The (task, algorithm) pairs that ``runs`` (dicts with task, algorithm, human) have under two or more
    human models: what a target comparing human models keeps (:meth:`Target.drawn_runs`)."""
    humans_of = {}
    for run in runs:
        humans_of.setdefault((run["task"], run["algorithm"]), set()).add(run["human"])
    return {cell for cell, humans in humans_of.items() if len(humans) > 1}


def ordered_tasks(tasks) -> list[str]:
    """``tasks`` in :data:`TASK_ORDER`, then any others alphabetically."""
    tasks = set(tasks)
    return [t for t in TASK_ORDER if t in tasks] + sorted(tasks - set(TASK_ORDER))


def runs_text(runs, label=None, name_humans: bool | None = None) -> str:
    """Runs (dicts with task, algorithm, human, seed) named compactly, for a footnote or an error message.

    Per task, algorithms with the same seeds share one entry, and human models with the same entries share
    them ("lift: STEER, HIL seed 0,1,2 under random, probit | square: ..."), so that a block of a hundred runs
    reads in two lines.  ``label`` names an algorithm (default: its registered name); the human models are
    named where ``name_humans`` (default: where the runs have several).
    """
    runs = list(runs)
    label = label or (lambda algorithm: algorithm)
    if name_humans is None:
        name_humans = len({run["human"] for run in runs}) > 1
    parts = []
    for task in ordered_tasks(run["task"] for run in runs):
        seeds = {}  # (human, algorithm) -> its seeds, first seen first
        for run in runs:
            if run["task"] == task:
                seeds.setdefault((run["human"], run["algorithm"]), []).append(int(run["seed"]))
        entries_of = {}  # human -> its entries: seeds -> the algorithms with them
        for (human, algorithm), found in seeds.items():
            seed_text = ",".join(str(seed) for seed in sorted(found))
            entries_of.setdefault(human, {}).setdefault(seed_text, []).append(label(algorithm))
        humans_of = {}  # the same entries -> the human models with them
        for human, entries in entries_of.items():
            key = tuple((tuple(algorithms), seed_text) for seed_text, algorithms in entries.items())
            humans_of.setdefault(key, []).append(human)
        texts = []
        for key, humans in humans_of.items():
            entry = "; ".join(f"{', '.join(algorithms)} seed {seed_text}" for algorithms, seed_text in key)
            if name_humans:
                entry = f"{f'({entry})' if len(key) > 1 else entry} under {', '.join(humans)}"
            texts.append(entry)
        parts.append(f"{task}: " + "; ".join(texts))
    return " | ".join(parts)
