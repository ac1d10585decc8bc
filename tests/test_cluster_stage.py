"""The cluster stage on a tiny configuration: artifacts, metrics, reuse of the saved model."""

import json

import numpy as np
import pyarrow.parquet as pq
import pytest
from conftest import run_stage, tiny_params

from oodil.clustering import ClusterModel
from oodil.data import read_demos
from oodil.data.assignments import read_assignments


@pytest.mark.slow
def test_cluster_stage_writes_reusable_model_and_metrics(tmp_path):
    params = tiny_params()
    assert run_stage(tmp_path, "demos", params).returncode == 0
    run = run_stage(tmp_path, "cluster")
    assert run.returncode == 0, run.stderr
    demos = read_demos(tmp_path / "data/demos/demos.parquet")
    table = pq.read_table(tmp_path / "data/clusters/assignments.parquet")
    assert table.column_names == ["traj_id", "cluster", "distance", "far", "source"]
    a = read_assignments(tmp_path / "data/clusters/assignments.parquet")
    np.testing.assert_array_equal(a.traj_id, demos.traj_id)
    again = ClusterModel.load(tmp_path / "data/models/cluster").assign(demos)
    np.testing.assert_array_equal(again.cluster, a.cluster)
    metrics = json.loads((tmp_path / "data/metrics/cluster.json").read_text())
    assert metrics["non_empty_clusters"] == len(np.unique(a.cluster))
    assert sum(metrics["trajectories_per_cluster"].values()) == demos.n_trajectories
    assert 0 < metrics["purity_source"] <= 1 and 0 < metrics["purity_transferable"] <= 1
    assert (tmp_path / "data/plots/clusters.png").stat().st_size > 10_000
    assert "it/s" in run.stderr  # progress with iterations per second


@pytest.mark.slow
def test_cluster_stage_refuses_a_bad_method(tmp_path):
    params = tiny_params()
    assert run_stage(tmp_path, "demos", params).returncode == 0
    run = run_stage(tmp_path, "cluster", tiny_params(**{"cluster.method": "spectral"}))
    assert run.returncode == 2 and "cluster.method" in run.stderr
    assert not (tmp_path / "data/clusters").exists()
