"""The intervention dataset: schema errors, Parquet/CSV round trips, the HITL HDF5 importer, the CLI.

Fast: small files in tmp_path, no environment, no networks.
"""

import json
import re

import h5py
import numpy as np
import pandas as pd
import pytest

from steerbench.cli import main
from steerbench.data.hitl_import import import_hitl_hdf5, load_interventions_source
from steerbench.data.interventions import (
    COLUMNS,
    InterventionDataError,
    VECTOR_COLUMNS,
    read_interventions,
    takeover_segments,
    validate_interventions,
    write_interventions,
)
from steerbench.envs.tasks import OBS_KEYS

LIFT_DIMS = {"robot0_eef_pos": 3, "robot0_eef_quat": 4, "robot0_gripper_qpos": 2, "object": 10}
LIFT_OBS_DIM = sum(LIFT_DIMS.values())


# -- tables --------------------------------------------------------------------


def make_table(episodes=((4, (1, 2)), (3, ()))) -> pd.DataFrame:
    """A valid table: one (steps, intervening steps) pair per episode of task lift, participant P1."""
    rows = []
    for episode, (steps, intervening) in enumerate(episodes):
        for t in range(steps):
            value = float(10 * episode + t)
            rows.append({
                "task": "lift",
                "participant": "P1",
                "episode": episode,
                "t": t,
                "observation": [value, value + 0.5, -value],
                "policy_action": [float("nan")] * 2 if t in intervening else [0.25, -value],
                "executed_action": [0.5, value],
                "intervening": t in intervening,
                "learner_step": 100 * episode,
                "episode_success": episode == 0,
                "source": "collected",
            })
    return pd.DataFrame(rows, columns=list(COLUMNS))


def write_csv(df: pd.DataFrame, path) -> None:
    """CSV as the schema reads it: vector columns as JSON arrays (NaN written as NaN)."""
    out = df.copy()
    for column in VECTOR_COLUMNS:
        if column in out.columns:
            out[column] = out[column].map(lambda v: v if isinstance(v, str) else json.dumps([float(x) for x in v]))
    out.to_csv(path, index=False)


def assert_same_table(actual: pd.DataFrame, expected: pd.DataFrame) -> None:
    assert list(actual.columns) == list(COLUMNS)
    assert len(actual) == len(expected)
    scalars = [c for c in COLUMNS if c not in VECTOR_COLUMNS]
    pd.testing.assert_frame_equal(actual[scalars].reset_index(drop=True), expected[scalars].reset_index(drop=True))
    for column in VECTOR_COLUMNS:
        for got, want in zip(actual[column], expected[column]):
            assert isinstance(got, np.ndarray) and got.dtype == np.float32
            np.testing.assert_array_equal(got, np.asarray(want, dtype=np.float32))  # NaN == NaN here


def set_cell(df, row, column, value):
    df[column] = df[column].astype(object)
    df.at[row, column] = value
    return df


