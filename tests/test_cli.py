"""The `steerbench` command: settings handling and its error messages."""

import json

import pytest

from steerbench.cli import main


def test_bad_settings_json_is_named(capsys, tmp_path):
    code = main(["demos", "--task", "lift", "--settings", "{not json", "--out", str(tmp_path / "x.hdf5")])
    assert code == 2
    assert "--settings: not valid JSON" in capsys.readouterr().err


def test_unknown_setting_is_named(capsys, tmp_path):
    settings = json.dumps({"env": {"task": "lift"}, "demos": {"n_episods": 2}})
    code = main(["demos", "--task", "lift", "--settings", settings, "--out", str(tmp_path / "x.hdf5")])
    assert code == 2
    err = capsys.readouterr().err
    assert "demos: unknown key(s) ['n_episods']" in err
    assert not (tmp_path / "x.hdf5").exists()


def test_task_mismatch_is_refused(capsys, tmp_path):
    settings = json.dumps({"env": {"task": "can"}, "demos": {}})
    assert main(["demos", "--task", "lift", "--settings", settings, "--out", str(tmp_path / "x.hdf5")]) == 2
    assert "env.task is 'can' but --task is 'lift'" in capsys.readouterr().err


def test_demos_from_the_config_file_by_hand(tmp_path, capsys):
    config = tmp_path / "config.yaml"
    config.write_text(
        "scale: smoke\ntasks: [lift]\n"
        "env: {action_mode: position, randomize_init: true, fixed_init_seed: 0, control_freq: 20, horizon: {lift: 60}}\n"
        "demos: {n_episodes: 1, seed: 0, max_attempts: 3, noise: {}, files: {}}\n"
        "scales: {smoke: {}, lite: {}, paper: {}}\n"
    )
    out = tmp_path / "lift.hdf5"
    assert main(["demos", "--task", "lift", "--config", str(config), "--out", str(out)]) == 0
    assert main(["check-demos", str(out), "--task", "lift", "--action-dim", "4"]) == 0
    assert "1 episodes" in capsys.readouterr().out


def test_missing_config_file_is_named(capsys, tmp_path):
    code = main(["demos", "--task", "lift", "--config", str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "x")])
    assert code == 2 and "nope.yaml: no such config file" in capsys.readouterr().err


def test_train_expert_needs_demos_or_a_shipped_expert(capsys, tmp_path):
    settings = json.dumps({"env": {"task": "lift", "horizon": 5}, "experts": {"total_steps": 10}})
    code = main(["train-expert", "--task", "lift", "--settings", settings, "--out-dir", str(tmp_path)])
    assert code == 2
    assert "--demos is required unless --install-from names a shipped expert" in capsys.readouterr().err


def test_threads_must_be_positive(capsys, tmp_path):
    settings = json.dumps({"env": {"task": "lift"}, "experts": {}})
    code = main(["train-expert", "--task", "lift", "--settings", settings, "--out-dir", str(tmp_path), "--threads", "0"])
    assert code == 2 and "--threads: expected a positive integer" in capsys.readouterr().err


def test_the_cli_reports_input_errors_and_lets_bugs_show_their_traceback(tmp_path, monkeypatch, capsys):
    from steerbench import cli

    data = tmp_path / "data.csv"
    data.write_text("not,an,intervention,table\n1,2,3,4\n")
    assert cli.main(["check-interventions", str(data)]) == 2  # bad input: a message, exit code 2
    assert f"{data}: column 'task': missing" in capsys.readouterr().err

    def bug(args):
        raise ValueError("a bug, not bad input")

    parser = cli.build_parser

    def patched():
        built = parser()
        built._subparsers._group_actions[0].choices["check-demos"].set_defaults(func=bug)
        return built

    monkeypatch.setattr(cli, "build_parser", patched)
    with pytest.raises(ValueError, match="a bug, not bad input"):  # a bug: the traceback, not a message
        cli.main(["check-demos", "x.hdf5", "--task", "lift"])


