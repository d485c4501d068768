"""Fitting the gating models to intervention data, and Table 1.

Per gate (Appendix B.2.3):

1. its *shape* parameters (stagnation's k and delta, a threshold, a cost) are
   chosen by grid search for the F1 of its rule predicting takeover onsets
   (:mod:`steerbench.analysis.onsets`, within ``onset_tolerance`` steps);
2. its *rate* parameters (alpha and beta, a flip probability, a temperature,
   the random rate) are then calibrated by maximum likelihood of the onsets
   at the decision steps, because F1 alone would always prefer a gate that
   fires at every opportunity;
3. one unified model across tasks, evaluated leave-one-task-out: fitted on
   all tasks but one, scored on the one left out, counts pooled over folds.
   The parameters that later runs use are then fitted on every task.

The input is the *signals* table (one row per logged step with V*, Q* and the
rest, :func:`signals_table`), so fitting never touches a network.  The
takeover-length distribution for simulated humans (bottom 75 % of the
observed lengths) is fitted here too and written with the parameters.
"""

from __future__ import annotations

import itertools
import json
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..analysis.onsets import OnsetCounts, OnsetIndex, expected_counts, rule_counts
from ..data.interventions import EPISODE_KEY, takeover_segments
from ..envs.tasks import obs_key_dims
from .gates import GATES, Gate, fitted_gates, make_gate
from .signals import SIGNALS, compute_signals
from .takeover import SegmentLengths
from ..errors import InputError

# Table 1 of the paper (held-out human data); the paper reports no F1 and no other gates.
PAPER_TABLE1 = {
    "stagnation": {"precision": 0.141, "recall": 0.599},
    "q_value": {"precision": 0.058, "recall": 0.4848},
    "random": {"precision": 0.061, "recall": 0.061},
}
PAPER_NAMES = {"stagnation": "Ours (stagnation)", "q_value": "Action-Suboptimality", "random": "Random"}


@dataclass(frozen=True)
class FitConfig:
    """``humans.fit``: how gates are fitted to intervention data."""

    onset_tolerance: int = 5  # steps within which a predicted takeover counts as matching an onset
    segment_quantile: float = 0.75  # simulated takeovers draw from the bottom 75 % of observed lengths
    gates: tuple[str, ...] | None = None  # gates fitted and listed in Table 1; None: every gate fitted on its own
    grids: dict = field(default_factory=dict)  # {gate: {param: [values]}}; unset: each gate's default_grid

    def __post_init__(self) -> None:
        if self.gates is None:  # the registry's list, so that a new gate module is fitted without another edit
            object.__setattr__(self, "gates", fitted_gates())
        if not self.gates:
            raise ValueError("fit.gates: expected at least one gate")
        if self.onset_tolerance < 0:
            raise ValueError(f"fit.onset_tolerance: expected steps >= 0, got {self.onset_tolerance}")
        unknown = sorted(set(self.gates) - set(GATES))
        if unknown:
            raise ValueError(f"fit.gates: unknown gate(s) {unknown}; expected some of {sorted(GATES)}")
        for name, grid in self.grids.items():
            if name not in GATES:
                raise ValueError(f"fit.grids: unknown gate {name!r}; expected some of {sorted(GATES)}")
            allowed = set(GATES[name].shape_params)
            for param, values in (grid or {}).items():
                if param not in allowed:
                    raise ValueError(f"fit.grids.{name}: {param!r} is not a shape parameter; expected some of {sorted(allowed)}")
                if not isinstance(values, (list, tuple)) or not values:
                    raise ValueError(f"fit.grids.{name}.{param}: expected a non-empty list of values")
        for name in self.gates:  # a shape parameter without values would be left at its default, unfitted
            missing = [param for param in GATES[name].shape_params if param not in self.grid(name)]
            if missing:
                raise ValueError(f"fit.grids.{name}: gate {name!r} declares shape_params "
                                 f"{list(GATES[name].shape_params)}, but neither its default_grid() nor "
                                 f"humans.fit.grids.{name} gives values for {missing}; expected a list of values "
                                 f"to search for each (one value holds it fixed)")

    def grid(self, name: str) -> dict[str, list]:
        return {**GATES[name].default_grid(), **(self.grids.get(name) or {})}


# -- the signals table --------------------------------------------------------------