# Each case: (name, how to break the table, column named in the error (None: none), message fragment).
SCHEMA_ERRORS = [
    ("missing column", lambda df: df.drop(columns=["learner_step"]), "learner_step", "missing"),
    ("extra column", lambda df: df.assign(notes="x"), "notes", "not in the schema"),
    ("empty table", lambda df: df.iloc[:0], None, "no rows"),
    ("empty participant", lambda df: set_cell(df, 2, "participant", ""), "participant",
     "expected a non-empty string, row 2 has nan"),  # CSV reads an empty cell as NaN
    ("non-integer episode", lambda df: set_cell(df, 1, "episode", "x"), "episode", "expected integers, found dtype "),
    ("non-integer t", lambda df: set_cell(df, 1, "t", "one"), "t", "expected integers, found dtype "),
    ("non-integer learner_step", lambda df: set_cell(df, 0, "learner_step", "soon"), "learner_step",
     "expected integers, found dtype "),
    ("missing learner_step", lambda df: set_cell(df, 0, "learner_step", None), "learner_step",
     "expected integers, found dtype float64 (or missing values)"),
    ("fractional episode", lambda df: set_cell(df, 0, "episode", 0.5), "episode", "expected integers, found fractional values"),
    ("fractional t", lambda df: set_cell(df, 3, "t", 2.5), "t", "expected integers, found fractional values"),
    ("bad bool, not 0/1", lambda df: df.assign(intervening=df["intervening"].astype(int)).pipe(
        set_cell, 5, "intervening", 2), "intervening", "expected true/false (or 0/1), found 2"),
    ("bad bool, a word", lambda df: df.assign(episode_success=df["episode_success"].astype(int)).pipe(
        set_cell, 6, "episode_success", "maybe"), "episode_success", "expected true/false (or 0/1), found 'maybe'"),
    ("unknown source", lambda df: df.assign(source="crowd"), "source", "found 'crowd'"),
    ("vector not a list (text)", lambda df: set_cell(df, 2, "observation", "abc"), "observation",
     "row 2: expected a list of numbers, found 'abc'"),
    ("vector not a list (number)", lambda df: set_cell(df, 3, "executed_action", "5"), "executed_action",
     "row 3: expected a non-empty flat list of numbers, found shape ()"),
    ("empty vector", lambda df: set_cell(df, 1, "policy_action", "[]"), "policy_action",
     "row 1: expected a non-empty flat list of numbers, found shape (0,)"),
    ("widths differ within a task", lambda df: set_cell(df, 4, "observation", [1.0, 2.0]), "observation",
     "every row of task 'lift' must have the same length; found [2, 3]"),
    ("t with a gap", lambda df: set_cell(df, 2, "t", 3).pipe(set_cell, 3, "t", 4), "t",
     "episode ('lift', 'P1', 0) must count 0, 1, 2, ... without gaps or repeats; step 3 where 2 was expected"),
    ("t with a repeat", lambda df: set_cell(df, 2, "t", 1), "t",
     "episode ('lift', 'P1', 0) must count 0, 1, 2, ... without gaps or repeats; step 1 where 2 was expected"),
    ("negative t", lambda df: df.assign(t=df["t"] - 1), "t", "expected values >= 0"),
    ("negative episode", lambda df: df.assign(episode=df["episode"] - 1), "episode", "expected values >= 0"),
    ("learner_step below -1", lambda df: set_cell(df, 0, "learner_step", -2), "learner_step",
     "expected a step >= 0, or -1 for unknown"),
    ("episode_success varies", lambda df: set_cell(df, 1, "episode_success", False), "episode_success",
     "must be constant within an episode; episode ('lift', 'P1', 0) varies"),
    ("source varies", lambda df: set_cell(df, 5, "source", "released"), "source",
     "must be constant within an episode; episode ('lift', 'P1', 1) varies"),
    ("learner_step varies", lambda df: set_cell(df, 5, "learner_step", 7), "learner_step",
     "must be constant within an episode; episode ('lift', 'P1', 1) varies"),
    ("NaN executed_action", lambda df: set_cell(df, 3, "executed_action", [0.5, float("nan")]), "executed_action",
     "NaN in row 3 (only policy_action may be unknown)"),
    ("NaN observation", lambda df: set_cell(df, 6, "observation", [float("nan"), 0.0, 0.0]), "observation",
     "NaN in row 6"),
]


@pytest.mark.parametrize("mutation, column, fragment", [c[1:] for c in SCHEMA_ERRORS], ids=[c[0] for c in SCHEMA_ERRORS])
def test_schema_errors_name_the_file_and_the_column(tmp_path, mutation, column, fragment):
    path = tmp_path / "bad.csv"
    write_csv(mutation(make_table()), path)
    with pytest.raises(InterventionDataError) as caught:
        read_interventions(path)
    prefix = f"{path}: column {column!r}: " if column else f"{path}: "
    assert str(caught.value).startswith(prefix)
    assert fragment in str(caught.value)


def test_schema_errors_name_the_caller_s_where_for_an_in_memory_table():
    df = make_table()
    df["episode"] = df["episode"].astype(float)
    df.loc[0, "episode"] = 0.5
    with pytest.raises(InterventionDataError, match=r"^live session 3: column 'episode': expected integers, found fractional"):
        validate_interventions(df, "live session 3")


