"""Shared fixtures: small hand-made demonstration tables and the repository root."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow as pa
import pytest

REPO = Path(__file__).resolve().parents[1]


def make_table(lengths=(5, 4, 6), obs_dim=3, seed=0, **overrides) -> pa.Table:
    """A valid demonstrations table with the given trajectory lengths (states)."""
    rng = np.random.default_rng(seed)
    tid = np.repeat(np.arange(len(lengths)) + 10, lengths)
    t = np.concatenate([np.arange(n) for n in lengths]).astype(np.int32)
    obs = rng.normal(size=(len(tid), obs_dim)).astype(np.float32)
    cols = {
        "traj_id": pa.array(tid, pa.int64()),
        "t": pa.array(t, pa.int32()),
        "obs": pa.FixedSizeListArray.from_arrays(pa.array(obs.reshape(-1)), obs_dim),
        "source": pa.array(np.repeat([f"s{i % 2}" for i in range(len(lengths))], lengths)),
    }
    cols.update(overrides)
    return pa.table(cols)


@pytest.fixture
def repo() -> Path:
    return REPO
