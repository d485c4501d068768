"""The registries are the one list of algorithms, gates and figures: adding one is one module and one block."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import jsonschema
import pandas as pd
import pytest
import yaml

from steerbench.algorithms import ALGORITHMS
from steerbench.algorithms.base import register
from steerbench.algorithms.hil import HIL
from steerbench.config import ConfigError, deep_merge, resolve_scale, run_grid
from steerbench.humans.gates import GATES, fitted_gates
from steerbench.humans.gates.base import register as register_gate
from steerbench.humans.fitting import FitConfig
from steerbench.humans.gates.random import RandomGate
from steerbench.humans.models import fitted_as
from steerbench.plots.run_curves import ALGORITHM_STYLE, draw_run_curves, read_run_metrics
from steerbench.settings_check import check_every_job

ROOT = Path(__file__).resolve().parents[1]
CONFIG = yaml.safe_load((ROOT / "config.yaml").read_text())
SCHEMA = yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())


def test_the_plots_style_table_mirrors_the_algorithm_registry():
    from steerbench.plots.registry import TARGETS

    registry = {name: (entry.label, entry.colour) for name, entry in ALGORITHMS.items()}
    assert {name: registry.get(name) for name in ALGORITHM_STYLE} == ALGORITHM_STYLE  # no entry drifts or is stale
    # every algorithm a target shows has its style before any of its runs (whose run.json carries it) exists
    assert {name for target in TARGETS.values() for name in target.algorithms} <= set(ALGORITHM_STYLE)


def test_table1_fits_every_registered_gate_but_those_timed_by_another():
    paper_and_variants = ("stagnation", "q_value", "action_diff", "random", "boltzmann", "probit")
    assert [name for name in fitted_gates() if name in paper_and_variants] == list(paper_and_variants)  # Table 1 order
    assert "perfect_expert" in GATES and "perfect_expert" not in fitted_gates()
    assert fitted_as() == {"perfect_expert": "stagnation"}


@pytest.fixture
def throwaway():
    """A throwaway algorithm and gate, each registered as its own module would register it."""
    @register("throwaway", label="Throwaway", colour="#123456")
    class Throwaway(HIL):
        pass

    @register_gate("always_half")
    @dataclass(frozen=True)
    class AlwaysHalf(RandomGate):
        rate: float = 0.5

    yield
    ALGORITHMS.pop("throwaway")
    GATES.pop("always_half")


def test_a_new_algorithm_and_gate_need_one_module_and_one_config_block_each(throwaway, tmp_path):
    config = deep_merge(CONFIG, {
        "algorithms": {"throwaway": {}},
        "humans": {"gates": {"always_half": {"rate": 0.25}}},
        "scales": {"smoke": {"runs": {"grid": [
            {"tasks": ["lift"], "algorithms": ["throwaway", "steer"], "humans": ["always_half"], "seeds": [0]}]}}},
    })
    jsonschema.validate(config, SCHEMA)  # the schema knows shapes, not names
    resolved = resolve_scale(config, "smoke")
    check_every_job(resolved)  # every name and block typed against the registries
    assert "always_half" in FitConfig().gates  # fitted and in Table 1 without another edit
    assert {(r["algorithm"], r["human"]) for r in run_grid(resolved)} == {("throwaway", "always_half"),
                                                                          ("steer", "always_half")}
    # the figure's legend takes the label each run recorded from the registry
    folder = tmp_path / "runs/lift/throwaway/always_half/seed0"
    folder.mkdir(parents=True)
    pd.DataFrame({"env_step": [0, 100], "success_rate": [0.0, 0.5], "interventions": [0, 1],
                  "intervention_steps": [0, 4]}).to_csv(folder / "metrics.csv", index=False)
    (folder / "run.json").write_text('{"algorithm_style": {"label": "Throwaway", "colour": "#123456"}, '
                                     '"settings": {"runs": {"eval_episodes": 4}}}')
    fig = draw_run_curves(read_run_metrics([folder / "metrics.csv"]), ["throwaway"], "t", "c")
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["Throwaway"]
    assert fig.axes[0].get_lines()[0].get_color() == "#123456"


def test_an_algorithm_class_without_the_config_its_family_reads_is_refused_when_registered():
    from steerbench.algorithms.base import BCLearner

    class NoConfig(HIL):
        Config = None

    with pytest.raises(TypeError, match=r"algorithm 'no_config': NoConfig needs `Config = <its frozen config "
                                        r"dataclass>`, the fields of config.yaml's algorithms.no_config block"):
        register("no_config")(NoConfig)

    @dataclass(frozen=True)
    class ThinConfig:
        with_demos: bool = True

    class Thin(BCLearner):
        Config = ThinConfig

    with pytest.raises(TypeError, match=r"ThinConfig lacks field\(s\) \['updates_per_step'\], which every BCLearner"):
        register("thin")(Thin)

    class ThinAndPicky(Thin):  # a subclass's own list adds to its family's, never replaces it
        required_config = ("with_demos",)

    with pytest.raises(TypeError, match=r"ThinConfig lacks field\(s\) \['updates_per_step'\], which every BCLearner"):
        register("thin_and_picky")(ThinAndPicky)

    @dataclass(frozen=True)
    class NoRouting(ThinConfig):
        updates_per_step: int = 1

    class HILWithoutItsSwitches(HIL):
        Config = NoRouting

    with pytest.raises(TypeError, match=r"NoRouting lacks field\(s\) \['interventions_to_offline', "
                                        r"'human_transitions_to_replay'\], which every HIL reads"):
        register("hil_without_its_switches")(HILWithoutItsSwitches)
    assert not {"no_config", "thin", "thin_and_picky", "hil_without_its_switches"} & set(ALGORITHMS)


@pytest.mark.parametrize("name", ["MyAlgo", "my-algo", "2step", ""])
def test_a_name_that_config_yaml_and_the_run_paths_cannot_hold_is_refused_when_registered(name):
    with pytest.raises(ValueError, match=rf"^algorithm name {name!r}: expected lower-case letters, digits and "
                                         r"underscores, starting with a letter"):
        register(name)
    with pytest.raises(ValueError, match=rf"^gate name {name!r}: expected lower-case"):
        register_gate(name)
    assert name not in ALGORITHMS and name not in GATES


def test_an_unregistered_name_or_a_bad_block_stops_the_dag_by_name():
    for bad, message in [
        ({"algorithms": {"stear": {}}}, "algorithms.stear: not a registered algorithm"),
        ({"humans": {"gates": {"stagnashun": {}}}}, "humans.gates.stagnashun: not a registered gate"),
        ({"humans": {"gates": {"stagnation": {"alpha": 3}}}}, "humans.gates.stagnation.alpha: expected a probability"),
        ({"humans": {"gates": {"stagnation": {"k": 0}}}}, r"stagnation\.k: expected a horizon of at least 1 step"),
        ({"humans": {"gates": {"q_value": {"treshold": 0.1}}}}, r"humans\.gates\.q_value: unknown key"),
        ({"scales": {"smoke": {"runs": {"grid": [{"tasks": ["lift"], "algorithms": ["stear"], "humans": ["random"],
                                                   "seeds": [0]}]}}}}, "algorithm 'stear': expected one of"),
        ({"scales": {"smoke": {"runs": {"grid": [{"tasks": ["lift"], "algorithms": ["hil"], "humans": ["rando"],
                                                   "seeds": [0]}]}}}}, "human model 'rando': expected one of"),
    ]:
        config = deep_merge(CONFIG, bad)
        jsonschema.validate(config, SCHEMA)
        with pytest.raises(ConfigError, match=message):
            check_every_job(resolve_scale(config, "smoke"))


def test_every_runs_target_names_its_runs_and_its_options_are_known():
    from steerbench.plots.registry import TARGETS

    known = {"value", "ylabel", "note", "x", "xlabel", "threshold_share", "rows"}
    for name, target in TARGETS.items():
        assert set(target.options) <= known, name
        if target.reads != "signals":
            assert target.algorithms and (target.human or target.humans), name
            assert all(isinstance(h, str) for h in target.humans), name


def test_the_schema_lists_exactly_the_bc_losses_the_learner_implements():
    from steerbench.agents.bc import LOSSES

    schema_losses = SCHEMA["$defs"]["runs"]["properties"]["bc"]["properties"]["loss"]["enum"]
    assert schema_losses == list(LOSSES)