def test_a_non_string_task_in_parquet_is_refused(tmp_path):
    path = tmp_path / "bad.parquet"
    make_table().assign(task=5).to_parquet(path)
    with pytest.raises(InterventionDataError, match=re.escape(f"{path}: column 'task': expected a non-empty string, row 0 has 5")):
        read_interventions(path)


def test_numeric_participant_ids_in_csv_are_read_as_names(tmp_path):
    path = tmp_path / "ids.csv"
    write_csv(make_table().assign(participant="7"), path)
    assert set(read_interventions(path)["participant"]) == {"7"}


def test_a_bad_cell_among_true_false_words_is_the_one_named(tmp_path):
    path = tmp_path / "bad.csv"
    write_csv(set_cell(make_table().assign(intervening=False), 3, "intervening", "maybe"), path)
    with pytest.raises(InterventionDataError, match=re.escape("column 'intervening': expected true/false (or 0/1), found 'maybe'")):
        read_interventions(path)


def test_a_vector_column_of_floats_in_parquet_is_refused(tmp_path):
    path = tmp_path / "bad.parquet"
    make_table().assign(observation=1.5).to_parquet(path)
    with pytest.raises(InterventionDataError, match=re.escape(f"{path}: column 'observation': row 0: expected a non-empty flat list")):
        read_interventions(path)


def test_a_file_that_is_not_parquet_is_named(tmp_path):
    path = tmp_path / "broken.parquet"
    path.write_text("not parquet")
    with pytest.raises(InterventionDataError, match=re.escape(f"{path}: not readable as parquet")):
        read_interventions(path)


# -- round trips ---------------------------------------------------------------------


def test_parquet_round_trip_keeps_every_value(tmp_path):
    table = make_table()
    path = tmp_path / "sub" / "panel.parquet"
    written = write_interventions(table, path)
    assert not path.with_name(path.name + ".tmp").exists()
    back = read_interventions(path)
    assert_same_table(back, written)
    assert_same_table(back, table)
    assert back["intervening"].dtype == bool and back["episode"].dtype == np.int64
    assert np.isnan(back.loc[1, "policy_action"]).all() and not np.isnan(back.loc[0, "policy_action"]).any()


def test_csv_with_json_list_columns_reads_as_the_same_table(tmp_path):
    table = make_table()
    path = tmp_path / "released.csv"
    write_csv(table, path)
    assert '"[0.5, 1.0]"' in path.read_text()  # the list columns really are JSON text
    assert_same_table(read_interventions(path), table)


def test_rows_are_put_in_canonical_order(tmp_path):
    shuffled = make_table().sample(frac=1.0, random_state=0)
    assert_same_table(validate_interventions(shuffled, "shuffled"), make_table())


# -- the human-in-the-loop HDF5 importer -----------------------------------------------------


def demo_arrays(labels, seed=0, success=True, obs_dims=LIFT_DIMS, steps=None):
    """One demo's arrays, ``len(labels)`` (or ``steps``) long; labels None: no label array (a pure demo).

    Observation values encode (seed, t, key, column), so a misplaced value shows.
    """
    steps = len(labels) if labels is not None else steps
    obs = {}
    for k, (key, width) in enumerate(obs_dims.items()):
        obs[key] = (1000 * seed + 10 * np.arange(steps)[:, None] + k + 0.01 * np.arange(width)[None, :])
    actions = np.random.default_rng(seed).uniform(-1, 1, size=(steps, 7))
    rewards = np.zeros(steps)
    rewards[-1] = 1.0 if success else 0.0
    return {"obs": obs, "actions": actions, "rewards": rewards, "labels": None if labels is None else np.asarray(labels)}


