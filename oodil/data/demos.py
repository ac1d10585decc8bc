"""Demonstrations: the Parquet contract (one row per state), its validator, reader and writer.

Columns (DESIGN.md): ``traj_id`` int64, ``t`` int32 (0..T, contiguous), ``obs``
fixed_size_list<float32>[obs_dim] are required; ``source`` string, ``transferable`` bool (ground
truth for evaluation only), ``sim_state`` list<float64>, ``action`` list<float32> and ``reward``
float32 are optional. In memory a trajectory is a contiguous block of rows, so the method works
on flat numpy arrays plus row offsets, with no per-trajectory Python objects.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.parquet as pq

from oodil.data.atomic import write_parquet
from oodil.data.limits import (
    FileKindError,
    LimitError,
    address_space_cap,
    check_limit,
    limit,
    regular_file,
)

FORMAT_VERSION = "1"
REQUIRED = ("traj_id", "t", "obs")
DEFAULT_SOURCE = "unknown"
CONTROL = r"[\x{00}-\x{1f}\x{7f}-\x{9f}]"  # Unicode category Cc, in RE2 syntax


@dataclass(frozen=True)
class Problem:
    """One reason a file is refused, named by column and the first offending trajectory."""

    column: str
    message: str
    traj_id: int | None = None

    def __str__(self) -> str:
        where = f" (first offending traj_id {self.traj_id})" if self.traj_id is not None else ""
        what = "" if self.column == "<file>" else f"column '{self.column}': "
        return f"{what}{self.message}{where}"


class DataError(ValueError):
    """A demonstration or weights file breaks the contract; ``problems`` lists every reason."""

    def __init__(self, path: str | os.PathLike, problems: list[Problem]) -> None:
        self.path = str(path)
        self.problems = problems
        if len(problems) == 1:
            super().__init__(f"{self.path}: {problems[0]}")
        else:
            lines = "\n".join(f"  - {p}" for p in problems)
            super().__init__(f"{self.path} is not a valid file:\n{lines}")


@dataclass
class Demonstrations:
    """State-only demonstrations as flat arrays; trajectory i is rows offsets[i]:offsets[i+1]."""

    traj_id: np.ndarray  # (n_traj,) int64
    offsets: np.ndarray  # (n_traj + 1,) int64
    obs: np.ndarray  # (n_states, obs_dim) float32
    source: np.ndarray  # (n_traj,) str
    transferable: np.ndarray | None = None  # (n_traj,) bool, evaluation only
    sim_state: np.ndarray | None = None  # (n_states, k) float64
    action: np.ndarray | None = None  # (n_states, a) float32, NaN on each last state
    reward: np.ndarray | None = None  # (n_states,) float32, NaN on each last state
    metadata: dict[str, str] = field(default_factory=dict)

    @property
    def n_trajectories(self) -> int:
        return int(self.traj_id.shape[0])

    @property
    def obs_dim(self) -> int:
        return int(self.obs.shape[1])

    @property
    def lengths(self) -> np.ndarray:
        """States per trajectory (T_i + 1 for T_i transitions)."""
        return np.diff(self.offsets)

    @property
    def n_transitions(self) -> int:
        return int(self.lengths.sum() - self.n_trajectories)

    def trajectory(self, i: int) -> np.ndarray:
        return self.obs[self.offsets[i]:self.offsets[i + 1]]

    def row_traj_index(self) -> np.ndarray:
        """Trajectory index (0..n_traj-1) of every state row."""
        return np.repeat(np.arange(self.n_trajectories), self.lengths)

    def transition_index(self) -> tuple[np.ndarray, np.ndarray]:
        """(row of s, trajectory index) for every transition s -> s', in file order.

        Trajectory i with T_i + 1 states contributes exactly T_i transitions (t = 0..T_i - 1);
        s' is always row + 1.
        """
        rows = np.arange(self.obs.shape[0])
        last = np.zeros(self.obs.shape[0], dtype=bool)
        last[self.offsets[1:] - 1] = True
        keep = ~last
        return rows[keep], self.row_traj_index()[keep]

    def transitions(self, rows: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(s, s') for the transitions starting at ``rows`` (rows of ``transition_index``; all
        of them when None): the pairs every discriminator and tracking policy trains on."""
        if rows is None:
            rows, _ = self.transition_index()
        return self.obs[rows], self.obs[rows + 1]

    def terminal_transitions(self, max_episode_steps: int) -> np.ndarray:
        """One bool per transition (``transition_index`` order): its s' ended the trajectory by
        termination. The schema has no done flag, so a trajectory shorter than the time limit
        is taken to have terminated (reached its goal or failed) and a full-length one to have
        been cut off; what ``gail.terminal: absorbing`` learns the reward of ending from."""
        transitions = self.lengths - 1
        last = np.cumsum(transitions) - 1  # index of each trajectory's last transition
        out = np.zeros(self.n_transitions, dtype=bool)
        out[last[transitions < max_episode_steps]] = True
        return out

    def select(self, traj_indices: np.ndarray) -> Demonstrations:
        """A new set holding only the given trajectories (by index), in that order."""
        idx = np.asarray(traj_indices, dtype=np.int64)
        rows = np.concatenate([np.arange(self.offsets[i], self.offsets[i + 1]) for i in idx]) \
            if len(idx) else np.zeros(0, dtype=np.int64)
        lengths = self.lengths[idx]

        def take(a: np.ndarray | None) -> np.ndarray | None:
            return None if a is None else a[rows]

        return Demonstrations(
            traj_id=self.traj_id[idx], offsets=np.concatenate([[0], np.cumsum(lengths)]),
            obs=self.obs[rows], source=self.source[idx],
            transferable=None if self.transferable is None else self.transferable[idx],
            sim_state=take(self.sim_state), action=take(self.action), reward=take(self.reward),
            metadata=dict(self.metadata))

    @classmethod
    def from_episodes(cls, episodes: list[dict[str, np.ndarray]], source: str,
                      first_traj_id: int = 0) -> Demonstrations:
        """One source's episodes, each a dict of ``obs``, ``sim_state``, ``action``, ``reward``
        (one row per state) and ``transferable`` (one flag), numbered from ``first_traj_id``."""
        lengths = np.array([len(e["obs"]) for e in episodes], dtype=np.int64)
        return cls(
            traj_id=np.arange(first_traj_id, first_traj_id + len(episodes), dtype=np.int64),
            offsets=np.concatenate([[0], np.cumsum(lengths)]),
            obs=np.concatenate([e["obs"] for e in episodes]).astype(np.float32),
            source=np.full(len(episodes), source, dtype=object),
            transferable=np.array([bool(e["transferable"]) for e in episodes]),
            sim_state=np.concatenate([e["sim_state"] for e in episodes]),
            action=np.concatenate([e["action"] for e in episodes]).astype(np.float32),
            reward=np.concatenate([e["reward"] for e in episodes]).astype(np.float32),
        )

    @staticmethod
    def concatenate(parts: list[Demonstrations]) -> Demonstrations:
        """Join sets with disjoint traj_ids (optional columns kept only if all parts have them)."""
        def cat(name: str) -> np.ndarray | None:
            arrays = [getattr(p, name) for p in parts]
            return None if any(a is None for a in arrays) else np.concatenate(arrays)

        lengths = np.concatenate([p.lengths for p in parts])
        return Demonstrations(
            traj_id=np.concatenate([p.traj_id for p in parts]),
            offsets=np.concatenate([[0], np.cumsum(lengths)]),
            obs=np.concatenate([p.obs for p in parts]),
            source=np.concatenate([p.source for p in parts]),
            transferable=cat("transferable"), sim_state=cat("sim_state"),
            action=cat("action"), reward=cat("reward"),
            metadata=dict(parts[0].metadata) if parts else {})

    def to_table(self) -> pa.Table:
        n = self.obs.shape[0]
        row_traj = self.row_traj_index()
        t = (np.arange(n) - np.repeat(self.offsets[:-1], self.lengths)).astype(np.int32)
        cols: dict[str, pa.Array] = {
            "traj_id": pa.array(self.traj_id[row_traj], pa.int64()),
            "t": pa.array(t, pa.int32()),
            "obs": _fixed_list(self.obs.astype(np.float32), pa.float32()),
            "source": pa.array(self.source[row_traj].astype(str), pa.string()),
        }
        if self.transferable is not None:
            cols["transferable"] = pa.array(self.transferable[row_traj].astype(bool), pa.bool_())
        if self.sim_state is not None:
            cols["sim_state"] = _var_list(self.sim_state.astype(np.float64), pa.float64())
        if self.action is not None:
            cols["action"] = _var_list(self.action.astype(np.float32), pa.float32(),
                                       null=np.isnan(self.action).any(axis=1))
        if self.reward is not None:
            cols["reward"] = pa.array(self.reward.astype(np.float32), pa.float32(),
                                      mask=np.isnan(self.reward))
        meta = {"oodil.format_version": FORMAT_VERSION, "oodil.obs_dim": str(self.obs_dim),
                **self.metadata}
        return pa.table(cols).replace_schema_metadata({k: str(v) for k, v in meta.items()})


