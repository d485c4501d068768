"""Every job's settings are typed before any job starts: a bad value stops the DAG, not a job halfway."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from steerbench.config import ConfigError, deep_merge, resolve_scale
from steerbench.settings_check import check_every_job, run_job

ROOT = Path(__file__).resolve().parents[1]
CONFIG = yaml.safe_load((ROOT / "config.yaml").read_text())


@pytest.mark.parametrize("scale", sorted(CONFIG["scales"]))
def test_the_shipped_config_passes_at_every_scale(scale):
    check_every_job(resolve_scale(CONFIG, scale))


def test_a_bad_value_deep_in_an_algorithm_block_is_named_before_any_job():
    bad = deep_merge(CONFIG, {"algorithms": {"steer": {"decay": 2.0}}})
    with pytest.raises(ConfigError, match=r"algorithms\.steer\.decay: expected epsilon in \[0, 1\), "
                                          r"got 2\.0  \[algorithms, run lift/steer"):
        check_every_job(resolve_scale(bad, "lite"), "config (scale lite)")


def test_a_per_task_setting_without_an_entry_for_a_grid_task_is_named_not_read_as_none():
    from steerbench.config import algorithm_block_for_task

    bad = deep_merge(CONFIG, {"algorithms": {"sirius": {"memory_size": {"lift": 5000, "can": 8000}}}})
    resolved = resolve_scale(bad, "lite")
    assert algorithm_block_for_task(resolved, "sirius", "can")["memory_size"] == 8000
    with pytest.raises(ConfigError, match=r"algorithms\.sirius\.memory_size: given per task, as \['can', 'lift'\], "
                                          r"but has no entry for task 'square'") as raised:
        check_every_job(resolved, "config (scale lite)")
    assert "[algorithms, run square/sirius]" in str(raised.value)
    resolved["runs"]["total_steps"] = {"lift": 20000, "can": 30000}
    with pytest.raises(ConfigError, match=r"runs\.total_steps: given per task, .* no entry for task 'square'"):
        check_every_job(resolved, "config (scale lite)")


def test_every_bad_setting_is_listed_at_once():
    bad = deep_merge(CONFIG, {"algorithms": {"steer": {"decay": 2.0}}, "runs": {"rate_window": 0},
                              "humans": {"fit": {"segment_quantile": "most"}}})
    with pytest.raises(ConfigError) as raised:
        check_every_job(resolve_scale(bad, "smoke"), "config (scale smoke)")
    message = str(raised.value)
    assert message.startswith("config (scale smoke): ") and "so no job was started" in message
    assert "algorithms.steer.decay: expected epsilon in [0, 1), got 2.0  [algorithms, run lift/steer]" in message
    assert "runs.rate_window: expected a positive integer, got 0  [run lift/steer, run lift/steer_no_decay, " in message
    assert "humans.fit.segment_quantile" in message


def test_a_run_with_an_unknown_human_model_is_refused_by_name():
    from steerbench.config import run_settings_for

    settings = run_settings_for(resolve_scale(CONFIG, "smoke"), "lift", "hil")
    assert run_job(settings, "lift", "hil", "stagnation").algorithm is not None
    with pytest.raises(ConfigError, match="human model 'stagnashun'"):
        run_job(settings, "lift", "hil", "stagnashun")
    with pytest.raises(ConfigError, match="env.task is 'lift' but --task is 'can'"):
        run_job(settings, "can", "hil")
    assert run_job(settings, "lift", "hil", "person").algorithm is not None  # a real person, live


def test_a_grid_asking_for_a_real_persons_runs_is_refused_before_any_job():
    grid = [{"tasks": ["lift"], "algorithms": ["steer"], "humans": ["stagnation", "person"], "seeds": [0]}]
    resolved = resolve_scale(CONFIG, "lite")
    resolved["runs"]["grid"] = grid
    with pytest.raises(ConfigError, match=r"human model 'person': a real person supervises a run live .*cannot be "
                                          r"a run of the grid"):
        check_every_job(resolved, "config (scale lite)")


def test_a_grid_run_whose_gate_the_fit_leaves_out_is_refused_before_any_job():
    resolved = resolve_scale(CONFIG, "lite")
    resolved["humans"]["fit"]["gates"] = ["q_value"]
    resolved["runs"]["grid"] = [{"tasks": ["lift"], "algorithms": ["steer"], "humans": ["boltzmann", "perfect_expert"],
                                 "seeds": [0]}]
    with pytest.raises(ConfigError) as raised:
        check_every_job(resolved, "config (scale lite)")
    message = str(raised.value)
    assert ("humans.fit.gates: the grid's runs with human model 'boltzmann' take their parameters from its fit, "
            "which this list leaves out (['q_value']); add 'boltzmann' to it") in message
    assert "human model 'perfect_expert' take their parameters from the fit of gate 'stagnation'" in message
    resolved["humans"]["parameters"] = "config"  # the gates' parameters from humans.gates: nothing to fit
    check_every_job(resolved)
    resolved["humans"]["parameters"], resolved["humans"]["fit"]["gates"] = "fitted", None  # null: every gate
    check_every_job(resolved)
