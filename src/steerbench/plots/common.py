"""What every figure shares: the headless backend and byte-stable PDF + PNG output."""

from __future__ import annotations

import textwrap
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..fileio import atomic_write_text, atomic_write_with  # noqa: E402


def save_figure(fig, out_stem: str | Path) -> list[Path]:
    """Write ``<stem>.pdf`` (no creation date, so reruns are byte-identical) and ``<stem>.png``; close ``fig``."""
    out_stem = Path(out_stem)
    written = [out_stem.with_suffix(".pdf"), out_stem.with_suffix(".png")]
    atomic_write_with(written[0], lambda tmp: fig.savefig(tmp, format="pdf", metadata={"CreationDate": None}))
    atomic_write_with(written[1], lambda tmp: fig.savefig(tmp, format="png", dpi=150))
    plt.close(fig)
    return written


def finish_figure(fig, title: str, caption: str, right: float = 1.0) -> None:
    """The end of every figure: its title, the layout (``right`` < 1 leaves room for a legend beside the axes),
    and the footnote with its scale and data source, which grows the figure by its own height."""
    # wrapped to the figure's width: a one-panel figure is narrower than a long title at 10 pt
    wrapped = textwrap.fill(title, max(30, int(fig.get_figwidth() * 12)))
    fig.suptitle(wrapped, fontsize=10, y=1.0, va="top")
    if fig.legends:
        # a legend beside the axes has a width in inches, not a fraction of the figure: on a one-panel
        # figure the caller's ``right`` may not clear it
        renderer = fig.canvas.get_renderer()  # lays out the legends alone, without drawing the figure
        legend_width = max(legend.get_window_extent(renderer).width for legend in fig.legends) / fig.bbox.width
        right = min(right, 1 - legend_width - 0.02)
    # tight_layout keeps the title's measured height free above the panels' own titles; reserving it again
    # in ``rect`` would count it twice and leave a blank band under the title
    fig.tight_layout(rect=(0, 0, right, 1))
    footnote(fig, caption)


def footnote(fig, text: str) -> None:
    """The scale and data provenance every figure carries, wrapped to the figure's width."""
    width = max(40, int(fig.get_figwidth() * 16))  # characters of 7-pt text per line
    wrapped = textwrap.fill(text, width)
    # Grow the figure by the footnote's height and move everything drawn so far up by as much, so a long
    # footnote never runs into the axes' labels and the layout needs no margin for it.
    old_height = fig.get_figheight()
    extra = (wrapped.count("\n") + 1) * 7 * 1.3 / 72 + 0.05  # inches
    new_height = old_height + extra
    fig.set_figheight(new_height)
    for ax in fig.axes:
        box = ax.get_position()
        ax.set_position([box.x0, (box.y0 * old_height + extra) / new_height, box.width,
                         box.height * old_height / new_height])
    for text_artist in fig.texts:
        x, y = text_artist.get_position()
        text_artist.set_position((x, (y * old_height + extra) / new_height))
    fig.text(0.01, 0.005, wrapped, fontsize=7, color="grey", va="bottom")


def note_empty_cell(ax, text: str, fontsize: int = 7) -> None:
    """A panel or grid cell with no curve says so (a row's block may not run on every task), in its middle."""
    ax.text(0.5, 0.5, text, ha="center", va="center", transform=ax.transAxes, fontsize=fontsize, color="0.35")


def shared_legend(fig, axes, fontsize: int = 8) -> None:
    """One legend at the figure's right for every axis in ``axes`` (any nesting), each label once, first seen first."""
    handles, labels = [], []
    for ax in np.ravel(axes):
        for handle, label in zip(*ax.get_legend_handles_labels()):
            if label not in labels:
                handles.append(handle), labels.append(label)
    if handles:
        fig.legend(handles, labels, loc="center right", fontsize=fontsize, frameon=False)


def markdown_page(out_stem: str | Path, title: str, lines: list[str], caption: str) -> Path:
    """``<stem>.md``: the numbers behind a figure (Markdown table ``lines``) under its title, its caption below."""
    path = Path(out_stem).with_suffix(".md")
    atomic_write_text(path, f"# {title}\n\n" + "\n".join(lines) + f"\n\n{caption}\n")
    return path