def write_hitl(path, demos: dict, label_key="action_modes"):
    """A Sirius-style file: ``demos`` maps a group name to demo_arrays(...) (plus optional overrides)."""
    with h5py.File(path, "w") as f:
        data = f.create_group("data")
        for name, arrays in demos.items():
            group = data.create_group(name)
            for key, values in arrays["obs"].items():
                group.create_dataset(f"obs/{key}", data=values)
                group.create_dataset(f"next_obs/{key}", data=values)
            group.create_dataset("actions", data=arrays["actions"])
            for key in ("rewards", "dones"):
                if arrays.get(key) is not None:
                    group.create_dataset(key, data=arrays[key])
            if arrays.get("labels") is not None:
                group.create_dataset(arrays.get("label_key", label_key), data=arrays["labels"])
            for attr, value in arrays.get("attrs", {}).items():
                group.attrs[attr] = value
    return path


ROBOT_THEN_TWO_TAKEOVERS = [0, 0, 1, 1, 0, 0, 1, 1, 1, 0]


@pytest.fixture
def sirius_file(tmp_path):
    """demo_0: two takeovers; demo_1: robot only; demo_2: pure demonstration (no labels); demo_10: -10 steps."""
    demos = {
        "demo_10": demo_arrays([0, -10, -10, 1, 1, 0], seed=10),
        "demo_2": demo_arrays(None, seed=2, steps=5),
        "demo_0": demo_arrays(ROBOT_THEN_TWO_TAKEOVERS, seed=0),
        "demo_1": demo_arrays([0, 0, 0, 0], seed=1, success=False),
    }
    return write_hitl(tmp_path / "sirius.hdf5", demos), demos


def test_sirius_file_becomes_the_intervention_table(sirius_file):
    path, demos = sirius_file
    table = import_hitl_hdf5(path, "lift", participant="S1")
    assert table.attrs["skipped_demos"] == ["demo_2"]
    assert list(table.columns) == list(COLUMNS)
    # Imported demos in numeric order (demo_10 after demo_2), numbered 0, 1, 2 without the skipped one.
    order = ["demo_0", "demo_1", "demo_10"]
    assert table.groupby("episode").size().tolist() == [len(demos[n]["actions"]) for n in order]
    assert (table["task"] == "lift").all() and (table["participant"] == "S1").all()
    assert (table["source"] == "imported hdf5").all() and (table["learner_step"] == -1).all()
    assert table.groupby("episode")["episode_success"].first().tolist() == [True, False, True]
    for episode, name in enumerate(order):
        rows = table[table["episode"] == episode]
        assert rows["t"].tolist() == list(range(len(rows)))
        arrays = demos[name]
        expected_obs = np.concatenate([arrays["obs"][k] for k in OBS_KEYS], axis=1).astype(np.float32)
        np.testing.assert_array_equal(np.stack(rows["observation"]), expected_obs)
        np.testing.assert_array_equal(np.stack(rows["executed_action"]), arrays["actions"].astype(np.float32))
        intervening = rows["intervening"].to_numpy()
        assert intervening.tolist() == (arrays["labels"] == 1).tolist()
        proposed = np.stack(rows["policy_action"])
        assert np.isnan(proposed[intervening]).all()
        np.testing.assert_array_equal(proposed[~intervening], arrays["actions"][~intervening].astype(np.float32))
    segments = takeover_segments(table)
    assert segments[["episode", "onset", "length"]].values.tolist() == [[0, 2, 2], [0, 6, 3], [2, 3, 2]]


def test_pre_intervention_steps_are_robot_steps(sirius_file):
    table = import_hitl_hdf5(sirius_file[0], "lift")
    rows = table[table["episode"] == 2]
    assert rows["intervening"].tolist() == [False, False, False, True, True, False]
    assert not np.isnan(np.stack(rows["policy_action"].iloc[:3])).any()
    assert (table["participant"] == "imported").all()


LABEL_VARIANTS = {
    "int8": np.array(ROBOT_THEN_TWO_TAKEOVERS, dtype=np.int8),
    "int64": np.array(ROBOT_THEN_TWO_TAKEOVERS, dtype=np.int64),
    "float": np.array(ROBOT_THEN_TWO_TAKEOVERS, dtype=np.float32),
    "column (T, 1)": np.array(ROBOT_THEN_TWO_TAKEOVERS, dtype=np.float64)[:, None],
    "-10 as float": np.where(np.array(ROBOT_THEN_TWO_TAKEOVERS) == 0, -10.0, 1.0),
}


