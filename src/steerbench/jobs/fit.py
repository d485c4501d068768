"""Fit every gate to intervention data (leave-one-task-out): fitted.json, Table 1, the stagnation candidates."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Callable

import pandas as pd

from .common import data_caption


def fit_humans(tables: dict, config, scale: str, out_table: str | Path, out_fit: str | Path | None = None,
               out_candidates: str | Path | None = None, log: Callable = print) -> dict:
    """Fit the gates of ``config`` (a ``humans.fitting.FitConfig``) to the signals ``tables`` (task -> DataFrame).

    Writes Table 1 (``out_table`` and its ``.md``), and where given ``fitted.json`` and the candidates'
    table; returns the fit.
    """
    from ..fileio import atomic_write_text, atomic_write_with
    from ..humans.fitting import fit_all, fit_segment_lengths, table1, table1_markdown
    from ..provenance import provenance

    fit = fit_all(tables, config)
    signals = pd.concat(tables.values(), ignore_index=True)
    lengths = fit_segment_lengths(signals, config.segment_quantile)
    caption = data_caption(tables, scale)
    if out_candidates:
        from ..humans.candidates import best_candidate, candidates_markdown, compare_candidates
        from ..humans.fitting import jsonable_params

        gates, per_stage, summary = compare_candidates(tables, config)
        chosen = best_candidate(summary)
        fit["candidates"] = {name: {"gate": "stagnation", "params": jsonable_params(gate)} for name, gate in gates.items()}
        fit["best_candidate"] = chosen
        atomic_write_with(out_candidates, lambda tmp: summary.assign(scale=scale, data=caption).to_csv(tmp, index=False))
        evaluation = "held-out: leave-one-task-out" if "loto_rmse" in summary else "in-sample (one task)"
        note = (f"Takeover onsets per 100 decision steps (steps not inside a takeover), per task and learner stage, "
                f"of the reference data and, in expectation on the same trajectories, of each stagnation "
                f"candidate (humans/candidates.py). Correlation and RMSE over the stages, in-sample and {evaluation}; "
                f"chosen: the smallest held-out RMSE with a positive correlation. {caption}.")
        atomic_write_text(Path(out_candidates).with_suffix(".md"), candidates_markdown(summary, per_stage, chosen, note))
        log(f"[fit] candidates: best tracking the reference's rate is {chosen}")
    from ..plots.human_analyses import provenance as data_source

    fit.update(
        onset_tolerance=config.onset_tolerance,
        segment_lengths={"quantile": config.segment_quantile, "lengths": list(lengths.lengths)},
        data=caption,
        data_source=data_source(signals),  # what the runs' gates were fitted to
        provenance=provenance(),
    )
    if out_fit:
        atomic_write_text(out_fit, json.dumps(fit, indent=2) + "\n")
    table = table1(fit).assign(scale=scale, data=caption)
    atomic_write_with(out_table, lambda tmp: table.to_csv(tmp, index=False))
    note = (
        f"Onset prediction ({fit['gates'][config.gates[0]]['evaluation']}, onsets matched within "
        f"{config.onset_tolerance} steps). precision/recall/F1: the gate as simulated (its fitted firing "
        "probabilities, in expectation); rule: its deterministic condition alone. Paper: Table 1 of the STEER paper, "
        f"on real human data. {caption}."
    )
    atomic_write_text(Path(out_table).with_suffix(".md"), table1_markdown(table, note))
    return fit