def signals_table(interventions: pd.DataFrame, bundle, discount: float) -> pd.DataFrame:
    """One row per logged step: the episode keys, who was in control, and every gate signal."""
    observations = np.stack(interventions["observation"].to_numpy())
    actions = np.stack(interventions["policy_action"].to_numpy())
    width = sum(obs_key_dims(bundle.task).values())
    if observations.shape[1] != width or actions.shape[1] != bundle.action_dim:
        raise InputError(
            f"interventions of task {bundle.task!r}: observations {observations.shape[1]}-D and actions "
            f"{actions.shape[1]}-D, but the expert takes {width}-D observations and {bundle.action_dim}-D actions"
        )
    signals = compute_signals(bundle, observations, actions, SIGNALS)
    keep = EPISODE_KEY + ["t", "intervening", "learner_step", "episode_success", "source"]
    table = interventions[keep].reset_index(drop=True).copy()
    for name, values in signals.items():
        table[name] = values
    table["discount"] = float(discount)
    return table


@dataclass
class Prepared:
    """One task's (or several tasks') signals, ready for scoring."""

    sig: dict[str, np.ndarray]
    index: OnsetIndex

    @classmethod
    def from_table(cls, table: pd.DataFrame, tolerance: int) -> "Prepared":
        table = table.sort_values(EPISODE_KEY + ["t"], kind="stable").reset_index(drop=True)
        sig = {name: table[name].to_numpy(dtype=float) for name in SIGNALS if name in table}
        sig["t"] = table["t"].to_numpy()
        episode_ids = table.groupby(EPISODE_KEY, sort=False).ngroup().to_numpy()
        return cls(sig, OnsetIndex.build(episode_ids, table["intervening"].to_numpy(), tolerance))


# -- fitting one gate ------------------------------------------------------------------


@dataclass(frozen=True)
class GateFit:
    """A gate fitted to data: its F1-best rule, the calibrated gate that simulations use, the rule's F1."""

    rule: Gate
    simulated: Gate
    rule_f1: float


def fit_gate(name: str, data: Prepared, config: FitConfig) -> GateFit:
    """The best-F1 rule for gate ``name`` on ``data``, and that gate with its rates calibrated by likelihood."""
    base = make_gate(name)
    grid = config.grid(name)
    params = list(base.shape_params)  # FitConfig has checked that the grid gives values for each
    best, best_f1 = base, -1.0
    for values in itertools.product(*(grid[p] for p in params)):
        candidate = base.replace(**dict(zip(params, values)))
        f1 = rule_counts(data.index, candidate.condition(data.sig)).f1
        if f1 > best_f1:  # strictly: ties keep the earlier grid point, so the fit is deterministic
            best, best_f1 = candidate, f1
    return GateFit(best, best.calibrated(data.sig, data.index.onsets, data.index.candidates, grid), best_f1)


def score_gate(fit: GateFit, data: Prepared) -> tuple[OnsetCounts, OnsetCounts | None]:
    """(expected counts of the gate as simulated, counts of its deterministic rule or None for random)."""
    simulated = expected_counts(data.index, fit.simulated.probability(data.sig))
    rule = None if not fit.rule.shape_params else rule_counts(data.index, fit.rule.condition(data.sig))
    return simulated, rule


def jsonable_params(gate: Gate) -> dict:
    return {k: (round(v, 6) if isinstance(v, float) else v) for k, v in gate.params().items()}


