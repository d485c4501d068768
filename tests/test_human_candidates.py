"""The stagnation candidates: per-stage takeover rates, the fit to them, the choice, the human models."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from steerbench.humans.candidates import (StagedSteps, best_candidate, fit_stage_rates, model_rates,
                                          reference_rates)
from steerbench.humans.gates.stagnation import StagnationGate


def episode(task, stage, episode_id, v_star, intervening, success=False):
    n = len(v_star)
    return pd.DataFrame({"task": task, "participant": "P1", "episode": episode_id, "t": np.arange(n),
                         "intervening": intervening, "learner_step": stage, "episode_success": success,
                         "v_star": v_star})


def two_stages():
    """Stage 0: V* flat (always stagnating), 3 onsets in 100 steps; stage 1: V* rising, 1 onset in 100."""
    flat = np.full(100, 0.5)
    rising = np.linspace(0.0, 1.0, 100)
    takeovers = np.zeros(100, bool)
    takeovers[[10, 11, 40, 70, 71, 72]] = True  # onsets at 10, 40, 70; 3 steps inside takeovers
    one = np.zeros(100, bool)
    one[[50, 51]] = True
    return {"lift": pd.concat([episode("lift", 0, 0, flat, takeovers), episode("lift", 1, 1, rising, one, True)])}


def test_reference_rates_count_onsets_per_100_decision_steps():
    rates = reference_rates(StagedSteps.from_tables(two_stages()))
    assert list(rates["onsets"]) == [3, 1]
    assert list(rates["decision_steps"]) == [97, 99]  # the steps inside a takeover after its onset do not decide
    assert rates["reference_rate"].to_numpy() == pytest.approx([300 / 97, 100 / 99])
    assert list(rates["episode_success"]) == [0.0, 1.0]


def test_model_rates_are_the_mean_firing_probability_over_decision_steps():
    steps = StagedSteps.from_tables(two_stages())
    gate = StagnationGate(k=5, delta=0.01, alpha=0.2, beta=0.01)
    rates = model_rates(gate, steps).to_numpy()
    # stage 0: V* never rises, so the rule holds everywhere; stage 1: it holds only at t = 0 (no look-back)
    assert rates[0] == pytest.approx(20.0)
    assert rates[1] == pytest.approx(100 * (0.2 * 1 + 0.01 * 98) / 99)


def test_the_rate_fit_reproduces_rates_that_a_stagnation_gate_can_make():
    steps = StagedSteps.from_tables(two_stages())
    gate = fit_stage_rates(steps, {"k": [3, 5], "delta": [0.001, 0.01]})
    assert model_rates(gate, steps).to_numpy() == pytest.approx(reference_rates(steps)["reference_rate"].to_numpy(), abs=0.05)
    assert gate.alpha > gate.beta >= 0  # it fires while stagnating, rarely otherwise


def test_the_choice_is_the_smallest_held_out_rmse_with_a_positive_correlation():
    summary = pd.DataFrame({"candidate": ["reference", "a", "b", "c"], "loto_rmse": [np.nan, 0.3, 0.2, 0.1],
                            "loto_correlation": [np.nan, 0.5, 0.4, -0.2], "rmse": [0, 0.3, 0.2, 0.1],
                            "correlation": [1, 0.5, 0.4, -0.2]})
    assert best_candidate(summary) == "b"  # c is closer but does not follow the reference's trend
    assert best_candidate(summary.drop(columns=["loto_rmse", "loto_correlation"])) == "b"


def test_each_candidate_is_a_human_model_built_from_fitted_json():
    from steerbench.errors import InputError
    from steerbench.humans.models import STAGNATION_CANDIDATES, fitted_gate, human_model_names

    assert set(STAGNATION_CANDIDATES) <= set(human_model_names())
    fit = {"gates": {"stagnation": {"params": {"k": 17, "delta": 0.0, "alpha": 0.03, "beta": 0.01}}},
           "candidates": {"stagnation_rates": {"gate": "stagnation",
                                               "params": {"k": 10, "delta": 0.06, "alpha": 0.02, "beta": 0.0}}}}
    gate = fitted_gate("stagnation_rates", fit)
    assert (gate.k, gate.delta, gate.alpha, gate.beta) == (10, 0.06, 0.02, 0.0)
    assert fitted_gate("stagnation", fit).k == 17
    with pytest.raises(InputError, match="no parameters for human model 'stagnation_long'; refit"):
        fitted_gate("stagnation_long", fit)
