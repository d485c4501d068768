"""What every figure shares: the headless backend and byte-stable PDF + PNG output."""

from __future__ import annotations

import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from ..fileio import atomic_write_with  # noqa: E402


def save_figure(fig, out_stem: str | Path) -> list[Path]:
    """Write ``<stem>.pdf`` (no creation date, so reruns are byte-identical) and ``<stem>.png``; close ``fig``."""
    out_stem = Path(out_stem)
    written = [out_stem.with_suffix(".pdf"), out_stem.with_suffix(".png")]
    atomic_write_with(written[0], lambda tmp: fig.savefig(tmp, format="pdf", metadata={"CreationDate": None}))
    atomic_write_with(written[1], lambda tmp: fig.savefig(tmp, format="png", dpi=150))
    plt.close(fig)
    return written


def footnote(fig, text: str) -> None:
    """The scale and data provenance every figure carries, wrapped to the figure's width."""
    width = max(40, int(fig.get_figwidth() * 19))  # characters of 7-pt text per line
    fig.text(0.01, 0.005, textwrap.fill(text, width), fontsize=7, color="grey", va="bottom")
