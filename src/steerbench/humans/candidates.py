"""Which parametrisation of the stagnation human tracks the reference humans' takeover rate over training.

The paper's Fig. 16 compares how often simulated and real humans take over
as the learner improves; that is the test a simulated human of the runs has
to pass.  Here the reference is the intervention data (the synthetic panel
by default): per task and learner stage, the **takeover-onset rate per 100
decision steps** (steps not inside a takeover, the onset step included, since
that is where the person decided), against the rate a candidate gate gives in
expectation on the same trajectories (the mean of its firing probability g
over those decision steps).  Correlation and RMSE over the stages say how well
it tracks (:func:`compare_candidates`).

The candidates, each its own human model name so that its runs have their own
paths (``humans/models.py``):

- ``stagnation``: the rule chosen by F1, its rates by likelihood (Table 1's
  gate, ``humans/fitting.py``);
- ``stagnation_recall``: the paper's construction: that F1 rule, firing with
  probability equal to the rule's recall while it holds (Table 4's alpha
  0.599 equals Table 1's recall), and never otherwise;
- ``stagnation_table4``: Table 4 of the paper as printed (k 9, delta -0.158,
  alpha 0.599, beta 0) with our V*;
- ``stagnation_long``: as ``stagnation``, with the F1 search over k up to 40
  (the default grid stops at 20, while the panel's patience is 15-40 steps);
- ``stagnation_rates``: k, delta, alpha and beta fitted to the per-stage onset
  rates themselves (least squares, k up to 40), rather than to the pooled
  likelihood (:func:`fit_stage_rates`).

Every candidate that is fitted is scored both in-sample (fitted on every task)
and leave-one-task-out (fitted on the other tasks, scored on the held-out
one), and the choice is made on the held-out scores.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import nnls

from ..analysis.onsets import OnsetIndex, rule_counts
from ..data.interventions import EPISODE_KEY
from .fitting import FitConfig, Prepared, fit_gate
from .gates.stagnation import StagnationGate
from .models import STAGNATION_CANDIDATES

TABLE4 = {"k": 9, "delta": -0.158, "alpha": 0.599, "beta": 0.0}
CANDIDATES = ("stagnation", *STAGNATION_CANDIDATES)  # the gate's own fit, then the human models beside it
RATE_GRID = {**StagnationGate.default_grid(), "k": list(range(1, 41))}  # the gate's grid, k to 40: the panel's patience
STAGE = ["task", "learner_step"]


@dataclass(frozen=True)
class StagedSteps:
    """Decision steps of a signals table with their stage, onset flag and signals, in episode order."""

    table: pd.DataFrame  # the decision steps only, with a ``stage`` index column
    sig: dict  # v_star and t over *all* steps (a gate's look-back needs the steps inside takeovers too)
    decision: np.ndarray  # bool over all steps

    @classmethod
    def from_tables(cls, tables: dict[str, pd.DataFrame]) -> "StagedSteps":
        table = pd.concat(tables.values(), ignore_index=True)
        table = table.sort_values(EPISODE_KEY + ["t"], kind="stable").reset_index(drop=True)
        episode_ids = table.groupby(EPISODE_KEY, sort=False).ngroup().to_numpy()
        index = OnsetIndex.build(episode_ids, table["intervening"].to_numpy(), tolerance=0)  # fitting's onsets
        onset, decision = index.onsets, index.candidates
        sig = {"v_star": table["v_star"].to_numpy(float), "t": table["t"].to_numpy()}
        steps = table.loc[decision, STAGE + ["episode_success"]].assign(onset=onset[decision])
        return cls(steps.reset_index(drop=True), sig, decision)


def reference_rates(steps: StagedSteps) -> pd.DataFrame:
    """Per task and stage: decision steps, onsets, onsets per 100 decision steps, the stage's episode success."""
    grouped = steps.table.groupby(STAGE, sort=True)
    return pd.DataFrame({"decision_steps": grouped.size(), "onsets": grouped["onset"].sum(),
                         "episode_success": grouped["episode_success"].mean()}).assign(
        reference_rate=lambda d: 100 * d["onsets"] / d["decision_steps"]).reset_index()