@pytest.mark.parametrize("label_key", ["action_modes", "intv_labels"])
@pytest.mark.parametrize("variant", list(LABEL_VARIANTS))
def test_label_variants_give_the_same_takeovers(tmp_path, variant, label_key):
    arrays = {**demo_arrays(None, steps=len(ROBOT_THEN_TWO_TAKEOVERS)), "labels": LABEL_VARIANTS[variant]}
    path = write_hitl(tmp_path / "variant.h5", {"demo_0": arrays}, label_key=label_key)
    with h5py.File(path) as f:
        assert f[f"data/demo_0/{label_key}"].dtype == LABEL_VARIANTS[variant].dtype
    table = import_hitl_hdf5(path, "lift")
    assert table["intervening"].tolist() == [m == 1 for m in ROBOT_THEN_TWO_TAKEOVERS]
    assert takeover_segments(table)[["onset", "length"]].values.tolist() == [[2, 2], [6, 3]]
    assert table.attrs["skipped_demos"] == []


def test_action_modes_is_read_before_intv_labels(tmp_path):
    arrays = demo_arrays([0, 1, 1])
    path = write_hitl(tmp_path / "both.hdf5", {"demo_0": arrays})
    with h5py.File(path, "a") as f:
        f["data/demo_0/intv_labels"] = np.array([0, 0, 0])
    assert import_hitl_hdf5(path, "lift")["intervening"].tolist() == [False, True, True]


@pytest.mark.parametrize("signal, expected", [
    ({"rewards": np.zeros(3), "dones": np.array([0, 0, 1])}, False),  # rewards decide when present
    ({"rewards": None, "dones": np.array([0, 0, 1])}, True),
    ({"rewards": None, "dones": np.zeros(3, dtype=bool)}, False),
    ({"rewards": None, "attrs": {"success": True}}, True),
    ({"rewards": None, "attrs": {"success": 0}}, False),
])
def test_episode_success_from_rewards_then_dones_then_the_attribute(tmp_path, signal, expected):
    arrays = {**demo_arrays([0, 1, 0]), **signal}
    path = write_hitl(tmp_path / "success.hdf5", {"demo_0": arrays})
    assert import_hitl_hdf5(path, "lift")["episode_success"].tolist() == [expected] * 3


def test_an_unknown_task_name_is_kept_and_widths_are_not_checked(tmp_path):
    arrays = demo_arrays([0, 1], obs_dims={**LIFT_DIMS, "object": 5})
    table = import_hitl_hdf5(write_hitl(tmp_path / "mine.hdf5", {"demo_0": arrays}), "my_task")
    assert (table["task"] == "my_task").all() and table.loc[0, "observation"].size == LIFT_OBS_DIM - 5


def refusal(tmp_path, demos, fragment, task="lift"):
    path = write_hitl(tmp_path / "refused.hdf5", demos)
    with pytest.raises(InterventionDataError) as caught:
        import_hitl_hdf5(path, task)
    assert str(caught.value).startswith(f"{path}: data/demo_1")
    assert fragment in str(caught.value)


GOOD = demo_arrays([0, 1, 0])


def test_refuses_a_demo_mixing_demonstration_and_supervised_steps(tmp_path):
    refusal(tmp_path, {"demo_0": GOOD, "demo_1": demo_arrays([-1, -1, 0, 1, 0])},
            "/action_modes: mixes demonstration steps (-1, 2 of 5) with robot/intervention steps (0/1)")


@pytest.mark.parametrize("labels, fragment", [
    ([0, 2, 1], "/action_modes: value 2 at step 1; expected -1 (demonstration), 0 (robot), 1 (intervention) or -10"),
    ([0.0, 0.5, 1.0], "/action_modes: value 0.5 at step 1"),
    ([0.0, 1.0, np.nan], "/action_modes: non-finite value nan at step 2"),
    ([0, 1], "/action_modes: expected shape (3,) or (3, 1) to match 'actions', got (2,)"),
    ([[0, 1, 0]], "/action_modes: expected shape (3,) or (3, 1) to match 'actions', got (1, 3)"),
])
def test_refuses_bad_labels(tmp_path, labels, fragment):
    refusal(tmp_path, {"demo_0": GOOD, "demo_1": {**demo_arrays([0, 1, 0]), "labels": np.asarray(labels)}}, fragment)