def _fixed_list(values: np.ndarray, value_type: pa.DataType) -> pa.Array:
    return pa.FixedSizeListArray.from_arrays(pa.array(values.reshape(-1), value_type),
                                             values.shape[1])


def _var_list(values: np.ndarray, value_type: pa.DataType,
              null: np.ndarray | None = None) -> pa.Array:
    n, k = values.shape
    offsets = pa.array(np.arange(0, n * k + 1, k, dtype=np.int32), pa.int32())
    if null is not None:  # a null row's values are never read; NaN elsewhere stays NaN
        values = np.where(null[:, None], 0.0, values)
    flat = pa.array(values.reshape(-1), value_type)
    arr = pa.ListArray.from_arrays(offsets, flat,
                                   mask=None if null is None else pa.array(null, pa.bool_()))
    return arr


def demo_summary(demos: Demonstrations) -> list[dict]:
    """Per source: trajectories, steps (transitions), mean length and share transferable."""
    rows = []
    lengths = demos.lengths
    for name in dict.fromkeys(demos.source.tolist()):  # first-seen order
        mask = demos.source == name
        row = {"source": str(name), "trajectories": int(mask.sum()),
               "steps": int((lengths[mask] - 1).sum()),
               "mean_length": round(float((lengths[mask] - 1).mean()), 1)}
        if demos.transferable is not None:
            row["share_transferable"] = round(float(demos.transferable[mask].mean()), 4)
        rows.append(row)
    return rows


