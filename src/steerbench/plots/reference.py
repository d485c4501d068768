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

    @property
    def who(self) -> str:
        """Who they are, in a sentence."""
        if self.people and not self.panel:
            return "real people"
        if self.people:
            return f"real people on {', '.join(self.people)}, the synthetic panel on {', '.join(self.panel)}"
        return "the synthetic panel"

    @property
    def label(self) -> str:
        """The reference's name in a legend, a row label or a column header."""
        if self.people and not self.panel:
            return "reference (real people)"
        if self.people:
            return f"reference (real people: {', '.join(self.people)}; synthetic panel: {', '.join(self.panel)})"
        return "reference (synthetic panel)"

    @property
    def source(self) -> str:
        """What the reference's runs are, for the footnote's list of human models."""
        if self.people and not self.panel:
            return "real people (collected runs, live)"
        if self.people:
            return (f"real people (collected runs, live) on {', '.join(self.people)}, the synthetic panel (live) "
                    f"on {', '.join(self.panel)}")
        return "synthetic panel (live)"

    @property
    def text(self) -> str:
        """The caption's sentence on the reference humans."""
        if self.people and not self.panel:
            sentence = "reference humans: real people intervening live (collected runs, `--human person`)."
        elif self.people:
            sentence = (f"reference humans: real people intervening live (collected runs) on {', '.join(self.people)}; "
                        f"the synthetic panel intervening live in the loop (not people) on {', '.join(self.panel)}.")
        else:
            sentence = ("reference humans: the synthetic panel intervening live in the loop (not people; runs with "
                        "real people, `steerbench run --human person`, replace it on a task once every algorithm "
                        "has one).")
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