def test_refuses_a_missing_observation_key(tmp_path):
    arrays = demo_arrays([0, 1, 0])
    del arrays["obs"]["robot0_gripper_qpos"]
    refusal(tmp_path, {"demo_0": GOOD, "demo_1": arrays}, ": missing key 'obs/robot0_gripper_qpos'")


def test_refuses_an_observation_of_the_wrong_width_for_the_task(tmp_path):
    arrays = demo_arrays([0, 1, 0], obs_dims={**LIFT_DIMS, "object": 14})  # a Can file read as lift
    refusal(tmp_path, {"demo_0": GOOD, "demo_1": arrays}, "/obs/object: expected width 10, got 14")


def test_refuses_a_demo_without_a_success_signal(tmp_path):
    refusal(tmp_path, {"demo_0": GOOD, "demo_1": {**demo_arrays([0, 1, 0]), "rewards": None}},
            ": no 'rewards', 'dones' or attribute 'success'")


def test_refuses_a_file_without_a_data_group(tmp_path):
    path = tmp_path / "empty.hdf5"
    with h5py.File(path, "w") as f:
        f.create_group("demos")
    with pytest.raises(InterventionDataError, match=re.escape(f"{path}: missing group 'data'")):
        import_hitl_hdf5(path, "lift")


def test_refuses_a_file_that_is_not_hdf5(tmp_path):
    path = tmp_path / "fake.hdf5"
    path.write_text("hello")
    with pytest.raises(InterventionDataError, match=re.escape(f"{path}: not a readable HDF5 file")):
        import_hitl_hdf5(path, "lift")


def test_refuses_a_file_of_demonstrations_only(tmp_path):
    path = write_hitl(tmp_path / "demos.hdf5", {"demo_0": demo_arrays(None, steps=4), "demo_1": demo_arrays([-1, -1, -1])})
    with pytest.raises(InterventionDataError, match=re.escape(f"{path}: all 2 demos are pure demonstrations")):
        import_hitl_hdf5(path, "lift")


# -- one loader for every source ---------------------------------------------------------


def two_task_table():
    lift = make_table()
    can = make_table(((2, (0,)),)).assign(task="can", participant="P2", source="released")
    return pd.concat([lift, can], ignore_index=True)


@pytest.mark.parametrize("suffix", [".parquet", ".csv"])
def test_load_source_reads_a_table_and_keeps_the_task_s_rows(tmp_path, suffix):
    path = tmp_path / f"released{suffix}"
    write_interventions(two_task_table(), path) if suffix == ".parquet" else write_csv(two_task_table(), path)
    assert len(load_interventions_source(path)) == 9
    can = load_interventions_source(path, task="can")
    assert can["task"].unique().tolist() == ["can"] and len(can) == 2 and can.index.tolist() == [0, 1]
    assert len(load_interventions_source(path, task="lift", participant="P1")) == 7
    with pytest.raises(InterventionDataError, match=re.escape(f"{path}: column 'task': no rows for 'square' (found ['can', 'lift'])")):
        load_interventions_source(path, task="square")
    with pytest.raises(InterventionDataError, match=re.escape(f"{path}: column 'participant': no rows for 'P2' (found ['P1'])")):
        load_interventions_source(path, task="lift", participant="P2")


def test_load_source_imports_hdf5_and_needs_the_task(sirius_file):
    path = sirius_file[0]
    with pytest.raises(InterventionDataError, match=re.escape(f"{path}: an HDF5 file does not say which task")):
        load_interventions_source(path)
    table = load_interventions_source(path, task="lift", participant="S7")
    assert (table["participant"] == "S7").all() and table["episode"].nunique() == 3
    assert table.attrs["skipped_demos"] == ["demo_2"]


def test_load_source_refuses_an_unknown_suffix(tmp_path):
    path = tmp_path / "data.json"
    path.write_text("{}")
    with pytest.raises(InterventionDataError, match=re.escape(f"{path}: expected .hdf5/.h5")):
        load_interventions_source(path)


