"""Minari datasets in and out of the demonstrations contract (``pip install 'oodil[minari]'``).

Import: every episode becomes one trajectory (its observations, with actions and rewards kept
for reference and NaN on the last state), numbered by episode id; ``source`` and
``transferable`` come from each episode's metadata where an export wrote them, else the source
is ``--source`` or the dataset id and ``transferable`` is absent. Only flat Box observations
fit the contract. Export: one episode per trajectory, ``source`` and ``transferable`` in its
metadata; an episode's end is written as a truncation (the contract does not record why an
episode ended) and missing actions or rewards as NaN. Datasets are read from their JSON
metadata and Arrow files only: nothing in them is unpickled, and a dataset whose metadata lacks
its spaces is refused rather than have minari build the environment its ``env_spec`` names.
"""

from __future__ import annotations

import os
import re
import shutil
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from oodil.data.demos import DataError, Demonstrations, Problem, validate_table
from oodil.data.extras import import_extra
from oodil.data.limits import check_limit, read_json_file, regular_file
from oodil.data.names import check_path_names

DATA_FORMAT = "arrow"  # the storage that fits our pyarrow stack (hdf5 would need h5py)
DATASET_ID = re.compile(r"([\w.-]+/)*[\w.-]+-v\d+")
PREFIX = "minari:"  # demos.path = minari:<dataset id> names a dataset in the local store


def _minari() -> Any:
    return import_extra("minari", "Minari datasets need the minari package: "
                                  "pip install 'oodil[minari]'")


def is_minari_dataset(path: str | os.PathLike) -> bool:
    """Whether ``path`` is a Minari dataset folder (the dataset's or its ``data/``) or
    ``minari:<dataset id>``."""
    p = Path(path)
    return (str(path).startswith(PREFIX) or (p / "metadata.json").is_file()
            or (p / "data" / "metadata.json").is_file())


def open_dataset(dataset: str) -> Any:
    """A Minari dataset by path (its folder or its ``data/``) or by id in the local store
    (``MINARI_DATASETS_PATH``, default ``~/.minari/datasets``); nothing is downloaded."""
    minari = _minari()
    dataset = dataset.removeprefix(PREFIX)
    if is_minari_dataset(dataset):
        p = Path(dataset)
        data_path = p if (p / "metadata.json").is_file() else p / "data"
    else:
        from minari.storage import get_dataset_path

        if not DATASET_ID.fullmatch(dataset) or not (
                data_path := Path(get_dataset_path(dataset)) / "data").is_dir():
            local = sorted(minari.list_local_datasets())
            raise FileNotFoundError(
                f"no Minari dataset {dataset!r}: neither a dataset folder nor an id in the "
                f"local store ({', '.join(local) or 'which is empty'}); fetch public ones with "
                f"`minari download {dataset}` on a machine with internet")
    check_metadata(data_path / "metadata.json")
    check_files(data_path)
    return minari.MinariDataset(data_path)


def check_files(folder: Path) -> None:
    """Refuse a dataset folder holding anything but folders and regular files (symlinks are
    followed): minari would block on a FIFO or read a device without end. Every
    ``metadata.json`` in it is within the ``model_bytes`` limit."""
    seen: set[tuple[int, int]] = set()
    for where, folders, files in os.walk(folder, followlinks=True):
        info = os.stat(where)
        if (info.st_dev, info.st_ino) in seen:  # a symlink back up the tree
            folders.clear()
            continue
        seen.add((info.st_dev, info.st_ino))
        for name in files:
            size = regular_file(Path(where) / name).st_size
            if name == "metadata.json":
                check_limit("model_bytes", size, str(Path(where) / name), "its size in bytes")


def check_metadata(path: Path) -> None:
    """Refuse a dataset whose ``metadata.json`` lacks its spaces (minari would then build the
    environment its ``env_spec`` names, running whatever entry point that names) or claims
    more steps than the ``rows`` limit."""
    metadata = read_json_file(path)
    if not isinstance(metadata, dict):
        raise DataError(path, [Problem("<file>", "metadata.json is not a JSON object")])
    missing = [k for k in ("observation_space", "action_space")
               if not isinstance(metadata.get(k), str)]
    if missing:
        raise DataError(path, [Problem(
            "<file>", f"no {' or '.join(missing)} in the dataset's metadata: oodil reads the "
                      f"spaces from the file and never builds the environment its env_spec "
                      f"names")])
    steps = metadata.get("total_steps", 0)
    check_limit("rows", steps if isinstance(steps, int | float) else float("nan"), str(path),
                "its total_steps")


def _flat_box_dim(space: Any, what: str, dataset_id: str) -> int:
    from gymnasium.spaces import Box

    if not isinstance(space, Box) or len(space.shape) != 1:
        raise ValueError(f"Minari dataset {dataset_id}: the demonstrations contract needs flat "
                         f"Box {what}, got {space}")
    return int(space.shape[0])


