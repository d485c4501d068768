"""Simulated human models by their names (docs/architecture.md), built from what fitting wrote.

The runs of the learning algorithms take their humans from here, so the fitted
parameters and takeover lengths reach them through the DAG
(``results/<scale>/humans/fitted.json``), never as hand-copied numbers:

- a gate name (``stagnation``, ``q_value``, ``action_diff``, ``random``,
  ``boltzmann``, ``probit``): that gate with its fitted parameters, pi_h
  correcting; ``perfect_expert``: the stagnation gate's fitted timing with pi*
  correcting;
- a stagnation candidate (``stagnation_long``, ``stagnation_recall``,
  ``stagnation_table4``, ``stagnation_rates``): the stagnation gate with the
  parametrisation of that name, written by fitting into ``fitted.json``'s
  ``candidates`` (``humans/candidates.py`` compares them by how their takeover
  rate follows the learner's progress); pi_h correcting;
- ``panel``: one participant of the synthetic panel supervising live (its
  traits drawn as in ``humans.panel``), for the "reference human" analyses.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from ..config import ConfigError
from ..errors import InputError
from .gates import GATES, make_gate
from .panel import PanelConfig, ParticipantSupervisor, TaskView
from .simulated import SimulatedHuman
from .takeover import SegmentLengths

# The stagnation gate's candidate parametrisations (humans/candidates.py; "stagnation" itself is the gate's fit).
STAGNATION_CANDIDATES = ("stagnation_long", "stagnation_recall", "stagnation_table4", "stagnation_rates")


def human_model_names() -> tuple[str, ...]:
    """Every human model a run may name: each registered gate (also one registered after import), the
    stagnation candidates, and the synthetic panel."""
    return tuple(sorted(GATES)) + STAGNATION_CANDIDATES + ("panel",)


def fitted_as() -> dict[str, str]:
    """Gates whose timing is another gate's fit (perfect_expert: stagnation's), read from the registry."""
    return {name: gate.fitted_as for name, gate in GATES.items() if gate.fitted_as}


def load_fit(path: str | Path) -> dict:
    """A ``fitted.json``, checked for what the runs read from it."""
    path = Path(path)
    try:
        fit = json.loads(path.read_text())
    except FileNotFoundError:
        raise InputError(f"{path}: no fitted humans; run the fit_humans rule first") from None
    except json.JSONDecodeError as error:
        raise InputError(f"{path}: not valid JSON ({error})") from None
    for key in ("gates", "segment_lengths"):
        if key not in fit:
            raise InputError(f"{path}: missing key {key!r}; expected the output of `steerbench fit-humans`")
    if not fit["segment_lengths"].get("lengths"):
        raise InputError(f"{path}: segment_lengths.lengths is empty")
    return fit


def fitted_gate(name: str, fit: dict, where: str = "fitted.json"):
    """The gate ``name`` with the parameters fitting found (perfect_expert: stagnation's; a candidate: its own)."""
    if name in STAGNATION_CANDIDATES:
        candidates = fit.get("candidates") or {}
        if name not in candidates:
            raise InputError(f"{where}: no parameters for human model {name!r}; refit with "
                             f"`steerbench fit-humans --out-candidates ...` (the fit_humans rule does)")
        return make_gate("stagnation", candidates[name]["params"])
    source = fitted_as().get(name, name)
    if source not in fit["gates"]:
        raise InputError(f"{where}: no fitted parameters for gate {source!r} (fitted: {sorted(fit['gates'])}); "
                         f"list it in humans.fit.gates (null: every registered gate) and refit "
                         f"(`snakemake -R fit_humans`, or `steerbench fit-humans`)")
    return make_gate(name, fit["gates"][source]["params"])


@dataclass(frozen=True)
class SimulatedHumanConfig:
    """The part of ``humans:`` that decides how a simulated human is built for a run."""

    parameters: str = "fitted"  # fitted: the gate's parameters from fitted.json; config: those of `gates` below
    gates: dict = field(default_factory=dict)  # humans.gates: {gate: {param: value}} (e.g. the paper's Table 4)
    action_noise: float = 0.0  # std of Gaussian noise on the corrective actions

    def __post_init__(self) -> None:
        if self.parameters not in ("fitted", "config"):
            raise ValueError(f"humans.parameters: expected 'fitted' or 'config', got {self.parameters!r}")
        if self.action_noise < 0:
            raise ValueError(f"humans.action_noise: expected a standard deviation >= 0, got {self.action_noise}")
        for name, params in self.gates.items():  # every block typed now, not when a run first builds its gate
            if name not in GATES:
                raise ConfigError(f"humans.gates.{name}: not a registered gate; registered: {sorted(GATES)} "
                                  f"(a new one's module must be imported in humans/gates/__init__.py)")
            make_gate(name, params)


def human_for_run(name: str, bundle, fit: dict, config: SimulatedHumanConfig, seed: int = 0, **panel_args):
    """The supervisor a run uses: its gate's parameters fitted or from config, lengths always from the data."""
    if config.parameters == "config" and name in GATES:
        gate = make_gate(name, config.gates.get(name, {}))
        lengths = SegmentLengths(tuple(int(x) for x in fit["segment_lengths"]["lengths"]))
        return SimulatedHuman(gate, bundle, lengths, seed=seed, action_noise=config.action_noise)
    return simulated_human(name, bundle, fit, seed=seed, action_noise=config.action_noise, **panel_args)


def simulated_human(name: str, bundle, fit: dict, seed: int = 0, action_noise: float = 0.0, env=None,
                    panel: PanelConfig | None = None, participant: int = 0):
    """A :class:`~steerbench.runs.mixture.Supervisor` for human model ``name`` on ``bundle``'s task."""
    if name not in human_model_names():
        raise InputError(f"human model {name!r}: expected one of {list(human_model_names())}")
    if name == "panel":
        if env is None:
            raise ValueError("human model 'panel' watches the scene, so it needs the environment")
        person = (panel or PanelConfig()).draw_participants()[participant]
        operator = bundle.pi_h if (panel or PanelConfig()).operator == "pi_h" else bundle.pi_star
        return ParticipantSupervisor(person, operator, lambda obs: TaskView.from_env(env, obs))
    lengths = SegmentLengths(tuple(int(x) for x in fit["segment_lengths"]["lengths"]))
    return SimulatedHuman(fitted_gate(name, fit), bundle, lengths, seed=seed, action_noise=action_noise)
