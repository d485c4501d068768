"""Distilling an expert's best checkpoints into one actor (experts/distill.py), on the point mass."""

import csv
import json
import shutil

import pytest

from point_mass import PointMassEnv, point_mass_demos
from steerbench.experts.bundle import load_agent
from steerbench.data.expert_eval import EVAL_COLUMNS, read_eval_table, write_eval_table
from steerbench.errors import InputError
from steerbench.experts import distill as distill_module
from steerbench.experts.distill import DistillConfig, distill_expert, reusable_student, teacher_steps
from steerbench.experts.train import ExpertTrainer

from conftest import POINT_MASS_STEPS, quiet, tiny_config


def test_teachers_are_the_best_training_checkpoints_best_first_the_later_among_ties():
    rows = [{"step": 0, "success_rate": 0.0}, {"step": 10, "success_rate": 0.8}, {"step": 20, "success_rate": 0.5},
            {"step": 30, "success_rate": 0.8}, {"step": 95, "success_rate": 0.9, "kind": "distilled"}]
    assert teacher_steps(rows, 2) == [30, 10]
    assert teacher_steps(rows, 9) == [30, 10, 20]  # neither the 0 % checkpoint nor an earlier student teaches


def eval_row(step, success, kind="rl"):
    return {"step": step, "success_rate": success, "return": success, "episode_length": 30.0, "q_mean": 0.5,
            "q_bias": 0.1, "q_abs_error": 0.2, "wall_s": float(step), "kind": kind}


def test_without_a_successful_checkpoint_or_a_solved_seed_the_rows_stay_the_training_run_s(tmp_path, monkeypatch):
    config = tiny_config(distill=DistillConfig(teachers=2))
    never = [eval_row(0, 0.0), eval_row(10, 0.0)]
    messages = []
    assert distill_expert(tmp_path, never, None, None, None, config, log=messages.append) == never
    assert "no training checkpoint has any success" in messages[-1]

    def nothing_solved(*_args, **_kwargs):
        raise distill_module.NothingSolved("no teacher solved any of the 250 collection seeds")

    monkeypatch.setattr(distill_module, "distill", nothing_solved)
    rows = [eval_row(0, 0.0), eval_row(10, 0.4)]
    messages = []
    assert distill_expert(tmp_path, rows, lambda relative: relative, None, None, config, log=messages.append) == rows
    assert "only 1 checkpoint(s) with any success, of the 2 teachers" in messages[0]
    assert "skipped: no teacher solved" in messages[-1] and not (tmp_path / "distill.json").exists()


def test_a_student_is_reused_only_if_made_from_the_same_run_settings_and_teachers(tmp_path):
    made_from = {"after_step": 100, "settings": {"teachers": 2}, "teachers": [90, 60], "teacher_success": [0.8, 0.7]}
    row = {**eval_row(450, 0.85, "distilled"), "checkpoint": "checkpoints/step_450.msgpack"}
    record = tmp_path / "distill.json"
    record.write_text(json.dumps({**made_from, "row": row}))
    assert reusable_student(record, made_from) is None  # its checkpoint is gone
    (tmp_path / "checkpoints").mkdir()
    (tmp_path / "checkpoints/step_450.msgpack").write_bytes(b"")
    assert reusable_student(record, made_from) == {k: row[k] for k in EVAL_COLUMNS}
    for changed in ({"after_step": 150}, {"settings": {"teachers": 3}}, {"teachers": [90, 70]},
                    {"teacher_success": [0.8, 0.6]}):  # a longer run, other settings, other or re-measured teachers
        assert reusable_student(record, {**made_from, **changed}) is None
    assert reusable_student(tmp_path / "none.json", made_from) is None
    record.write_text("{not json")
    with pytest.raises(InputError, match=r"distill.json: not a distillation record .*delete it to distil again"):
        reusable_student(record, made_from)