def read_minari(dataset: str, source: str | None = None, obs_dim: int | None = None,
                min_length: int = 2) -> Demonstrations:
    """The dataset's episodes as demonstrations, validated like any imported file
    (``DataError`` lists every problem)."""
    data = open_dataset(dataset)
    dataset_id = data.spec.dataset_id
    _flat_box_dim(data.observation_space, "observations", dataset_id)
    if data.total_episodes == 0:
        raise ValueError(f"Minari dataset {dataset_id} has no episodes")
    episodes = _episodes_within_limits(data, f"{PREFIX}{dataset_id}")
    metadata = list(data.storage.get_episode_metadata([e.id for e in episodes]))
    has_actions = _has_flat_actions(data.action_space)
    lengths = np.array([len(e.observations) for e in episodes], dtype=np.int64)
    obs = np.concatenate([np.asarray(e.observations, dtype=np.float32) for e in episodes])
    flags = [m.get("transferable") for m in metadata]
    ids = [m.get("traj_id") for m in metadata]
    demos = Demonstrations(
        traj_id=np.array(ids if all(isinstance(i, int) for i in ids) else
                         [e.id for e in episodes], dtype=np.int64),
        offsets=np.concatenate([[0], np.cumsum(lengths)]), obs=obs,
        source=np.array([source or m.get("source") or dataset_id for m in metadata],
                        dtype=object),
        transferable=(np.array(flags, dtype=bool)
                      if all(isinstance(f, bool) for f in flags) else None),
        action=(np.concatenate([_with_last_nan(np.asarray(e.actions, np.float32)
                                               .reshape(len(e.actions), -1))
                                for e in episodes]) if has_actions else None),
        reward=np.concatenate([_with_last_nan(np.asarray(e.rewards, np.float32))
                               for e in episodes]),
        metadata={"oodil.imported_from": f"minari:{dataset_id}"})
    problems, valid = validate_table(demos.to_table(), obs_dim=obs_dim, min_length=min_length)
    if problems:
        raise DataError(f"{PREFIX}{dataset_id}", problems)
    assert valid is not None
    valid.metadata.update(demos.metadata)
    return valid


def _episodes_within_limits(data: Any, where: str) -> list[Any]:
    """The dataset's episodes, read one at a time; their states and decoded bytes are counted
    as they arrive (``total_steps`` in the metadata only refuses early)."""
    episodes, steps, size = [], 0, 0
    for episode in data.iterate_episodes():
        steps += len(episode.observations)
        size += sum(np.asarray(getattr(episode, field)).nbytes
                    for field in ("observations", "actions", "rewards"))
        check_limit("rows", steps, where, "its number of states (counted as read)")
        check_limit("bytes", size, where, "its decoded size in bytes")
        episodes.append(episode)
    return episodes


def _has_flat_actions(space: Any) -> bool:
    from gymnasium.spaces import Box, Discrete

    return isinstance(space, Discrete) or (isinstance(space, Box) and len(space.shape) == 1)


def _with_last_nan(per_step: np.ndarray) -> np.ndarray:
    """Per-transition values as per-state rows: NaN on the last state."""
    pad = np.full((1, *per_step.shape[1:]), np.nan, dtype=np.float32)
    return np.concatenate([per_step.astype(np.float32), pad])


def write_minari(demos: Demonstrations, dataset_id: str, description: str | None = None
                 ) -> Path:
    """A new Minari dataset ``dataset_id`` in the local store; refuses an existing id."""
    minari = _minari()
    from gymnasium.spaces import Box
    from minari.data_collector import EpisodeBuffer
    if not DATASET_ID.fullmatch(dataset_id):
        raise ValueError(f"dataset id {dataset_id!r} is not a Minari id: NAMESPACE/NAME-v0, "
                         f"e.g. oodil/pendulum-v0")
    check_path_names(dataset_id.split("/"), "a part of the dataset id")
    if dataset_id in minari.list_local_datasets():
        raise ValueError(f"Minari dataset {dataset_id} exists already in the local store; "
                         f"choose another id or `minari delete {dataset_id}`")
    act_dim = demos.action.shape[1] if demos.action is not None else 1
    buffers = []
    for i in range(demos.n_trajectories):
        rows = slice(int(demos.offsets[i]), int(demos.offsets[i + 1]))
        n = rows.stop - rows.start - 1
        actions = (demos.action[rows][:-1] if demos.action is not None
                   else np.full((n, act_dim), np.nan, dtype=np.float32))
        rewards = (demos.reward[rows][:-1] if demos.reward is not None
                   else np.full(n, np.nan, dtype=np.float32))
        buffers.append(EpisodeBuffer(
            id=i, observations=demos.obs[rows], actions=actions, rewards=rewards.tolist(),
            terminations=[False] * n, truncations=[False] * (n - 1) + [True], infos={}))
    episode_metadata = []
    for i in range(demos.n_trajectories):
        meta: dict[str, Any] = {"source": str(demos.source[i]),
                                "traj_id": int(demos.traj_id[i])}
        if demos.transferable is not None:
            meta["transferable"] = bool(demos.transferable[i])
        episode_metadata.append(meta)
    root = Path(minari.storage.get_dataset_path(dataset_id))
    if root.exists() or root.is_symlink():
        raise ValueError(f"{root} exists already (not a dataset minari lists); choose another "
                         f"id or remove it yourself")
    try:
        with warnings.catch_warnings():  # minari's nags about author, permalink, eval env
            warnings.simplefilter("ignore", UserWarning)
            data = minari.create_dataset_from_buffers(
                dataset_id, buffers,
                observation_space=Box(-np.inf, np.inf, (demos.obs_dim,), np.float32),
                action_space=Box(-np.inf, np.inf, (act_dim,), np.float32),
                algorithm_name="oodil export", description=description,
                data_format=DATA_FORMAT)
        data.storage.update_episode_metadata(episode_metadata, range(demos.n_trajectories))
    except BaseException:
        shutil.rmtree(root, ignore_errors=True)  # no half-written dataset: this run made root
        raise
    return Path(data.storage.data_path)