def model_rates(gate: StagnationGate, steps: StagedSteps) -> pd.Series:
    """Expected onsets per 100 decision steps per (task, stage) of ``gate`` on the reference's trajectories."""
    g = gate.probability(steps.sig)[steps.decision]
    return 100 * steps.table.assign(g=g).groupby(STAGE, sort=True)["g"].mean()


def fit_stage_rates(steps: StagedSteps, grid: dict | None = None) -> StagnationGate:
    """The stagnation gate whose per-stage rates fit the reference's best (least squares over the stages).

    For each (k, delta), the expected rate of stage s is alpha f_s + beta (1 - f_s), with f_s the share
    of its decision steps on which the rule holds: linear in (alpha, beta), solved by non-negative least
    squares; the (k, delta) with the smallest residual wins (ties: the earlier grid point).
    """
    grid = grid or RATE_GRID
    target = reference_rates(steps)["reference_rate"].to_numpy() / 100
    stages = steps.table.groupby(STAGE, sort=True).ngroup().to_numpy()
    counts = np.bincount(stages)
    best, best_residual = None, np.inf
    for k in grid["k"]:
        progress = StagnationGate(k=k).progress(steps.sig)[steps.decision]
        for delta in grid["delta"]:
            holds = np.bincount(stages, weights=(progress < delta).astype(float)) / counts
            design = np.column_stack([holds, 1.0 - holds])
            (alpha, beta), residual = nnls(design, target)
            if residual < best_residual - 1e-12 and alpha <= 1 and beta <= 1:
                best, best_residual = StagnationGate(k=k, delta=delta, alpha=float(alpha), beta=float(beta)), residual
    return best


def candidate_gates(tables: dict[str, pd.DataFrame], config: FitConfig | None = None) -> dict[str, StagnationGate]:
    """Every candidate's gate, fitted to ``tables`` (the reference's signals tables of some tasks)."""
    config = config or FitConfig()
    data = Prepared.from_table(pd.concat(tables.values(), ignore_index=True), config.onset_tolerance)
    likelihood = fit_gate("stagnation", data, config)
    long = fit_gate("stagnation", data, FitConfig(onset_tolerance=config.onset_tolerance,
                                                 grids={"stagnation": RATE_GRID}))
    recall = rule_counts(data.index, likelihood.rule.condition(data.sig)).recall
    return {
        "stagnation": likelihood.simulated,
        "stagnation_long": long.simulated,
        "stagnation_recall": likelihood.rule.replace(alpha=float(recall), beta=0.0),
        "stagnation_table4": StagnationGate(**TABLE4),
        "stagnation_rates": fit_stage_rates(StagedSteps.from_tables(tables)),
    }


def _agreement(reference: np.ndarray, model: np.ndarray) -> dict[str, float]:
    correlation = float(np.corrcoef(reference, model)[0, 1]) if np.std(model) > 0 and np.std(reference) > 0 else float("nan")
    return {"correlation": correlation, "rmse": float(np.sqrt(np.mean((model - reference) ** 2)))}