def write_demos(path: str | os.PathLike, demos: Demonstrations) -> None:
    """Write atomically, sorted by (traj_id, t) as the contract requires."""
    order = np.argsort(demos.traj_id, kind="stable")
    if not np.array_equal(order, np.arange(len(order))):
        demos = demos.select(order)
    write_parquet(path, demos.to_table())


def _first_tid(tids: np.ndarray, bad_rows: np.ndarray) -> int:
    return int(tids[np.flatnonzero(bad_rows)[0]])


PARQUET_BATCH_ROWS = 8192  # rows decoded at a time while the limits are counted


def read_parquet_within_limits(path: Path) -> pa.Table:
    """The table, decoded a batch of rows at a time; its rows and decoded bytes are counted as
    they arrive (the footer's figures only refuse early), so a file that declares few rows,
    or compresses a large dictionary into a small one, is refused before it fills memory."""
    schema = pq.read_schema(str(path))
    text = [f.name for f in schema if pa.types.is_string(f.type)]
    file = pq.ParquetFile(str(path), read_dictionary=text,  # text stays dictionary-encoded
                          pre_buffer=False)  # no I/O threads to start under the memory cap
    meta = file.metadata
    check_limit("rows", meta.num_rows, str(path), "its row count")
    check_limit("bytes", sum(meta.row_group(i).total_byte_size
                             for i in range(meta.num_row_groups)),
                str(path), "its decompressed size in bytes")
    check_limit("bytes", _declared_value_bytes(meta), str(path),
                "the decoded size its values declare")
    batches = _decode_batches(file, str(path))
    table = pa.Table.from_batches(batches, schema=file.schema_arrow)
    for name in text:  # decoded to plain strings once their size is known to fit
        i = table.schema.get_field_index(name)
        table = table.set_column(i, schema.field(name), table[name].cast(pa.string()))
    return table.replace_schema_metadata(schema.metadata)


DECODE_HEADROOM = 1 << 28  # bytes of memory a decode may take beyond twice the bytes limit


def _decode_batches(file: pq.ParquetFile, where: str) -> list[pa.RecordBatch]:
    """Every batch of ``file``, its rows and decoded bytes counted as they arrive, the decoding
    under a memory cap (``address_space_cap``: twice the bytes limit, for Arrow's buffers
    that double as they grow, and ``DECODE_HEADROOM``) with Arrow on the system allocator,
    whose every allocation the cap sees: one batch whose pages hold more values than the
    footer says is refused as it decodes, not after."""
    batches, rows, size = [], 0, 0
    pool = pa.default_memory_pool()
    pa.set_memory_pool(pa.system_memory_pool())
    try:
        with address_space_cap(2 * limit("bytes") + DECODE_HEADROOM, where, "decoding it"):
            try:
                for batch in file.iter_batches(batch_size=PARQUET_BATCH_ROWS, use_threads=False):
                    rows += batch.num_rows
                    size += sum(_decoded_nbytes(column) for column in batch.columns)
                    check_limit("rows", rows, where, "its row count (counted as decoded)")
                    check_limit("bytes", size, where, "its decoded size in bytes")
                    batches.append(batch)
            except pa.ArrowMemoryError as exc:
                raise MemoryError(str(exc)) from exc
    finally:
        pa.set_memory_pool(pool)
    return batches