def test_the_eval_table_marks_each_row_s_kind_and_reads_older_tables_as_training_rows(tmp_path):
    write_eval_table(tmp_path, [eval_row(0, 0.0), {k: v for k, v in eval_row(10, 0.5).items() if k != "kind"},
                                eval_row(40, 0.9, "distilled")])
    assert list(read_eval_table(tmp_path / "eval.csv")["kind"]) == ["rl", "rl", "distilled"]
    old = tmp_path / "old.csv"
    old.write_text("step,success_rate\n0,0.0\n10,0.5\n")
    assert list(read_eval_table(old)["kind"]) == ["rl", "rl"]


def test_collection_seeds_overlapping_the_evaluation_or_test_seeds_are_refused():
    with pytest.raises(ValueError, match=r"experts.distill.seed: collection episodes 100010.. overlap the evaluation"):
        tiny_config(distill=DistillConfig(teachers=1, seed=100_010))
    with pytest.raises(ValueError, match=r"experts.distill.seed: collection episodes .* overlap the test"):
        tiny_config(distill=DistillConfig(teachers=1, seed=199_990, episodes=20))
    tiny_config(distill=DistillConfig(teachers=0, seed=100_010))  # off: nothing to collect, nothing to check
    with pytest.raises(ValueError, match="experts.distill.teachers: expected a non-negative integer"):
        DistillConfig(teachers=-1)


def test_distillation_does_not_stop_a_finished_run_from_resuming(tmp_path):
    first = ExpertTrainer(PointMassEnv(), point_mass_demos(1), tiny_config(total_steps=100, eval_every=100), tmp_path,
                          log=quiet)
    first.run()
    with_distill = tiny_config(total_steps=100, eval_every=100, distill=DistillConfig(teachers=2))
    lines = []
    again = ExpertTrainer(PointMassEnv(), point_mass_demos(1), with_distill, tmp_path, log=lines.append)
    again.run()  # no settings error: the finished training resumes rather than starting afresh
    assert any(line.startswith("[resume]") for line in lines)
    assert again.eval_rows == first.eval_rows and len(first.eval_rows) == 2  # at 0 and at the end, not redone


@pytest.mark.slow
def test_the_student_joins_the_checkpoints_and_a_rerun_reuses_it(trained_point_mass, tmp_path):
    trained, rows = trained_point_mass
    out = tmp_path / "expert"
    shutil.copytree(trained, out)
    distill = DistillConfig(teachers=2, episodes=12, bc_steps=300, dagger_rounds=1, dagger_bc_steps=100)
    config = tiny_config(total_steps=POINT_MASS_STEPS, distill=distill)
    env = PointMassEnv()
    template = ExpertTrainer(env, point_mass_demos(1), config, tmp_path / "unused", log=quiet).agent
    load = lambda relative: load_agent(out / relative, template)  # noqa: E731

    extended = distill_expert(out, rows, load, template, env, config, log=quiet)

    record = json.loads((out / "distill.json").read_text())
    assert record["teachers"] == teacher_steps(rows, 2)
    solved = sum(record["solved_by_teacher"].values())
    assert solved + record["unsolved_seeds"] == 12 and solved > 0
    assert [r["round"] for r in record["dagger"]] == [1]
    assert record["after_step"] == rows[-1]["step"] and record["teacher_success"] == [
        next(r["success_rate"] for r in rows if r["step"] == step) for step in record["teachers"]]
    # its step counts every env step of training and of the distillation's episodes (12 seeds up to 30 steps
    # per teacher tried, then the student's round)
    student = extended[-1]
    assert extended[:-1] == rows
    assert student["step"] == rows[-1]["step"] + record["env_steps"] and record["env_steps"] >= 12
    assert (out / f"checkpoints/step_{student['step']}.msgpack").is_file()
    assert student["kind"] == "distilled" and record["row"]["success_rate"] == student["success_rate"]
    with open(out / "eval.csv") as handle:
        table = list(csv.DictReader(handle))
    assert [int(r["step"]) for r in table] == [r["step"] for r in extended]
    assert [r["kind"] for r in table] == ["rl"] * len(rows) + ["distilled"]

    # a rerun with the same settings reuses the student instead of distilling again
    def refuse(*_):
        raise AssertionError("distilled again")

    messages = []
    again = distill_expert(out, rows, refuse, template, env, config, log=messages.append)
    assert again[-1]["step"] == student["step"] and again[-1]["success_rate"] == student["success_rate"]
    assert any("reusing the student" in m for m in messages)
    with open(out / "eval.csv") as handle:
        assert [r["kind"] for r in csv.DictReader(handle)] == ["rl"] * len(rows) + ["distilled"]  # not twice


