"""Every bad-input case of the demonstrations contract, the round trip, and the weights file."""

import subprocess
import sys

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from conftest import make_table

from oodil.data import (
    DataError,
    Demonstrations,
    Weights,
    read_demos,
    read_weights,
    validate_table,
    write_demos,
    write_weights,
)


def problems_of(table, **kw):
    problems, demos = validate_table(table, **kw)
    assert (demos is None) == bool(problems)
    return problems


def only_problem(table, **kw):
    problems = problems_of(table, **kw)
    assert len(problems) == 1, problems
    return problems[0]


def test_valid_table_reads_back_as_flat_arrays():
    problems, demos = validate_table(make_table(lengths=(5, 4, 6)))
    assert problems == []
    assert demos.n_trajectories == 3 and demos.lengths.tolist() == [5, 4, 6]
    assert demos.n_transitions == 12 and demos.obs.shape == (15, 3)
    assert demos.traj_id.tolist() == [10, 11, 12]


def test_round_trip_keeps_every_column(tmp_path):
    n = 9
    table = make_table(lengths=(5, 4), transferable=pa.array([True] * 5 + [False] * 4),
                       sim_state=pa.array([[float(i), 1.0] for i in range(n)]),
                       action=pa.array([[0.5]] * 4 + [None] + [[0.1]] * 3 + [None]),
                       reward=pa.array([1.0] * 4 + [None] + [2.0] * 3 + [None], pa.float32()))
    _, demos = validate_table(table)
    write_demos(tmp_path / "d.parquet", demos)
    back = read_demos(tmp_path / "d.parquet")
    np.testing.assert_array_equal(back.obs, demos.obs)
    np.testing.assert_array_equal(back.sim_state, demos.sim_state)
    assert back.transferable.tolist() == [True, False]
    assert np.isnan(back.action[4, 0]) and back.action[0, 0] == 0.5
    assert np.isnan(back.reward[8]) and back.reward[5] == 2.0
    schema = pq.read_schema(tmp_path / "d.parquet")
    assert schema.field("obs").type == pa.list_(pa.float32(), 3)
    assert schema.field("traj_id").type == pa.int64() and schema.field("t").type == pa.int32()
    assert schema.metadata[b"oodil.obs_dim"] == b"3"


def test_unsorted_rows_are_sorted_on_read():
    table = make_table(lengths=(3, 3))
    shuffled = table.take(pa.array([5, 0, 3, 2, 1, 4]))
    _, a = validate_table(table)
    _, b = validate_table(shuffled)
    np.testing.assert_array_equal(a.obs, b.obs)


@pytest.mark.parametrize("column", ["traj_id", "t", "obs"])
def test_missing_required_column(column):
    p = only_problem(make_table().drop_columns([column]))
    assert p.column == column and "missing" in p.message


def test_wrong_types_are_named():
    p = only_problem(make_table(t=pa.array(["a"] * 15)))
    assert p.column == "t" and "integer" in p.message
    p = only_problem(make_table(obs=pa.array([1.0] * 15)))
    assert p.column == "obs" and "list of floats" in p.message
    p = only_problem(make_table(transferable=pa.array([1] * 15)))
    assert p.column == "transferable" and "bool" in p.message


def test_ragged_obs_names_first_trajectory():
    rows = [[0.0, 1.0, 2.0]] * 5 + [[0.0, 1.0]] + [[0.0, 1.0, 2.0]] * 9
    p = only_problem(make_table(obs=pa.array(rows)))
    assert p.column == "obs" and "ragged" in p.message and p.traj_id == 11


