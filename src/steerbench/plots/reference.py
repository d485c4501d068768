"""Who the reference humans are: real people's runs where they exist, the synthetic panel otherwise.

The paper's reference is real people intervening live.  A run with a person at a
keyboard or SpaceMouse (human ``person``: ``steerbench run --human person``) is one
of theirs.  On a task where every algorithm that the reference has runs of has
at least one person's run, the people's runs are the reference there and the
panel's are left out; on any other task the synthetic panel intervening live is
the reference and the people's runs there are left out, so that no ranking puts
one algorithm under people beside another under the panel (that would compare
the humans, not the algorithms).  The caption says which, task by task.

The reference keeps the human model name ``panel`` in the table returned (the
name the figures, Table 3 and the paper's columns are keyed by); its label and
caption text come from :class:`ReferenceHumans`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import pandas as pd

from ..runs.mixture import PERSON

PANEL = "panel"  # the synthetic panel intervening live, and the reference's key in the tables


@dataclass(frozen=True)
class ReferenceHumans:
    """Which humans are the reference on which task."""

    people: tuple[str, ...] = ()  # tasks whose reference is real people's runs
    panel: tuple[str, ...] = ()  # tasks whose reference is the synthetic panel
    incomplete: dict = field(default_factory=dict)  # task -> algorithms with no person's run yet, where some have

    def on_tasks(self, tasks) -> "ReferenceHumans":
        """The same, told of ``tasks`` only (a ranking made on some of the tasks)."""
        return ReferenceHumans(tuple(t for t in self.people if t in tasks), tuple(t for t in self.panel if t in tasks),
                               {t: a for t, a in self.incomplete.items() if t in tasks})

    def awaited(self, missing: list[dict]) -> list[dict]:
        """The runs of ``missing`` (parsed run names) that the figure still waits for: the panel's runs on a
        task whose reference is real people are not among them (people's runs replace them there)."""
        return [run for run in missing if not (run["human"] == PANEL and run["task"] in self.people)]

    def _say(self, people: str, panel: str, mixed: str) -> str:
        """``people`` when every task's reference is real people, ``panel`` when none is, else ``mixed``
        with ``{people}`` and ``{panel}`` filled with the tasks of each."""
        if not self.people:
            return panel
        if not self.panel:
            return people
        return mixed.format(people=", ".join(self.people), panel=", ".join(self.panel))

    @property
    def who(self) -> str:
        """Who they are, in a sentence."""
        return self._say("real people", "the synthetic panel",
                         "real people on {people}, the synthetic panel on {panel}")

    @property
    def label(self) -> str:
        """The reference's name in a legend, a row label or a column header."""
        return self._say("reference (real people)", "reference (synthetic panel)",
                         "reference (real people: {people}; synthetic panel: {panel})")

    @property
    def source(self) -> str:
        """What the reference's runs are, for the footnote's list of human models."""
        return self._say("real people (collected runs, live)", "synthetic panel (live)",
                         "real people (collected runs, live) on {people}, the synthetic panel (live) on {panel}")

    @property
    def text(self) -> str:
        """The caption's sentence on the reference humans."""
        sentence = self._say(
            "Reference humans: real people intervening live (collected runs, `--human person`).",
            "Reference humans: the synthetic panel intervening live in the loop (not people; runs with real people, "
            "`steerbench run --human person`, replace it on a task once every algorithm has one).",
            "Reference humans: real people intervening live (collected runs) on {people}; the synthetic panel "
            "intervening live in the loop (not people) on {panel}.")
        waiting = "; ".join(f"{task}: {', '.join(algorithms)}" for task, algorithms in sorted(self.incomplete.items()))
        if waiting:
            sentence += f" Real people's runs left out until every algorithm has one (missing: {waiting})."
        return sentence


def resolve_reference(metrics: pd.DataFrame) -> tuple[pd.DataFrame, ReferenceHumans]:
    """``metrics`` with one reference per task (named ``panel``), and which humans it is on which task.

    ``metrics`` is a tidy runs table (task, algorithm, human, ...); rows of other human models pass
    through unchanged.
    """
    is_person, is_panel = metrics["human"] == PERSON, metrics["human"] == PANEL
    people, panel, incomplete, keep = [], [], {}, []
    for task in dict.fromkeys(metrics.loc[is_person | is_panel, "task"]):
        on_task = metrics["task"] == task
        with_people = set(metrics.loc[on_task & is_person, "algorithm"])
        wanted = with_people | set(metrics.loc[on_task & is_panel, "algorithm"])
        if with_people and with_people >= wanted:
            people.append(task)
            keep.append(on_task & is_person)
        else:
            if with_people:
                incomplete[task] = tuple(sorted(wanted - with_people))
            panel.append(task)
            keep.append(on_task & is_panel)
    others = metrics[~(is_person | is_panel)]
    chosen = [metrics[mask] for mask in keep]
    table = pd.concat([others, *chosen]) if chosen else others
    table = table.sort_index().assign(human=lambda t: t["human"].where(t["human"] != PERSON, PANEL))
    return table, ReferenceHumans(tuple(people), tuple(panel), incomplete)
