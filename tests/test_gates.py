"""Gating models: decisions on hand-made histories, the registry, parameter recovery by fitting."""

import numpy as np
import pytest

from humans_helpers import simulate_gate_table
from steerbench.config import ConfigError
from steerbench.humans.fitting import FitConfig, Prepared, fit_all, fit_gate
from steerbench.humans.gates import GATES, make_gate
from steerbench.humans.gates.base import lagged


def history(**signals):
    n = len(next(iter(signals.values())))
    return {**{k: np.asarray(v, dtype=float) for k, v in signals.items()}, "t": np.arange(n)}


def test_every_design_name_is_registered():
    assert {"stagnation", "q_value", "action_diff", "random", "boltzmann", "probit", "perfect_expert"} <= set(GATES)


def test_stagnation_defaults_are_the_paper_fit():
    gate = make_gate("stagnation")
    assert (gate.k, gate.delta, gate.alpha) == (9, -0.158, 0.599)


def test_lagged_stops_at_the_episode_start():
    values = np.array([10.0, 11, 12, 13, 20, 21])
    t = np.array([0, 1, 2, 3, 0, 1])  # a second episode starts at index 4
    assert lagged(values, t, 2).tolist() == [10, 10, 10, 11, 20, 20]


def test_stagnation_fires_alpha_when_value_falls_over_k_steps():
    gate = make_gate("stagnation", {"k": 3, "delta": -0.1, "alpha": 0.7, "beta": 0.05})
    sig = history(v_star=[0.5, 0.5, 0.5, 0.35, 0.6, 0.62, 0.64])
    # progress over 3 steps: 0, 0, 0, -0.15, 0.1, 0.27, 0.29  (first steps compare with s_0)
    assert gate.condition(sig).tolist() == [False, False, False, True, False, False, False]
    assert gate.probability(sig).tolist() == [0.05, 0.05, 0.05, 0.7, 0.05, 0.05, 0.05]


def test_stagnation_with_positive_delta_fires_on_a_plateau():
    gate = make_gate("stagnation", {"k": 2, "delta": 0.05, "alpha": 1.0})
    sig = history(v_star=[0.2, 0.3, 0.4, 0.41, 0.42, 0.5])
    # progress over 2 steps: 0, 0.1, 0.2, 0.11, 0.02, 0.09
    assert gate.condition(sig).tolist() == [True, False, False, False, True, False]


def test_q_value_gate_thresholds_the_value_gap_and_flips():
    gate = make_gate("q_value", {"threshold": 0.1, "flip": 0.2})
    sig = history(q_expert=[0.9, 0.9, 0.5], q_policy=[0.85, 0.7, np.nan])
    assert gate.condition(sig).tolist() == [False, True, False]  # an unknown policy action never triggers
    assert gate.probability(sig).tolist() == pytest.approx([0.2, 0.8, 0.2])


def test_action_diff_gate_thresholds_the_distance_to_pi_star():
    gate = make_gate("action_diff", {"threshold": 0.5, "alpha": 0.9, "beta": 0.0})
    sig = history(action_diff=[0.1, 0.5, 0.51, 2.0])
    assert gate.probability(sig).tolist() == [0.0, 0.0, 0.9, 0.9]


def test_random_gate_ignores_the_robot():
    gate = make_gate("random", {"rate": 0.03})
    assert gate.probability(history(v_star=[0.1, 0.9, 0.0])).tolist() == [0.03, 0.03, 0.03]


def test_boltzmann_gate_is_a_logit_choice_with_a_cost():
    gate = make_gate("boltzmann", {"cost": 0.1, "temperature": 0.05})
    sig = history(q_expert=[0.6, 0.6, 0.6], q_policy=[0.5, 0.4, 0.6])
    expected = 1 / (1 + np.exp(-(np.array([0.1, 0.2, 0.0]) - 0.1) / 0.05))
    assert gate.probability(sig) == pytest.approx(expected)
    assert gate.probability(sig)[0] == pytest.approx(0.5)