def _declared_value_bytes(meta: pq.FileMetaData) -> int:
    """Bytes the leaf values decode to by the footer's value counts (at least a byte each):
    a row whose list holds 10^9 values run-length encoded is refused before its batch
    decodes; the counts are declared, so the batches are still counted as they decode."""
    widths = {"BOOLEAN": 1, "INT32": 4, "FLOAT": 4, "INT64": 8, "DOUBLE": 8, "INT96": 12}
    return sum(column.num_values * widths.get(column.physical_type, 1)
               for g in range(meta.num_row_groups)
               for column in (meta.row_group(g).column(c) for c in range(meta.num_columns)))


def _decoded_nbytes(column: pa.Array) -> int:
    """Bytes ``column`` takes decoded: a dictionary column's values counted once per row."""
    if pa.types.is_dictionary(column.type):
        lengths = pc.take(pc.binary_length(column.dictionary), column.indices)
        return int(pc.sum(lengths).as_py() or 0) + 4 * len(column)
    return column.nbytes


def missing_columns(table: pa.Table, required: tuple[str, ...]) -> list[Problem]:
    """A problem for each of the ``required`` columns that ``table`` lacks."""
    return [Problem(c, "required column is missing") for c in required
            if c not in table.column_names]


def open_parquet(path: Path) -> tuple[pa.Table | None, list[Problem]]:
    if not path.exists():
        return None, [Problem("<file>", f"no such file: {path}")]
    if path.is_dir():
        return None, [Problem("<file>", f"{path} is a directory, expected a Parquet file")]
    try:
        regular_file(path)  # then read by path, with Arrow's own file
        return read_parquet_within_limits(path), []
    except (LimitError, FileKindError) as exc:
        return None, [Problem("<file>", str(exc).removeprefix(f"{path}: "))]
    except (pa.ArrowInvalid, OSError) as exc:
        return None, [Problem("<file>", f"not a Parquet file ({exc})")]


