"""Learning curves of the RLPD experts: evaluation success against env steps, one line per task."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pandas as pd  # noqa: E402

REQUIRED_COLUMNS = ("step", "success_rate")


def read_eval_tables(paths: dict[str, str | Path]) -> pd.DataFrame:
    """Tidy table (task, step, success_rate, ...) from each task's eval.csv."""
    frames = []
    for task, path in paths.items():
        table = pd.read_csv(path)
        missing = [c for c in REQUIRED_COLUMNS if c not in table.columns]
        if missing:
            raise ValueError(f"{path}: missing column(s) {missing}; expected an expert eval.csv")
        frames.append(table.assign(task=task))
    return pd.concat(frames, ignore_index=True)


def plot_expert_curves(table: pd.DataFrame, out_stem: str | Path, scale: str) -> list[Path]:
    """Write ``<out_stem>.pdf`` and ``.png``; the footnote names the scale and the data's origin."""
    fig, ax = plt.subplots(figsize=(5.5, 3.5))
    for task, rows in table.groupby("task", sort=False):
        ax.plot(rows["step"], rows["success_rate"], marker="o", markersize=3, label=task)
    ax.axhline(0.5, color="grey", lw=0.6, ls=":")
    ax.axhline(0.7, color="grey", lw=0.6, ls=":")
    ax.set_xlabel("env steps")
    ax.set_ylabel("evaluation success rate")
    ax.set_ylim(-0.02, 1.02)
    ax.legend(title="task", frameon=False)
    ax.set_title("RLPD experts (dotted: the 50-70 % band for pi_h)", fontsize=9)
    fig.text(0.01, 0.01, f"scale: {scale}; data: RLPD training from scripted demonstrations", fontsize=7, color="grey")
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    out_stem = Path(out_stem)
    out_stem.parent.mkdir(parents=True, exist_ok=True)
    written = [out_stem.with_suffix(".pdf"), out_stem.with_suffix(".png")]
    fig.savefig(written[0], metadata={"CreationDate": None})
    fig.savefig(written[1], dpi=150)
    plt.close(fig)
    return written