def test_wrong_obs_dim():
    p = only_problem(make_table(obs_dim=4), obs_dim=6)
    assert p.column == "obs" and "obs_dim is 4" in p.message


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_obs(bad):
    table = make_table(lengths=(5, 4, 6))
    obs = np.asarray(table["obs"].combine_chunks().flatten()).reshape(-1, 3).copy()
    obs[7, 1] = bad  # row 7 is in the second trajectory (traj_id 11)
    p = only_problem(make_table(obs=pa.FixedSizeListArray.from_arrays(pa.array(obs.ravel()), 3)))
    assert p.column == "obs" and "NaN or inf" in p.message and p.traj_id == 11


def test_gap_in_t():
    t = np.array([0, 1, 2, 3, 4, 0, 1, 3, 4, 0, 1, 2, 3, 4, 5], dtype=np.int32)
    p = only_problem(make_table(t=pa.array(t)))
    assert p.column == "t" and "without gaps" in p.message and p.traj_id == 11


def test_t_not_starting_at_zero():
    t = np.array([0, 1, 2, 3, 4, 1, 2, 3, 4, 0, 1, 2, 3, 4, 5], dtype=np.int32)
    p = only_problem(make_table(t=pa.array(t)))
    assert p.column == "t" and p.traj_id == 11


def test_duplicate_traj_id_t():
    t = np.array([0, 1, 2, 3, 4, 0, 1, 1, 2, 0, 1, 2, 3, 4, 5], dtype=np.int32)
    problems = problems_of(make_table(t=pa.array(t)))
    assert problems[0].column == "t" and "duplicate" in problems[0].message
    assert problems[0].traj_id == 11


def test_trajectory_too_short():
    p = only_problem(make_table(lengths=(5, 2, 6)), min_length=3)
    assert p.column == "t" and "fewer than 3 states" in p.message and p.traj_id == 11


def test_source_must_be_constant_within_a_trajectory():
    src = ["a"] * 5 + ["b", "c", "b", "b"] + ["a"] * 6
    p = only_problem(make_table(source=pa.array(src)))
    assert p.column == "source" and p.traj_id == 11


def test_null_values_are_refused():
    t = pa.array([0, 1, 2, 3, 4, 0, None, 2, 3, 0, 1, 2, 3, 4, 5], pa.int32())
    p = only_problem(make_table(t=t))
    assert p.column == "t" and "null" in p.message and p.traj_id == 11


def test_empty_file_and_not_parquet(tmp_path):
    empty = make_table().slice(0, 0)
    pq.write_table(empty, tmp_path / "empty.parquet")
    with pytest.raises(DataError, match="no rows"):
        read_demos(tmp_path / "empty.parquet")
    (tmp_path / "x.parquet").write_text("traj_id,t,obs\n1,0,0.5\n")
    with pytest.raises(DataError, match="not a Parquet file"):
        read_demos(tmp_path / "x.parquet")
    with pytest.raises(DataError, match="no such file"):
        read_demos(tmp_path / "missing.parquet")


def test_several_problems_are_all_reported():
    table = make_table(lengths=(5, 4, 6), source=pa.array([1] * 15))
    t = np.array([0, 1, 2, 3, 4, 0, 1, 3, 4, 0, 1, 2, 3, 4, 5], dtype=np.int32)
    table = table.set_column(1, "t", pa.array(t))
    columns = {p.column for p in problems_of(table)}
    assert columns == {"t", "source"}


@pytest.mark.slow
def test_cli_validate_prints_one_line_per_problem(tmp_path):
    t = np.array([0, 1, 2, 3, 4, 0, 1, 3, 4, 0, 1, 2, 3, 4, 5], dtype=np.int32)
    table = make_table(t=pa.array(t), source=pa.array([1] * 15))
    pq.write_table(table, tmp_path / "bad.parquet")
    run = subprocess.run([sys.executable, "-m", "oodil.cli", "validate",
                          str(tmp_path / "bad.parquet")], capture_output=True, text=True)
    assert run.returncode == 1
    lines = run.stdout.strip().splitlines()
    assert len(lines) == 2 and all(line.startswith("INVALID") for line in lines)
    assert any("column 't'" in line and "traj_id 11" in line for line in lines)
    pq.write_table(make_table(), tmp_path / "good.parquet")
    run = subprocess.run([sys.executable, "-m", "oodil.cli", "validate",
                          str(tmp_path / "good.parquet"), "--obs-dim", "3"],
                         capture_output=True, text=True)
    assert run.returncode == 0 and run.stdout.startswith("OK")