def validate_table(table: pa.Table, obs_dim: int | None = None,
                   min_length: int = 2) -> tuple[list[Problem], Demonstrations | None]:
    """Check a table against the contract; returns (problems, demos) with demos None if any.

    ``min_length`` is the fewest states a trajectory may have (the clustering stage needs a
    whole sub-trajectory, the weights need at least one transition).
    """
    problems: list[Problem] = []
    if table.num_rows == 0:
        return [Problem("<file>", "the file has no rows")], None
    missing = missing_columns(table, REQUIRED)
    if missing:
        return missing, None

    def is_int(t: pa.DataType) -> bool:
        return pa.types.is_integer(t)

    obs_type = table.schema.field("obs").type
    list_like = (pa.types.is_list(obs_type) or pa.types.is_large_list(obs_type)
                 or pa.types.is_fixed_size_list(obs_type))
    if not is_int(table.schema.field("traj_id").type):
        problems.append(Problem("traj_id", f"must be an integer, found {table['traj_id'].type}"))
    if not is_int(table.schema.field("t").type):
        problems.append(Problem("t", f"must be an integer, found {table['t'].type}"))
    if not list_like or not (pa.types.is_floating(obs_type.value_type)
                             or pa.types.is_integer(obs_type.value_type)):
        problems.append(Problem("obs", f"must be a list of floats, found {obs_type}"))
    if problems:
        return problems, None

    tid_col = table["traj_id"]
    if tid_col.null_count:
        return [Problem("traj_id", f"{tid_col.null_count} null values")], None
    if pa.types.is_uint64(tid_col.type) and pc.max(tid_col).as_py() >= 2**63:
        return [Problem("traj_id", "values of 2^63 or more do not fit int64, the contract's "
                                   "type", int(pc.max(tid_col).as_py()))], None
    tids = tid_col.to_numpy().astype(np.int64)
    for name in ("t", "obs"):
        col = table[name]
        if col.null_count:
            bad = pc.is_null(col).to_numpy(zero_copy_only=False)
            problems.append(Problem(name, f"{col.null_count} null values", _first_tid(tids, bad)))
    if problems:
        return problems, None

    obs_col = table["obs"].combine_chunks()
    lengths = pc.list_value_length(obs_col).to_numpy(zero_copy_only=False)
    dim = int(lengths[0])
    ragged = lengths != dim
    if ragged.any():
        problems.append(Problem("obs", f"ragged: rows have {sorted(set(lengths.tolist()))[:5]} "
                                       f"values, all must have the same obs_dim",
                                _first_tid(tids, ragged)))
        return problems, None
    if dim == 0:
        return [Problem("obs", "obs_dim is 0")], None
    if dim > limit("obs_dim"):
        return [Problem("obs", f"obs_dim is {dim}, above the limit of {limit('obs_dim'):g} "
                               f"(OODIL_LIMIT_OBS_DIM raises it)")], None
    if obs_dim is not None and dim != obs_dim:
        problems.append(Problem("obs", f"obs_dim is {dim}, the environment needs {obs_dim}",
                                int(tids[0])))
    obs = np.asarray(obs_col.flatten().to_numpy(zero_copy_only=False),
                     dtype=np.float32).reshape(-1, dim)
    _check_values("obs", obs, tids, problems)

    t = table["t"].to_numpy().astype(np.int64)
    order = np.lexsort((t, tids))
    stids, st = tids[order], t[order]
    same_traj = stids[1:] == stids[:-1]
    dup = same_traj & (st[1:] == st[:-1])
    if dup.any():
        problems.append(Problem("t", "duplicate (traj_id, t) rows", int(stids[1:][dup][0])))
    starts = np.concatenate([[True], ~same_traj])
    gap = np.zeros(len(st), dtype=bool)
    gap[starts] = st[starts] != 0
    gap[1:][same_traj] |= (st[1:] - st[:-1])[same_traj] != 1
    gap[1:] &= ~np.concatenate([dup])  # a duplicate is reported once, as a duplicate
    if gap.any():
        problems.append(Problem("t", "t must run 0, 1, 2, ... without gaps in each trajectory",
                                int(stids[np.flatnonzero(gap)[0]])))
    start_rows = np.flatnonzero(starts)
    offsets = np.concatenate([start_rows, [len(st)]]).astype(np.int64)
    traj_lengths = np.diff(offsets)
    uniq = stids[start_rows]
    short = traj_lengths < min_length
    if short.any():
        problems.append(Problem("t", f"{int(short.sum())} trajectories have fewer than "
                                     f"{min_length} states", int(uniq[np.flatnonzero(short)[0]])))

    def per_traj(name: str, values: np.ndarray) -> np.ndarray | None:
        v = values[order]
        changes = same_traj & (v[1:] != v[:-1])
        if changes.any():
            problems.append(Problem(name, "must be constant within a trajectory",
                                    int(stids[1:][changes][0])))
            return None
        return v[start_rows]

    source = np.full(len(uniq), DEFAULT_SOURCE, dtype=object)
    if "source" in table.column_names:
        col = table["source"]
        if not (pa.types.is_string(col.type) or pa.types.is_large_string(col.type)
                or pa.types.is_dictionary(col.type)):
            problems.append(Problem("source", f"must be a string, found {col.type}"))
        else:
            names = col.cast(pa.string()).fill_null(DEFAULT_SOURCE)
            vals = np.asarray(names.to_numpy(zero_copy_only=False), dtype=object)
            control = pc.match_substring_regex(names, CONTROL).to_numpy(zero_copy_only=False)
            if control.any():
                problems.append(Problem(
                    "source", f"the name {vals[np.flatnonzero(control)[0]]!r} holds a control "
                              f"character (NUL, newline, escape...); names must be printable",
                    _first_tid(tids, control)))
            source = per_traj("source", vals)
    transferable = None
    if "transferable" in table.column_names:
        col = table["transferable"]
        if not pa.types.is_boolean(col.type):
            problems.append(Problem("transferable", f"must be bool, found {col.type}"))
        elif col.null_count:
            bad = pc.is_null(col).to_numpy(zero_copy_only=False)
            problems.append(Problem("transferable", f"{col.null_count} null values",
                                    _first_tid(tids, bad)))
        else:
            transferable = per_traj("transferable", col.to_numpy(zero_copy_only=False))
    sim_state = _optional_matrix(table, "sim_state", tids, problems, np.float64)
    if sim_state is not None:
        _check_values("sim_state", sim_state, tids, problems)
    action = _optional_matrix(table, "action", tids, problems, np.float32, nullable=True)
    reward = None
    if "reward" in table.column_names:
        col = table["reward"]
        if not (pa.types.is_floating(col.type) or pa.types.is_integer(col.type)):
            problems.append(Problem("reward", f"must be a number, found {col.type}"))
        else:
            reward = np.asarray(col.cast(pa.float32()).fill_null(np.nan)
                                .to_numpy(zero_copy_only=False), dtype=np.float32)
    if problems:
        return problems, None

    meta = {k.decode(): v.decode() for k, v in (table.schema.metadata or {}).items()
            if k.decode().startswith("oodil.")}
    meta["oodil.obs_dim"] = str(dim)
    demos = Demonstrations(
        traj_id=uniq, offsets=offsets, obs=obs[order], source=np.asarray(source, dtype=object),
        transferable=None if transferable is None else np.asarray(transferable, dtype=bool),
        sim_state=None if sim_state is None else sim_state[order],
        action=None if action is None else action[order],
        reward=None if reward is None else reward[order], metadata=meta)
    return [], demos