def run_arguments(tmp_path, **changes):
    args = {"--task": "lift", "--algorithm": "steer", "--human": "stagnation", "--demos": str(tmp_path / "d.hdf5"),
            "--expert-dir": str(tmp_path / "expert"), "--fitted": str(tmp_path / "fitted.json"),
            "--out-dir": str(tmp_path / "run"), "--scale": "smoke"}
    args.update(changes)
    return ["run", *[item for pair in args.items() for item in pair]]


def test_run_refuses_an_unknown_algorithm_by_name(capsys, tmp_path):
    assert main(run_arguments(tmp_path, **{"--algorithm": "dagger"})) == 2
    assert "algorithm 'dagger': expected one of" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


def test_run_refuses_a_bad_algorithm_setting_by_its_path(capsys, tmp_path):
    from steerbench.config import load_config_file, resolve_scale, run_settings_for

    settings = run_settings_for(resolve_scale(load_config_file("config.yaml"), "smoke"), "lift", "steer")
    settings["algorithm"]["decay"] = -1
    assert main(run_arguments(tmp_path, **{"--settings": json.dumps(settings)})) == 2
    assert "algorithms.steer.decay: expected epsilon in [0, 1), got -1.0" in capsys.readouterr().err


def test_ship_runs_copies_the_small_tables_of_complete_runs(capsys, tmp_path):
    done = tmp_path / "runs/lift/steer/stagnation/seed0"
    running = tmp_path / "runs/lift/hil/stagnation/seed0"
    done.mkdir(parents=True), running.mkdir(parents=True)
    for name in ("metrics.csv", "run.json", "takeovers.parquet"):
        (done / name).write_text(name)
    (running / "progress.csv").write_text("partial")
    assert main(["ship-runs", str(tmp_path / "runs"), "--to", str(tmp_path / "shipped")]) == 0
    shipped = tmp_path / "shipped/lift/steer/stagnation/seed0"
    assert sorted(p.name for p in shipped.iterdir()) == ["metrics.csv", "run.json"]
    assert not (tmp_path / "shipped/lift/hil").exists()
    assert main(["ship-runs", str(tmp_path / "empty"), "--to", str(tmp_path / "x")]) == 2


def test_jobs_share_a_gpu_without_preallocating_its_memory_unless_the_user_says_otherwise(monkeypatch):
    from steerbench.jax_cache import share_accelerator

    monkeypatch.delenv("XLA_PYTHON_CLIENT_PREALLOCATE", raising=False)
    monkeypatch.setenv("XLA_PYTHON_CLIENT_ALLOCATOR", "bfc")  # the user's own choice
    settings = share_accelerator()
    assert settings == {"XLA_PYTHON_CLIENT_PREALLOCATE": "false", "XLA_PYTHON_CLIENT_ALLOCATOR": "bfc"}


def test_run_with_a_person_needs_who_and_a_simulated_human_takes_no_participant(capsys, tmp_path):
    without_fit = run_arguments(tmp_path, **{"--human": "person"})
    del without_fit[without_fit.index("--fitted"):without_fit.index("--fitted") + 2]
    assert main(without_fit) == 2
    assert "--human person: say who supervises with --participant" in capsys.readouterr().err
    assert main(run_arguments(tmp_path, **{"--human": "person", "--participant": "P1"})) == 2
    assert "--fitted: a person's run has no fitted gate" in capsys.readouterr().err
    assert main(run_arguments(tmp_path, **{"--participant": "P1", "--device": "spacemouse"})) == 2
    assert "--participant, --device: only for --human person" in capsys.readouterr().err
    assert main(run_arguments(tmp_path, **{"--human": "persons"})) == 2
    assert "--human 'persons': expected one of" in capsys.readouterr().err
    without_fit = run_arguments(tmp_path)
    del without_fit[without_fit.index("--fitted"):without_fit.index("--fitted") + 2]
    assert main(without_fit) == 2
    assert "--fitted: the human model 'stagnation' needs the fit's fitted.json" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()