def test_weights_round_trip_and_trajectory_view(tmp_path):
    _, demos = validate_table(make_table(lengths=(5, 4, 6)))
    n = demos.n_transitions
    assert n == 4 + 3 + 5
    w = Weights.for_demos(demos, np.linspace(0, 1, n), traj_cluster=np.array([0, 1, 0]))
    assert w.t.tolist() == [0, 1, 2, 3, 0, 1, 2, 0, 1, 2, 3, 4]
    write_weights(tmp_path / "w.parquet", w, trajectory_path=tmp_path / "wt.parquet")
    back = read_weights(tmp_path / "w.parquet")
    np.testing.assert_allclose(back.weight, w.weight)
    view = pq.read_table(tmp_path / "wt.parquet").to_pydict()
    assert view["traj_id"] == [10, 11, 12] and view["n_transitions"] == [4, 3, 5]
    np.testing.assert_allclose(view["mean_weight"][1], np.linspace(0, 1, n)[4:7].mean(),
                               rtol=1e-6)


def test_weights_must_be_non_negative_and_one_per_transition(tmp_path):
    _, demos = validate_table(make_table(lengths=(5, 4)))
    with pytest.raises(ValueError, match="one weight per transition"):
        Weights.for_demos(demos, np.ones(9), np.zeros(2))
    with pytest.raises(ValueError, match=">= 0"):
        Weights.for_demos(demos, -np.ones(7), np.zeros(2))
    table = pa.table({"traj_id": [1, 1], "t": [0, 1], "cluster": [0, 0], "weight": [0.5, -1.0]})
    pq.write_table(table, tmp_path / "w.parquet")
    with pytest.raises(DataError, match="weight"):
        read_weights(tmp_path / "w.parquet")


def test_select_and_concatenate_keep_trajectories_whole():
    _, demos = validate_table(make_table(lengths=(5, 4, 6)))
    part = demos.select(np.array([2, 0]))
    assert part.traj_id.tolist() == [12, 10] and part.lengths.tolist() == [6, 5]
    np.testing.assert_array_equal(part.trajectory(0), demos.trajectory(2))
    both = Demonstrations.concatenate([demos.select([0]), demos.select([1, 2])])
    np.testing.assert_array_equal(both.obs, demos.obs)


def test_transitions_pair_each_state_with_its_successor_within_a_trajectory():
    _, demos = validate_table(make_table(lengths=(5, 4, 6)))
    s, s_next = demos.transitions()
    assert s.shape == s_next.shape == (demos.n_transitions, 3)
    trajs = [demos.trajectory(i) for i in range(3)]
    np.testing.assert_array_equal(s, np.concatenate([x[:-1] for x in trajs]))
    np.testing.assert_array_equal(s_next, np.concatenate([x[1:] for x in trajs]))
    rows, traj = demos.transition_index()
    s2, n2 = demos.transitions(rows[traj == 1])  # the second trajectory only
    np.testing.assert_array_equal(s2, demos.trajectory(1)[:-1])
    np.testing.assert_array_equal(n2, demos.trajectory(1)[1:])


def test_a_trajectory_shorter_than_the_time_limit_ends_by_termination():
    _, demos = validate_table(make_table(lengths=(5, 4, 6)))  # 4, 3, 5 transitions
    terminal = demos.terminal_transitions(max_episode_steps=5)
    assert terminal.tolist() == [False, False, False, True,  # 4 < 5 steps: terminated
                                 False, False, True,
                                 False, False, False, False, False]  # 5 steps: time limit
