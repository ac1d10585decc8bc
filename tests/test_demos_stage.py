"""The demos stage, run as DVC runs it (a subprocess in a working directory with params.yaml)."""

import json
import subprocess
import sys

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from conftest import make_table, run_stage, tiny_params

from oodil.data import read_demos


def run_demos(workdir, **demos_params):
    params = tiny_params(**{f"demos.{k}": v for k, v in demos_params.items()})
    return run_stage(workdir, "demos", params)


@pytest.mark.slow  # the experts stages of every source, then the demos stage
def test_generates_small_driving_pool(tmp_path):
    run = run_demos(tmp_path, fraction=0.002)
    assert run.returncode == 0, run.stderr
    demos = read_demos(tmp_path / "data/demos/demos.parquet", obs_dim=6, min_length=15)
    info = json.loads((tmp_path / "data/demos/sources.json").read_text())
    assert info["trajectories"] == demos.n_trajectories
    assert set(info["sources"]) == set(demos.source)
    fast = info["sources"]["obstacles_0p25_0p25_speed_5"]
    assert fast["speed"] == 5.0 and fast["share_transferable"] == 0.0
    assert info["sources"]["obstacles_0p5_0p25_speed_1"]["share_transferable"] == 1.0
    for src in info["sources"].values():
        assert src["steps"] >= src["requested_steps"]
    assert (tmp_path / "data/plots/demos.png").stat().st_size > 10_000


def test_imports_a_users_file_with_only_required_columns(tmp_path):
    table = make_table(lengths=(20, 16, 30), obs_dim=6).drop_columns(["source"])
    pq.write_table(table, tmp_path / "mine.parquet")
    run = run_demos(tmp_path, path="mine.parquet")
    assert run.returncode == 0, run.stderr
    demos = read_demos(tmp_path / "data/demos/demos.parquet")
    assert demos.traj_id.tolist() == [10, 11, 12]
    assert set(demos.source) == {"unknown"}
    info = json.loads((tmp_path / "data/demos/sources.json").read_text())
    assert info["imported_from"] == "mine.parquet" and len(info["sha256"]) == 64


def test_refuses_a_bad_users_file_and_writes_nothing(tmp_path):
    pq.write_table(make_table(lengths=(20, 16), obs_dim=4), tmp_path / "bad.parquet")
    run = run_demos(tmp_path, path="bad.parquet")
    assert run.returncode == 2
    assert "column 'obs'" in run.stderr and "obs_dim is 4" in run.stderr
    assert not (tmp_path / "data/demos/demos.parquet").exists()


def test_refuses_trajectories_shorter_than_the_sub_trajectory(tmp_path):
    table = make_table(lengths=(20, 8), obs_dim=6)
    pq.write_table(table, tmp_path / "short.parquet")
    run = run_demos(tmp_path, path="short.parquet")
    assert run.returncode == 2 and "fewer than 15 states" in run.stderr
    assert "traj_id 11" in run.stderr


def test_refuses_a_missing_file(tmp_path):
    run = run_demos(tmp_path, path="nope.parquet")
    assert run.returncode == 2 and "no such file" in run.stderr


def test_inspect_demos_prints_per_source_table(tmp_path):
    table = make_table(lengths=(20, 16, 30), obs_dim=6,
                       transferable=pa.array(np.repeat([True, False, True], [20, 16, 30])))
    pq.write_table(table, tmp_path / "d.parquet")
    run = subprocess.run([sys.executable, "-m", "oodil.cli", "inspect", "demos",
                          str(tmp_path / "d.parquet")], capture_output=True, text=True)
    assert run.returncode == 0
    lines = run.stdout.splitlines()
    assert lines[0].split() == ["source", "trajectories", "steps", "mean_length",
                                "share_transferable"]
    s0 = next(line for line in lines if line.startswith("s0")).split()
    assert s0 == ["s0", "2", "48", "24", "1"]  # trajectories 20 and 30 states: 19 + 29 steps
