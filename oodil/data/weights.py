"""Transferability weights: one row per transition (t -> t+1) of every demonstration.

Columns: ``traj_id`` int64, ``t`` int32 (the transition from state t to t+1), ``cluster`` int32,
``weight`` float32 >= 0, and ``source`` where known. ``trajectory_view`` gives the per-trajectory
mean, which is what people look at first.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa

from oodil.data.atomic import write_parquet
from oodil.data.demos import (
    FORMAT_VERSION,
    DataError,
    Demonstrations,
    Problem,
    missing_columns,
    open_parquet,
)

WEIGHTS_SCHEMA = pa.schema([
    ("traj_id", pa.int64()), ("t", pa.int32()), ("cluster", pa.int32()),
    ("weight", pa.float32()), ("source", pa.string()),
])


def runs(ids: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(start, length) of every run of equal consecutive ``ids``: the trajectories of a
    per-transition array in file order."""
    ids = np.asarray(ids)
    starts = np.flatnonzero(np.concatenate([[True], ids[1:] != ids[:-1]]))
    return starts, np.diff(np.concatenate([starts, [len(ids)]]))


@dataclass
class Weights:
    """Per-transition weights aligned with ``Demonstrations.transition_index()``."""

    traj_id: np.ndarray  # (n_transitions,) int64
    t: np.ndarray  # (n_transitions,) int32
    cluster: np.ndarray  # (n_transitions,) int32
    weight: np.ndarray  # (n_transitions,) float32
    source: np.ndarray | None = None  # (n_transitions,) str

    @classmethod
    def for_demos(cls, demos: Demonstrations, weight: np.ndarray,
                  traj_cluster: np.ndarray) -> Weights:
        """Weights for every transition of ``demos``; ``traj_cluster`` is one label a trajectory."""
        rows, traj = demos.transition_index()
        weight = np.asarray(weight, dtype=np.float32)
        if weight.shape != rows.shape:
            raise ValueError(f"need one weight per transition ({rows.shape[0]}), "
                             f"got {weight.shape}")
        if not np.isfinite(weight).all() or (weight < 0).any():
            raise ValueError("weights must be finite and >= 0")
        t = (rows - demos.offsets[traj]).astype(np.int32)
        return cls(traj_id=demos.traj_id[traj], t=t,
                   cluster=np.asarray(traj_cluster, dtype=np.int32)[traj], weight=weight,
                   source=demos.source[traj].astype(str))

    def to_table(self) -> pa.Table:
        source = self.source if self.source is not None else np.full(len(self.weight), None)
        table = pa.table({"traj_id": self.traj_id, "t": self.t, "cluster": self.cluster,
                          "weight": self.weight, "source": source}, schema=WEIGHTS_SCHEMA)
        return table.replace_schema_metadata({"oodil.format_version": FORMAT_VERSION,
                                              "oodil.kind": "weights"})

    def trajectory_view(self) -> pa.Table:
        """Mean weight per trajectory with its cluster, source and transition count."""
        starts, counts = runs(self.traj_id)
        sums = np.add.reduceat(self.weight.astype(np.float64), starts)
        cols = {"traj_id": self.traj_id[starts], "cluster": self.cluster[starts],
                "source": None if self.source is None else self.source[starts],
                "mean_weight": (sums / counts).astype(np.float32),
                "n_transitions": counts.astype(np.int32)}
        return pa.table({k: v for k, v in cols.items() if v is not None})


def write_weights(path: str | os.PathLike, weights: Weights,
                  trajectory_path: str | os.PathLike | None = None) -> None:
    """Write the per-transition file (and optionally the per-trajectory view), atomically."""
    write_parquet(path, weights.to_table())
    if trajectory_path is not None:
        write_parquet(trajectory_path, weights.trajectory_view())


def read_weights(path: str | os.PathLike) -> Weights:
    """Read and check a weights file; raises ``DataError`` naming column and traj_id."""
    table, problems = open_parquet(Path(path))
    if table is None:
        raise DataError(path, problems)
    if table.num_rows == 0:
        raise DataError(path, [Problem("<file>", "the file has no rows")])
    missing = missing_columns(table, ("traj_id", "t", "cluster", "weight"))
    if missing:
        raise DataError(path, missing)
    tids = table["traj_id"].to_numpy().astype(np.int64)
    weight = table["weight"].to_numpy(zero_copy_only=False).astype(np.float32)
    bad = ~np.isfinite(weight) | (weight < 0)
    if bad.any():
        raise DataError(path, [Problem("weight", "weights must be finite and >= 0",
                                       int(tids[np.flatnonzero(bad)[0]]))])
    source = None
    if "source" in table.column_names and table["source"].null_count < table.num_rows:
        source = np.asarray(table["source"].to_numpy(zero_copy_only=False), dtype=object)
    return Weights(traj_id=tids, t=table["t"].to_numpy().astype(np.int32),
                   cluster=table["cluster"].to_numpy().astype(np.int32), weight=weight,
                   source=source)