def fit_all(tables: dict[str, pd.DataFrame], config: FitConfig, log=print) -> dict:
    """Leave-one-task-out evaluation and the final fit on every task, for every gate in ``config.gates``."""
    tasks = sorted(tables)

    def prepare(subset):
        return Prepared.from_table(pd.concat([tables[t] for t in subset], ignore_index=True), config.onset_tolerance)

    everything = prepare(tasks)
    held_out = tasks if len(tasks) > 1 else []  # one task: nothing to hold out
    # Each fold: (the held-out task's data, the other tasks' data), the same for every gate.
    folds_data = {task: (prepare([task]), prepare([t for t in tasks if t != task])) for task in held_out}
    result = {"tasks": tasks, "gates": {}}
    for name in config.gates:
        simulated, rule, folds = OnsetCounts(), OnsetCounts(), []
        for task, (test, train) in folds_data.items():
            fold = fit_gate(name, train, config)
            sim, rul = score_gate(fold, test)
            simulated, rule = simulated + sim, rule + (rul or OnsetCounts())
            folds.append({"held_out": task, "params": jsonable_params(fold.simulated),
                          "rule_params": jsonable_params(fold.rule), "train_rule_f1": fold.rule_f1,
                          **{f"held_out_{k}": v for k, v in sim.metrics().items()}})
        final = fit_gate(name, everything, config)
        if not held_out:  # one task: nothing to hold out, so say that the scores are in-sample
            simulated, rule = score_gate(final, everything)
            rule = rule or OnsetCounts()
        # Imported HITL files do not record the learner's action during a takeover, so gates that read
        # it (q_policy, action_diff) cannot fire at those onsets: count them, so a table says so.
        blind = np.zeros(len(everything.index.onsets), dtype=bool)
        for signal in GATES[name].signals:
            blind |= np.isnan(everything.sig[signal])
        blind_onsets = int(np.sum(blind & everything.index.onsets))
        entry = {
            "onsets_without_signals": blind_onsets,
            "params": jsonable_params(final.simulated),  # what simulated humans use
            "rule_params": jsonable_params(final.rule),
            "evaluation": "leave-one-task-out" if held_out else "in-sample (one task)",
            "simulated": simulated.metrics(),
            "rule": rule.metrics() if GATES[name].shape_params else None,
            "onsets": simulated.onsets,
            "folds": folds,
        }
        result["gates"][name] = entry
        log(f"[fit] {name}: precision {simulated.precision:.3f} recall {simulated.recall:.3f} f1 {simulated.f1:.3f} "
            f"params {entry['params']}", flush=True)
        if not (GATES[name].shape_params or GATES[name].rate_params):
            log(f"[fit] {name}: declares no shape_params or rate_params, so nothing was fitted: the parameters "
                f"above are its code defaults, which its runs use under humans.parameters: fitted (under "
                f"humans.parameters: config they use humans.gates.{name})", flush=True)
        if blind_onsets:
            log(f"[fit] warning: {name} reads {list(GATES[name].signals)}, unknown at {blind_onsets} of "
                f"{int(everything.index.onsets.sum())} onsets (no learner action logged there); it cannot predict those",
                flush=True)
    return result


def fit_segment_lengths(interventions_or_signals: pd.DataFrame, quantile: float) -> SegmentLengths:
    return SegmentLengths.from_observed(takeover_segments(interventions_or_signals)["length"], quantile)


# -- Table 1 ------------------------------------------------------------------------


def table1(fit: dict) -> pd.DataFrame:
    rows = []
    for name, entry in fit["gates"].items():
        paper = PAPER_TABLE1.get(name, {})
        rule = entry["rule"] or {}
        rows.append(
            {
                "model": name,
                "precision": entry["simulated"]["precision"],
                "recall": entry["simulated"]["recall"],
                "f1": entry["simulated"]["f1"],
                "rule_precision": rule.get("precision", np.nan),
                "rule_recall": rule.get("recall", np.nan),
                "rule_f1": rule.get("f1", np.nan),
                "paper_precision": paper.get("precision", np.nan),
                "paper_recall": paper.get("recall", np.nan),
                "params": json.dumps(entry["params"], sort_keys=True),
                "rule_params": json.dumps({k: entry["rule_params"][k] for k in GATES[name].shape_params}, sort_keys=True),
                "evaluation": entry["evaluation"],
                "onsets_without_signals": entry.get("onsets_without_signals", 0),
            }
        )
    return pd.DataFrame(rows)


def table1_markdown(table: pd.DataFrame, caption: str) -> str:
    def cell(value, digits=3):
        return "" if pd.isna(value) else f"{value:.{digits}f}"

    lines = [
        "| model | precision | recall | F1 | rule precision | rule recall | rule F1 | paper precision | paper recall | fitted gate | fitted rule |",
        "|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for row in table.itertuples():
        label = PAPER_NAMES.get(row.model, row.model)
        params = ", ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in json.loads(row.params).items())
        rule = ", ".join(f"{k}={v}" for k, v in json.loads(row.rule_params).items())
        lines.append(
            f"| {label} | {cell(row.precision)} | {cell(row.recall)} | {cell(row.f1)} | {cell(row.rule_precision)} | "
            f"{cell(row.rule_recall)} | {cell(row.rule_f1)} | {cell(row.paper_precision)} | {cell(row.paper_recall, 4)} | "
            f"{params} | {rule} |"
        )
    return "\n".join(lines) + "\n\n" + caption + "\n"