def _check_values(name: str, values: np.ndarray, tids: np.ndarray,
                  problems: list[Problem]) -> None:
    """Rows of ``values`` must be finite and within the ``abs_value`` limit."""
    not_finite = ~np.isfinite(values).all(axis=1)
    if not_finite.any():
        problems.append(Problem(name, f"{int(not_finite.sum())} rows hold NaN or inf",
                                _first_tid(tids, not_finite)))
        return
    bound = limit("abs_value")
    huge = (np.abs(values) > bound).any(axis=1)
    if huge.any():
        problems.append(Problem(name, f"{int(huge.sum())} rows hold values beyond ±{bound:g} "
                                      f"(OODIL_LIMIT_ABS_VALUE raises the bound)",
                                _first_tid(tids, huge)))


def _optional_matrix(table: pa.Table, name: str, tids: np.ndarray, problems: list[Problem],
                     dtype: type, nullable: bool = False) -> np.ndarray | None:
    """A list column as a dense matrix (null rows become NaN where ``nullable``)."""
    if name not in table.column_names:
        return None
    col = table[name].combine_chunks()
    typ = col.type
    if not ((pa.types.is_list(typ) or pa.types.is_large_list(typ)
             or pa.types.is_fixed_size_list(typ)) and (pa.types.is_floating(typ.value_type)
                                                       or pa.types.is_integer(typ.value_type))):
        problems.append(Problem(name, f"must be a list of numbers, found {typ}"))
        return None
    null = pc.is_null(col).to_numpy(zero_copy_only=False)
    if null.any() and not nullable:
        problems.append(Problem(name, f"{int(null.sum())} null values", _first_tid(tids, null)))
        return None
    lengths = pc.list_value_length(col).to_numpy(zero_copy_only=False)
    valid = lengths[~null]
    if valid.size == 0:
        return None
    k = int(valid[0])
    if k > limit("obs_dim"):
        problems.append(Problem(name, f"rows of {k} values, above the limit of "
                                      f"{limit('obs_dim'):g} (OODIL_LIMIT_OBS_DIM raises it)"))
        return None
    ragged = ~null & (lengths != k)
    if ragged.any():
        problems.append(Problem(name, "ragged: every row must have the same length",
                                _first_tid(tids, ragged)))
        return None
    out = np.full((len(col), k), np.nan, dtype=dtype)
    flat = np.asarray(pc.list_flatten(col).to_numpy(zero_copy_only=False), dtype=dtype)
    out[~null] = flat.reshape(-1, k)
    return out


def validate_file(path: str | os.PathLike, obs_dim: int | None = None, min_length: int = 2
                  ) -> tuple[list[Problem], Demonstrations | None]:
    table, problems = open_parquet(Path(path))
    if table is None:
        return problems, None
    return validate_table(table, obs_dim=obs_dim, min_length=min_length)


def read_demos(path: str | os.PathLike, obs_dim: int | None = None,
               min_length: int = 2) -> Demonstrations:
    """Read and validate; raises ``DataError`` listing every problem."""
    problems, demos = validate_file(path, obs_dim=obs_dim, min_length=min_length)
    if problems:
        raise DataError(path, problems)
    assert demos is not None
    return demos