def test_probit_gate_uses_the_human_action_value():
    gate = make_gate("probit", {"c": 0.05, "sigma": 0.1})
    sig = history(q_human=[0.7, 0.6], q_policy=[0.65, 0.7])
    assert gate.probability(sig)[0] == pytest.approx(0.5)
    assert gate.probability(sig)[1] == pytest.approx(0.0668, abs=1e-3)  # Phi(-1.5)


def test_perfect_expert_is_stagnation_timing_with_pi_star():
    perfect, stagnation = make_gate("perfect_expert"), make_gate("stagnation")
    assert perfect.corrective_policy == "pi_star" and stagnation.corrective_policy == "pi_h"
    sig = history(v_star=np.linspace(1, 0, 20))
    assert perfect.probability(sig).tolist() == stagnation.probability(sig).tolist()


def test_bad_gate_parameters_name_the_config_path():
    with pytest.raises(ConfigError, match=r"humans\.gates\.stagnation\.k: expected an integer"):
        make_gate("stagnation", {"k": 1.5})
    with pytest.raises(ConfigError, match=r"humans\.gates\.stagnation: unknown key\(s\) \['kk'\]"):
        make_gate("stagnation", {"kk": 3})
    with pytest.raises(ConfigError, match=r"humans\.gates\.random.*rate: expected a probability"):
        make_gate("random", {"rate": 2.0})
    with pytest.raises(ValueError, match=r"unknown gate 'oracle'"):
        make_gate("oracle")


def test_stagnation_parameters_are_recovered_by_fitting():
    truth = make_gate("stagnation", {"k": 6, "delta": -0.1, "alpha": 0.6, "beta": 0.005})
    table = simulate_gate_table(truth, episodes=150, seed=1)
    config = FitConfig(onset_tolerance=0)
    fit = fit_gate("stagnation", Prepared.from_table(table, 0), config)
    fitted = fit.simulated
    assert (fit.rule.k, fit.rule.delta) == (fitted.k, fitted.delta)  # calibration keeps the rule
    step = 0.02  # the default delta grid's spacing
    assert fitted.k == truth.k
    assert abs(fitted.delta - truth.delta) <= step + 1e-9
    assert fitted.alpha == pytest.approx(truth.alpha, abs=0.1)
    assert fitted.beta == pytest.approx(truth.beta, abs=0.01)


def test_fitting_says_when_a_gate_has_nothing_to_fit():
    from dataclasses import dataclass
    from typing import ClassVar

    from steerbench.humans.gates.base import Gate
    from steerbench.humans.gates.base import register as register_gate

    @register_gate("fixed_half")
    @dataclass(frozen=True)
    class FixedHalf(Gate):
        rate_params: ClassVar[tuple[str, ...]] = ()  # neither shape nor rate parameters

        def condition(self, sig):
            return np.ones(len(sig["t"]), dtype=bool)

        def probability(self, sig):
            return np.full(len(sig["t"]), 0.5)

    try:
        table = simulate_gate_table(make_gate("random", {"rate": 0.05}), episodes=10, seed=0)
        lines = []
        fit = fit_all({"lift": table}, FitConfig(gates=("fixed_half", "random")), log=lambda *a, **k: lines.append(a[0]))
    finally:
        GATES.pop("fixed_half")
    assert fit["gates"]["fixed_half"]["params"] == {}
    assert [line for line in lines if "nothing was fitted" in line] == [
        "[fit] fixed_half: declares no shape_params or rate_params, so nothing was fitted: the parameters above "
        "are its code defaults, which its runs use under humans.parameters: fitted (under humans.parameters: "
        "config they use humans.gates.fixed_half)"]


