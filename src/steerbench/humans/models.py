"""Simulated human models by their DESIGN.md names, built from what fitting wrote.

The runs of the learning algorithms take their humans from here, so the fitted
parameters and takeover lengths reach them through the DAG
(``results/<scale>/humans/fitted.json``), never as hand-copied numbers:

- a gate name (``stagnation``, ``q_value``, ``action_diff``, ``random``,
  ``boltzmann``, ``probit``): that gate with its fitted parameters, pi_h
  correcting; ``perfect_expert``: the stagnation gate's fitted timing with pi*
  correcting;
- ``panel``: one participant of the synthetic panel supervising live (its
  traits drawn as in ``humans.panel``), for the "reference human" analyses.
"""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import InputError
from .gates import GATES, make_gate
from .panel import PanelConfig, ParticipantSupervisor, TaskView
from .simulated import SimulatedHuman
from .takeover import SegmentLengths

HUMAN_MODELS = tuple(sorted(GATES)) + ("panel",)
FITTED_AS = {"perfect_expert": "stagnation"}  # models whose timing is another gate's fit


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
    """The gate ``name`` with the parameters fitting found (perfect_expert: stagnation's)."""
    source = FITTED_AS.get(name, name)
    if source not in fit["gates"]:
        raise InputError(f"{where}: no fitted parameters for gate {source!r} (fitted: {sorted(fit['gates'])})")
    return make_gate(name, fit["gates"][source]["params"])


def simulated_human(name: str, bundle, fit: dict, seed: int = 0, action_noise: float = 0.0, env=None,
                    panel: PanelConfig | None = None, participant: int = 0):
    """A :class:`~steerbench.humans.mixture.Supervisor` for human model ``name`` on ``bundle``'s task."""
    if name not in HUMAN_MODELS:
        raise InputError(f"human model {name!r}: expected one of {list(HUMAN_MODELS)}")
    if name == "panel":
        if env is None:
            raise ValueError("human model 'panel' watches the scene, so it needs the environment")
        person = (panel or PanelConfig()).draw_participants()[participant]
        operator = bundle.pi_h if (panel or PanelConfig()).operator == "pi_h" else bundle.pi_star
        return ParticipantSupervisor(person, operator, lambda obs: TaskView.from_env(env, obs))
    lengths = SegmentLengths(tuple(int(x) for x in fit["segment_lengths"]["lengths"]))
    return SimulatedHuman(fitted_gate(name, fit), bundle, lengths, seed=seed, action_noise=action_noise)
