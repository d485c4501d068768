"""Shipped experts: packing a trained one compactly, installing it, refusing a mismatch or a broken one."""

import json
import os

import pytest

from conftest import POINT_MASS_STEPS, quiet, tiny_config
from steerbench.config import to_jsonable
from point_mass import PointMassEnv
from steerbench.experts.bundle import load_agent
from steerbench.data.expert_eval import is_trained, read_eval_table
from steerbench.experts.shipped import (
    ShippedExpertError,
    binomial_tolerance,
    eval_rows_with_kinds,
    install_expert,
    pick_stages,
    ship_expert,
)
from steerbench.experts.train import ExpertConfig, ExpertTrainer, measure_selection, select_checkpoints, write_selection


def test_stages_span_the_success_range_and_keep_the_selected_ones():
    rates = [0.0, 0.0, 0.0, 0.1, 0.35, 0.6, 0.8, 1.0, 1.0]
    rows = [{"step": 1000 * i, "success_rate": r} for i, r in enumerate(rates)]
    stages = pick_stages(rows, keep=[5000, 8000], count=6)
    assert len(stages) == 6 and {5000, 8000} <= set(stages)
    chosen = sorted(rates[s // 1000] for s in stages)
    assert chosen[0] == 0.0 and chosen[-1] == 1.0 and len(set(chosen)) >= 5  # levels of skill, not all 0 %


def test_a_long_plateau_takes_one_stage_and_every_level_of_skill_gets_one():
    # Square's lite curve: the clone's 38 % for five checkpoints, then 62-96 %; pi_h 12652, pi* 35202
    curve = {0: 0.38, 2631: 0.38, 5009: 0.38, 7588: 0.38, 10252: 0.38, 12652: 0.62, 15377: 0.66, 17799: 0.08,
             20050: 0.8, 25136: 0.74, 30104: 0.88, 35202: 0.96, 40315: 0.9, 45199: 0.72, 50261: 0.84}
    rows = [{"step": step, "success_rate": rate} for step, rate in curve.items()]
    stages = pick_stages(rows, keep=[12652, 35202], count=6)
    assert len(stages) == 6 and {12652, 35202} <= set(stages)
    assert sum(curve[s] == 0.38 for s in stages) == 1  # one checkpoint of the plateau, not two
    assert 0.08 in {curve[s] for s in stages} and 0.8 in {curve[s] for s in stages}  # both ends of the range
    flat = [{"step": step, "success_rate": 0.5} for step in range(4)]  # a single level: still count stages
    assert pick_stages(flat, keep=[3], count=3) == [0, 1, 3]


def test_a_student_distilled_before_the_kind_column_is_marked_from_distill_json(tmp_path):
    # Square's R14 (written at 2d90661): the student is an unmarked eval.csv row, named by distill.json
    (tmp_path / "eval.csv").write_text("step,success_rate\n0,0.38\n35202,0.96\n244346,0.66\n")
    (tmp_path / "distill.json").write_text(json.dumps({"row": {"step": 244346, "success_rate": 0.66}}))
    rows = eval_rows_with_kinds(tmp_path)
    assert [is_trained(row) for row in rows] == [True, True, False]
    assert rows[2]["kind"] == "distilled" and rows[2]["success_rate"] == "0.66"
    (tmp_path / "distill.json").unlink()  # no record: every row of such a table is a training row
    assert all(is_trained(row) for row in eval_rows_with_kinds(tmp_path))


def test_binomial_tolerance_shrinks_with_episodes_and_allows_a_failure_at_100_percent():
    assert binomial_tolerance(0.6, 400) < binomial_tolerance(0.6, 100)
    assert binomial_tolerance(1.0, 100) >= 0.02
    assert binomial_tolerance(0.5, 100) == pytest.approx(3 * (2 * 0.25 / 100) ** 0.5)


@pytest.fixture
def shipped(trained_point_mass, tmp_path):
    """The trained point mass, selected, measured on test seeds and shipped as the rule would."""
    out, rows = trained_point_mass
    config = tiny_config(total_steps=POINT_MASS_STEPS, test_episodes=40)
    template = ExpertTrainer(PointMassEnv(), _demos(), config, tmp_path / "template", log=quiet).agent
    load = lambda relative: load_agent(out / relative, template)  # noqa: E731
    selection = measure_selection(select_checkpoints(rows), load, PointMassEnv(), config, log=quiet)
    run = {"env": {"task": "point_mass"}, "experts": to_jsonable(config)}
    trained = tmp_path / "trained"
    trained.mkdir()
    for name in ("eval.csv",):
        (trained / name).write_bytes((out / name).read_bytes())
    write_selection(trained, {**selection, "run": run})
    return ship_expert(trained, tmp_path / "shipped", load, count=4), tmp_path, config, template, run


def _demos():
    from point_mass import point_mass_demos

    return point_mass_demos(1)


def test_shipping_keeps_full_selected_checkpoints_and_actor_only_stages(shipped):
    selection, root, *_ = shipped
    folder = root / "shipped"
    stages = selection["stages"]
    assert len(stages) == 4
    assert sorted(p.name for p in (folder / "checkpoints").iterdir()) == sorted(
        f"step_{s['step']}.msgpack" for s in stages)
    full = {selection["pi_star"]["step"], selection["pi_h"]["step"]}
    sizes = {s["step"]: os.path.getsize(folder / s["checkpoint"]) for s in stages}
    for stage in stages:
        assert stage["has_critic"] == (stage["step"] in full)
    if len(full) < len(stages):  # an actor-only stage is smaller than a stage with its critics
        assert max(sizes[s] for s in sizes if s not in full) < min(sizes[s] for s in full)
    assert json.loads((folder / "selected.json").read_text())["stages"] == stages
    assert set(read_eval_table(folder / "eval.csv")["kind"]) == {"rl"}  # written with the column


def test_install_copies_and_re_verifies_pi_star(shipped):
    selection, root, config, template, run = shipped
    lines = []
    installed = install_expert(root / "shipped", root / "installed", run, PointMassEnv(), config, template,
                               log=lines.append)
    assert installed["install"]["pi_star_test_success_rate"] == selection["pi_star"]["test_success_rate"]
    assert "re-measured" in lines[0]
    for stage in selection["stages"]:  # the shipped checkpoints themselves, byte for byte
        shipped_bytes = (root / "shipped" / stage["checkpoint"]).read_bytes()
        assert (root / "installed" / stage["checkpoint"]).read_bytes() == shipped_bytes
    assert (root / "installed" / "eval.csv").read_text() == (root / "shipped" / "eval.csv").read_text()


def test_install_refuses_other_settings_naming_them(shipped):
    _, root, config, template, run = shipped
    other = {**run, "experts": {**run["experts"], "seed": 7}}
    with pytest.raises(ShippedExpertError, match=r"other settings .*differing: experts.seed.*retrain_experts=True"):
        install_expert(root / "shipped", root / "installed", other, PointMassEnv(), config, template, log=quiet)
    assert not (root / "installed").exists()  # nothing half-installed


def test_install_fails_when_pi_star_no_longer_performs_as_recorded(shipped):
    selection, root, config, template, run = shipped
    record = json.loads((root / "shipped" / "selected.json").read_text())
    record["pi_star"]["test_success_rate"] = 0.0 if selection["pi_star"]["test_success_rate"] > 0.5 else 1.0
    (root / "shipped" / "selected.json").write_text(json.dumps(record))
    with pytest.raises(ShippedExpertError, match="more than the binomial tolerance"):
        install_expert(root / "shipped", root / "installed", run, PointMassEnv(), config, template, log=quiet)


def test_install_without_a_shipped_expert_says_how_to_train(tmp_path):
    with pytest.raises(ShippedExpertError, match="no shipped expert here; train one with retrain_experts=True"):
        install_expert(tmp_path / "none", tmp_path / "out", {}, PointMassEnv(), tiny_config(), None, log=quiet)


def test_a_record_without_a_newer_field_matches_that_fields_default():
    from steerbench.config import to_jsonable
    from steerbench.envs.tasks import EnvConfig, Placement
    from steerbench.experts.shipped import comparable_settings

    now = {"env": to_jsonable(EnvConfig(task="square")), "experts": to_jsonable(ExpertConfig())}
    old = json.loads(json.dumps(now))
    del old["env"]["placement"], old["experts"]["sac"]["actor_hidden_dims"]  # recorded before they existed
    assert comparable_settings(old) == comparable_settings(now)
    moved = {**now, "env": to_jsonable(EnvConfig(task="square", placement=Placement(yaw_range=(-0.5, 0.5))))}
    assert comparable_settings(old) != comparable_settings(moved)


def test_a_task_loader_takes_the_expert_rules_env_and_network_from_the_config():
    from pathlib import Path

    from steerbench.experts.bundle import CheckpointLoader

    config = Path(__file__).resolve().parents[1] / "config.yaml"
    square = CheckpointLoader.for_task(config, "lite", "square")
    assert str(square.expert_dir) == "results/lite/experts/square"
    assert square.env.task == "square" and square.env.action_mode == "osc_pose"  # lite's Square: 7-D
    assert square.experts.sac.bc_weight == 5.0  # Square's own block over the lite experts' defaults
    lift = CheckpointLoader.for_task(config, "lite", "lift", expert_dir="elsewhere")
    assert str(lift.expert_dir) == "elsewhere" and lift.env.action_mode == "position"
    assert lift.template.actor.params is not None  # an agent of that shape can be built to load into


def test_a_probe_scripts_arguments_name_the_loader():
    import argparse
    from pathlib import Path

    from steerbench.experts.bundle import CheckpointLoader

    parser = argparse.ArgumentParser()
    CheckpointLoader.add_arguments(parser)
    config = str(Path(__file__).resolve().parents[1] / "config.yaml")
    args = parser.parse_args(["--task", "can", "--config", config])
    loader = CheckpointLoader.from_arguments(args)
    assert (str(loader.expert_dir), loader.env.task, loader.env.action_mode) == ("results/lite/experts/can", "can",
                                                                                 "position")
    with pytest.raises(SystemExit):  # --task is required
        parser.parse_args([])