# -- the command line ------------------------------------------------------------------


def test_check_interventions_summarises_a_good_file(tmp_path, capsys):
    path = tmp_path / "panel.parquet"
    write_interventions(two_task_table(), path)
    assert main(["check-interventions", str(path)]) == 0
    assert capsys.readouterr().out.splitlines() == [
        f"{path}: valid, 9 steps",
        "  can P2: 1 episodes, 2 steps, 1 takeovers, intervening 50.0%, success 100% (released)",
        "  lift P1: 2 episodes, 7 steps, 1 takeovers, intervening 28.6%, success 50% (collected)",
    ]


def test_check_interventions_reports_a_bad_file_and_exits_2(tmp_path, capsys):
    path = tmp_path / "bad.csv"
    write_csv(make_table().assign(source="crowd"), path)
    assert main(["check-interventions", str(path)]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.startswith(f"steerbench check-interventions: {path}: column 'source': expected one of")


def test_check_interventions_on_hdf5_needs_the_task(sirius_file, capsys):
    path = sirius_file[0]
    assert main(["check-interventions", str(path)]) == 2
    assert "an HDF5 file does not say which task it is" in capsys.readouterr().err
    assert main(["check-interventions", str(path), "--task", "lift"]) == 0
    assert capsys.readouterr().out.splitlines() == [
        f"{path}: valid, 20 steps (1 pure demonstrations skipped)",
        "  lift imported: 3 episodes, 20 steps, 3 takeovers, intervening 35.0%, success 67% (imported hdf5)",
    ]


def test_import_interventions_writes_our_parquet(sirius_file, tmp_path, capsys):
    out = tmp_path / "out" / "lift.parquet"
    code = main(["import-interventions", str(sirius_file[0]), "--task", "lift", "--participant", "S1", "--out", str(out)])
    assert code == 0
    assert capsys.readouterr().out.startswith(f"{out}: valid, 20 steps (1 pure demonstrations skipped)")
    assert_same_table(read_interventions(out), import_hitl_hdf5(sirius_file[0], "lift", participant="S1"))


def test_a_nan_is_named_at_its_row_in_the_file(tmp_path):
    table = make_table().iloc[::-1].reset_index(drop=True)  # rows out of canonical order
    table.at[0, "observation"] = np.full(len(table.at[0, "observation"]), np.nan)
    path = tmp_path / "nan.csv"
    write_csv(table, path)
    with pytest.raises(InterventionDataError, match=re.escape(f"{path}: column 'observation': NaN in row 0")):
        read_interventions(path)


def test_groups_that_are_not_demos_are_ignored(tmp_path):
    path = write_hitl(tmp_path / "masked.hdf5", {"demo_0": demo_arrays(ROBOT_THEN_TWO_TAKEOVERS)})
    with h5py.File(path, "a") as f:
        f["data"].create_group("demo_mask")  # robomimic files may carry filter keys beside the demos
    assert len(import_hitl_hdf5(path, "lift")) == len(ROBOT_THEN_TWO_TAKEOVERS)


def test_fitting_says_when_imported_data_hide_the_learner_action_at_onsets(sirius_file):
    from humans_helpers import simulate_gate_table
    from steerbench.humans.fitting import FitConfig, fit_all
    from steerbench.humans.gates import make_gate

    table = simulate_gate_table(make_gate("random", {"rate": 0.05}), episodes=20, seed=0)
    onsets = table["intervening"] & ~table.groupby("episode")["intervening"].shift(fill_value=False)
    table.loc[table["intervening"], ["q_policy", "action_diff"]] = np.nan  # what an HDF5 import gives
    lines = []
    fit = fit_all({"lift": table}, FitConfig(gates=("action_diff", "stagnation")), log=lambda *a, **k: lines.append(a[0]))
    assert fit["gates"]["action_diff"]["onsets_without_signals"] == int(onsets.sum()) > 0
    assert fit["gates"]["stagnation"]["onsets_without_signals"] == 0
    assert any("action_diff reads ['action_diff'], unknown at" in line for line in lines)