def test_pi_h_is_chosen_again_on_the_pooled_episodes(monkeypatch):
    from steerbench.experts import train

    rows = [{"step": 10, "success_rate": 0.58}, {"step": 20, "success_rate": 0.64},
            {"step": 30, "success_rate": 0.90}, {"step": 40, "success_rate": 0.45}]
    selection = train.select_checkpoints(rows)
    assert selection["pi_h"]["step"] == 10  # closest to 60 % on the evaluation seeds alone
    more = {"checkpoints/step_10.msgpack": 0.38, "checkpoints/step_20.msgpack": 0.60}
    asked = []
    monkeypatch.setattr(train, "evaluate", lambda agent, env, episodes, seed: asked.append((agent, episodes, seed))
                        or {"success_rate": more[agent]})
    config = tiny_config(eval_episodes=50, pi_h_select_episodes=50, pi_h_select_seed=250_000)
    chosen = train.remeasure_pi_h(selection, rows, lambda relative: relative, None, config, log=quiet)
    # only the two in the band play more, on the pi_h selection seeds; step 10 pools to 48 %, out of the band
    assert asked == [("checkpoints/step_10.msgpack", 50, 250_000), ("checkpoints/step_20.msgpack", 50, 250_000)]
    assert chosen["pi_h"]["step"] == 20 and chosen["pi_h"]["in_band"]
    assert chosen["pi_h"]["pooled_success_rate"] == pytest.approx(0.62) and chosen["pi_h"]["pooled_episodes"] == 100
    assert chosen["pi_star"] == selection["pi_star"]
    # neither stays inside over the pooled episodes: the closer to 60 % is taken, and the record says so
    more.update({"checkpoints/step_10.msgpack": 0.20, "checkpoints/step_20.msgpack": 0.90})
    outside = train.remeasure_pi_h(selection, rows, lambda relative: relative, None, config, log=quiet)
    assert outside["pi_h"]["step"] == 20 and outside["pi_h"]["pooled_success_rate"] == pytest.approx(0.77)
    assert not outside["pi_h"]["in_band"] and "none stayed inside [0.5, 0.7]" in outside["pi_h"]["note"]
    off = tiny_config(pi_h_select_episodes=0)
    assert train.remeasure_pi_h(selection, rows, lambda relative: relative, None, off, log=quiet) == selection


def test_pi_h_selection_seeds_overlapping_the_test_seeds_are_refused():
    with pytest.raises(ValueError, match=r"experts.pi_h_select_seed: pi_h's selection episodes 200050.. overlap the test"):
        tiny_config(pi_h_select_episodes=10, pi_h_select_seed=200_050)


def test_collection_seeds_overlapping_pi_h_s_or_the_clone_s_selection_seeds_are_refused():
    with pytest.raises(ValueError, match=r"experts.distill.seed: collection episodes 250005.. overlap the pi_h's "
                                         r"selection episodes 250000..250009"):
        tiny_config(pi_h_select_episodes=10, distill=DistillConfig(teachers=1, seed=250_005))
    with pytest.raises(ValueError, match=r"experts.distill.seed: collection episodes 150000.. overlap the selection"):
        tiny_config(bc_warmstart_steps=4, bc_select_every=2, distill=DistillConfig(teachers=1, seed=150_000))
    tiny_config(pi_h_select_episodes=0, distill=DistillConfig(teachers=1, seed=250_005))  # pi_h's selection off
