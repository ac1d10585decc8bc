"""Cluster assignments: one row per trajectory (``traj_id``, ``cluster``, ``distance``, ``source``).

``distance`` is the trajectory's mean distance to its centre in the encoder's space; ``far`` marks
trajectories beyond the threshold learned on the training set (all False for the training set
but its top 1 %).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa

from oodil.data.atomic import write_parquet
from oodil.data.demos import FORMAT_VERSION, DataError, missing_columns, open_parquet

ASSIGNMENTS_SCHEMA = pa.schema([
    ("traj_id", pa.int64()), ("cluster", pa.int32()), ("distance", pa.float32()),
    ("far", pa.bool_()), ("source", pa.string()),
])


@dataclass
class Assignments:
    traj_id: np.ndarray  # (n_traj,) int64
    cluster: np.ndarray  # (n_traj,) int32
    distance: np.ndarray  # (n_traj,) float32
    far: np.ndarray  # (n_traj,) bool
    source: np.ndarray  # (n_traj,) str

    def to_table(self) -> pa.Table:
        table = pa.table({"traj_id": self.traj_id, "cluster": self.cluster,
                          "distance": self.distance, "far": self.far,
                          "source": self.source.astype(str)}, schema=ASSIGNMENTS_SCHEMA)
        return table.replace_schema_metadata({"oodil.format_version": FORMAT_VERSION,
                                              "oodil.kind": "assignments"})

    def labels_for(self, traj_id: np.ndarray) -> np.ndarray:
        """Cluster of each given traj_id; raises if one has no assignment."""
        order = np.argsort(self.traj_id)
        pos = np.searchsorted(self.traj_id[order], traj_id)
        pos = np.clip(pos, 0, len(order) - 1)
        found = self.traj_id[order][pos] == traj_id
        if not found.all():
            missing = int(np.asarray(traj_id)[~found][0])
            raise ValueError(f"traj_id {missing} has no cluster assignment; re-run the cluster "
                             f"stage on these demonstrations")
        return self.cluster[order][pos]


def write_assignments(path: str | os.PathLike, assignments: Assignments) -> None:
    write_parquet(path, assignments.to_table())


def read_assignments(path: str | os.PathLike) -> Assignments:
    table, problems = open_parquet(Path(path))
    if table is None:
        raise DataError(path, problems)
    missing = missing_columns(table, ("traj_id", "cluster"))
    if missing:
        raise DataError(path, missing)
    n = table.num_rows

    def col(name: str, default: object, dtype: type) -> np.ndarray:
        if name not in table.column_names:
            return np.full(n, default, dtype=dtype)
        return np.asarray(table[name].to_numpy(zero_copy_only=False), dtype=dtype)

    return Assignments(traj_id=col("traj_id", 0, np.int64), cluster=col("cluster", 0, np.int32),
                       distance=col("distance", np.nan, np.float32), far=col("far", False, bool),
                       source=col("source", "unknown", object))