def compare_candidates(tables: dict[str, pd.DataFrame], config: FitConfig | None = None
                       ) -> tuple[dict[str, StagnationGate], pd.DataFrame, pd.DataFrame]:
    """(the candidates fitted on every task, per-stage rates of the reference and each, a summary per candidate).

    The summary gives correlation and RMSE over all (task, stage) points in-sample and per task, and,
    with more than one task, leave-one-task-out: each task's stages scored by the candidates fitted on
    the other tasks (pooled over the folds).
    """
    gates = candidate_gates(tables, config)
    steps = StagedSteps.from_tables(tables)
    per_stage = reference_rates(steps)
    for name, gate in gates.items():
        per_stage[name] = model_rates(gate, steps).to_numpy()
    held_out = []
    if len(tables) > 1:
        for task in tables:
            fold = candidate_gates({t: tables[t] for t in tables if t != task}, config)
            test = StagedSteps.from_tables({task: tables[task]})
            rates = reference_rates(test)
            for name, gate in fold.items():
                rates[name] = model_rates(gate, test).to_numpy()
            held_out.append(rates)
    held_out = pd.concat(held_out, ignore_index=True) if held_out else None
    rows = []
    for name in gates:
        row = {"candidate": name, "params": gate_params(gates[name]),
               **_agreement(per_stage["reference_rate"].to_numpy(), per_stage[name].to_numpy())}
        for task, part in per_stage.groupby("task"):
            agreement = _agreement(part["reference_rate"].to_numpy(), part[name].to_numpy())
            row.update({f"{task}_correlation": agreement["correlation"], f"{task}_rmse": agreement["rmse"]})
        if held_out is not None:
            loto = _agreement(held_out["reference_rate"].to_numpy(), held_out[name].to_numpy())
            row.update({"loto_correlation": loto["correlation"], "loto_rmse": loto["rmse"]})
        # how far the rate falls over training: at the first and the last stage, averaged over tasks
        row["first_stage_rate"] = float(per_stage.groupby("task")[name].first().mean())
        row["last_stage_rate"] = float(per_stage.groupby("task")[name].last().mean())
        rows.append(row)
    reference = {"candidate": "reference", "params": "", "correlation": 1.0, "rmse": 0.0,
                 "first_stage_rate": float(per_stage.groupby("task")["reference_rate"].first().mean()),
                 "last_stage_rate": float(per_stage.groupby("task")["reference_rate"].last().mean())}
    return gates, per_stage, pd.DataFrame([reference] + rows)


def gate_params(gate: StagnationGate) -> str:
    return f"k={gate.k}, delta={gate.delta:g}, alpha={gate.alpha:.4g}, beta={gate.beta:.4g}"


def best_candidate(summary: pd.DataFrame) -> str:
    """The candidate that tracks the reference best: the smallest RMSE among those with a positive
    correlation, held-out (leave-one-task-out) where there is more than one task, else in-sample."""
    summary = summary[summary["candidate"] != "reference"]
    held_out = "loto_rmse" in summary
    rmse = summary["loto_rmse"] if held_out else summary["rmse"]
    corr = summary["loto_correlation"] if held_out else summary["correlation"]
    eligible = summary.assign(score=rmse)[corr.fillna(0) > 0]
    return str((eligible if len(eligible) else summary.assign(score=rmse)).sort_values("score", kind="stable")
               .iloc[0]["candidate"])


def candidates_markdown(summary: pd.DataFrame, per_stage: pd.DataFrame, chosen: str, caption: str) -> str:
    """The comparison as Markdown: the summary per candidate, then the rates per stage."""
    def cell(value, digits=2):
        return "" if pd.isna(value) else f"{value:.{digits}f}"

    held_out = "loto_rmse" in summary
    lines = ["| candidate | parameters | correlation | RMSE | held-out correlation | held-out RMSE | "
             "rate at first / last stage |", "|---|---|---|---|---|---|---|"]
    for row in summary.to_dict("records"):
        mark = " (chosen)" if row["candidate"] == chosen else ""
        lines.append(f"| {row['candidate']}{mark} | {row['params']} | {cell(row['correlation'])} | {cell(row['rmse'])} | "
                     f"{cell(row.get('loto_correlation')) if held_out else ''} | {cell(row.get('loto_rmse')) if held_out else ''} | "
                     f"{cell(row['first_stage_rate'])} / {cell(row['last_stage_rate'])} |")
    names = [c for c in summary["candidate"] if c != "reference"]
    lines += ["", "| task | learner stage | its episodes' success | decision steps | reference | " + " | ".join(names) + " |",
              "|---|---|---|---|---|" + "---|" * len(names)]
    for row in per_stage.to_dict("records"):
        lines.append(f"| {row['task']} | {row['learner_step']} | {row['episode_success']:.0%} | {row['decision_steps']} | "
                     f"{row['reference_rate']:.2f} | " + " | ".join(f"{row[n]:.2f}" for n in names) + " |")
    return "\n".join(lines) + f"\n\n{caption}\n"