def test_a_shape_parameter_without_values_to_search_is_refused_not_left_unfitted():
    from dataclasses import dataclass
    from typing import ClassVar

    from steerbench.config import ConfigError, dataclass_from_mapping
    from steerbench.humans.gates.base import Gate
    from steerbench.humans.gates.base import register as register_gate

    @register_gate("half_fitted")
    @dataclass(frozen=True)
    class HalfFitted(Gate):
        threshold: float = 0.5
        width: float = 1.0
        shape_params: ClassVar[tuple[str, ...]] = ("threshold", "width")

        @classmethod
        def default_grid(cls):
            return {"threshold": [0.25, 0.5]}  # no values for width

        def condition(self, sig):
            return np.ones(len(sig["t"]), dtype=bool)

        def probability(self, sig):
            return np.full(len(sig["t"]), 0.5)

    try:
        with pytest.raises(ConfigError, match=r"^humans\.fit\.grids\.half_fitted: gate 'half_fitted' declares "
                                              r"shape_params \['threshold', 'width'\], but neither its default_grid\(\) "
                                              r"nor humans\.fit\.grids\.half_fitted gives values for \['width'\]"):
            dataclass_from_mapping(FitConfig, {"gates": ["half_fitted"]}, "humans.fit")
        fixed = dataclass_from_mapping(FitConfig, {"gates": ["half_fitted"], "grids": {"half_fitted": {"width": [1.0]}}},
                                       "humans.fit")
        assert fixed.grid("half_fitted") == {"threshold": [0.25, 0.5], "width": [1.0]}
    finally:
        GATES.pop("half_fitted")


def test_the_generating_gate_wins_on_its_own_data():
    truth = make_gate("stagnation", {"k": 6, "delta": -0.1, "alpha": 0.6, "beta": 0.005})
    tables = {task: simulate_gate_table(truth, episodes=60, seed=i, task=task) for i, task in enumerate(["lift", "can"])}
    fit = fit_all(tables, FitConfig(onset_tolerance=2, gates=("stagnation", "random", "q_value")), log=lambda *a, **k: None)
    f1 = {name: entry["simulated"]["f1"] for name, entry in fit["gates"].items()}
    assert f1["stagnation"] > f1["random"] and f1["stagnation"] > f1["q_value"]
    assert [fold["held_out"] for fold in fit["gates"]["stagnation"]["folds"]] == ["can", "lift"]
    for fold in fit["gates"]["stagnation"]["folds"]:  # each fold is fitted on the other task alone
        (other,) = [t for t in tables if t != fold["held_out"]]
        alone = fit_gate("stagnation", Prepared.from_table(tables[other], 2), FitConfig(onset_tolerance=2))
        assert fold["params"] == pytest.approx(alone.simulated.params(), abs=1e-6)  # stored to 6 decimals
    assert fit["gates"]["stagnation"]["evaluation"] == "leave-one-task-out"


def test_calibration_of_a_choice_model_searches_the_configured_grid():
    truth = make_gate("probit", {"c": 0.9, "sigma": 0.3})
    table = simulate_gate_table(truth, episodes=40, seed=4)
    data = Prepared.from_table(table, 0)
    grid = {"c": [0.33, 0.91, 1.47]}  # none of them on the default grid, so a fit that ignored this one fails
    fit = fit_gate("probit", data, FitConfig(onset_tolerance=0, grids={"probit": grid}))
    assert fit.simulated.c == 0.91 and fit.rule.c in grid["c"]


def test_fit_config_refuses_unknown_gates_and_grids():
    with pytest.raises(ValueError, match=r"fit\.gates: unknown gate\(s\) \['oracle'\]"):
        FitConfig(gates=("oracle",))
    with pytest.raises(ValueError, match=r"fit\.gates: expected at least one gate"):
        FitConfig(gates=())
    with pytest.raises(ValueError, match=r"fit\.grids\.stagnation: 'alpha' is not a shape parameter"):
        FitConfig(grids={"stagnation": {"alpha": [0.5]}})
