"""Only regular files from others are opened: a FIFO, a device, a socket or a directory where a
file is expected is refused in one line naming it, without blocking and without reading it; a
regular file is read no further than its limit; and source names are printable.

Every call that could block runs in a thread with a deadline (``finishes``), so a regression
fails instead of hanging; the FIFOs' write ends are opened at teardown to release it.
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import socket
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from conftest import make_table
from test_untrusted_files import read_table_demos, scorer_folder

import oodil.data.limits
from oodil.cli import main
from oodil.clustering import ClusterModel
from oodil.data import DataError, read_demos, validate_file, write_demos
from oodil.data.digest import content_sha256
from oodil.data.limits import (
    FileKindError,
    LimitError,
    open_regular,
    read_json_file,
    read_regular,
)
from oodil.runtime.model_files import load_tensors, load_vecnormalize, zip_policy_module
from oodil.weighting.scoring import Scorer

DEADLINE = 60.0  # seconds; a refusal takes milliseconds, a blocked open forever


def finishes(call: Callable[[], Any], seconds: float = DEADLINE) -> Any:
    """``call()``'s result (or its exception, raised here); a failure if it is still running
    after ``seconds``."""
    box: dict[str, Any] = {}

    def run() -> None:
        try:
            box["value"] = call()
        except BaseException as exc:  # re-raised in the test's thread
            box["error"] = exc

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    thread.join(seconds)
    assert not thread.is_alive(), f"still running after {seconds} s: an open or read blocked"
    if "error" in box:
        raise box["error"]
    return box.get("value")


@pytest.fixture
def fifo(tmp_path):
    """``fifo(path)`` makes a FIFO there; each one's write end is opened at teardown, so a
    reader a regression left blocked sees its end."""
    made: list[Path] = []

    def make(path: Path) -> Path:
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.exists() or path.is_symlink():
            path.unlink()
        os.mkfifo(path)
        made.append(path)
        return path

    yield make
    for path in made:
        with contextlib.suppress(OSError):  # ENXIO: no reader waiting
            os.close(os.open(path, os.O_WRONLY | os.O_NONBLOCK))


def refusal(path: Path, kind: str) -> str:
    """The pattern of the one line refusing ``path``, which is ``kind``."""
    return f"^{re.escape(str(path))}: is {kind}, not a regular file$"


def one_line_error(capsys) -> str:
    err = capsys.readouterr().err.strip()
    assert err.startswith("error: ") and "\n" not in err, err
    return err


def write_json(path: Path, value: Any) -> Path:
    path.write_text(json.dumps(value))
    return path


# --- FIFOs: refused at once, never opened in a way that blocks ------------------------------

def test_a_fifo_as_a_demonstrations_path_is_refused_at_once(tmp_path, fifo, capsys):
    path = fifo(tmp_path / "demos.parquet")
    problems, demos = finishes(lambda: validate_file(path))
    assert demos is None and [str(p) for p in problems] == ["is a FIFO, not a regular file"]
    assert finishes(lambda: main(["validate", str(path)])) == 1
    assert capsys.readouterr().out.strip() == f"INVALID {path}: is a FIFO, not a regular file"
    with pytest.raises(DataError, match="is a FIFO, not a regular file"):
        finishes(lambda: read_demos(path))


@pytest.mark.parametrize("load, name", [
    (read_json_file, "scorer.json"),
    (load_tensors, "state.pt"),
    (load_vecnormalize, "vecnormalize.pkl"),
    (zip_policy_module, "policy.zip"),
    (content_sha256, "demos.parquet"),
])
def test_a_fifo_as_a_model_or_json_file_is_refused_at_once(tmp_path, fifo, load, name):
    path = fifo(tmp_path / name)
    with pytest.raises(FileKindError, match=refusal(path, "a FIFO")):
        finishes(lambda: load(path))


def test_a_fifo_in_a_models_folder_is_refused_by_oodil_score(tmp_path, fifo, capsys):
    models = scorer_folder(tmp_path)
    spec = fifo(models / "transfer" / "ours" / "scorer.json")
    assert finishes(lambda: main(["score", str(tmp_path / "new.parquet"), "--models",
                                  str(models), "--pool", "", "-o",
                                  str(tmp_path / "out.parquet")])) == 2
    assert one_line_error(capsys) == f"error: {spec}: is a FIFO, not a regular file"
    assert not (tmp_path / "out.parquet").exists()


def test_a_fifo_swapped_in_after_the_check_is_refused_by_the_opened_descriptor(
        tmp_path, fifo, monkeypatch):
    path = fifo(tmp_path / "config.json")
    monkeypatch.setattr(oodil.data.limits, "regular_file", lambda p: None)  # the check passed
    with pytest.raises(FileKindError, match="is a FIFO, not a regular file"):
        finishes(lambda: open_regular(path))


def test_a_fifo_in_a_minari_dataset_is_refused_at_once(tmp_path, fifo, monkeypatch):
    from minari import create_dataset_from_buffers
    from test_minari import pendulum_episodes

    from oodil.data.minari_datasets import read_minari

    monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "store"))
    with pytest.warns(UserWarning):
        data = create_dataset_from_buffers("lab/fifo-v0", pendulum_episodes(2),
                                           env="Pendulum-v1", data_format="arrow")
    assert read_minari("lab/fifo-v0").n_trajectories == 2
    episode = next(p for p in Path(data.storage.data_path).iterdir() if p.is_dir())
    arrow = next(p for p in episode.iterdir() if p.name != "metadata.json")
    fifo(arrow)
    with pytest.raises(FileKindError, match=refusal(arrow, "a FIFO")):
        finishes(lambda: read_minari("lab/fifo-v0"))


# --- Devices, sockets, directories: refused without reading ---------------------------------

def test_a_symlink_to_dev_zero_as_scorer_json_is_refused_without_reading(
        tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("OODIL_LIMIT_MODEL_BYTES", "1e6")  # a regression reads 1 MB, no more
    models = scorer_folder(tmp_path)
    spec = models / "transfer" / "ours" / "scorer.json"
    spec.unlink()
    spec.symlink_to("/dev/zero")
    assert finishes(lambda: main(["score", str(tmp_path / "new.parquet"), "--models",
                                  str(models), "--pool", "", "-o",
                                  str(tmp_path / "out.parquet")])) == 2
    assert one_line_error(capsys) == (f"error: {spec}: is a symlink to a character device, "
                                      f"not a regular file")


@pytest.mark.parametrize("load, name", [
    (load_tensors, "discriminator.pt"),
    (load_vecnormalize, "vecnormalize.pkl"),
    (zip_policy_module, "policy.zip"),
    (read_json_file, "config.json"),
])
def test_a_symlink_to_dev_zero_as_a_model_file_is_refused_without_reading(
        tmp_path, monkeypatch, load, name):
    monkeypatch.setenv("OODIL_LIMIT_MODEL_BYTES", "1e6")
    path = tmp_path / name
    path.symlink_to("/dev/zero")
    with pytest.raises(FileKindError, match="is a symlink to a character device"):
        finishes(lambda: load(path))


def test_a_symlink_to_dev_zero_as_demonstrations_is_refused(tmp_path):
    path = tmp_path / "demos.parquet"
    path.symlink_to("/dev/zero")
    problems, _ = finishes(lambda: validate_file(path))
    assert [str(p) for p in problems] == ["is a symlink to a character device, not a regular "
                                          "file"]


def test_a_socket_is_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # a relative name: socket paths are short
    path = tmp_path / "metadata.json"
    with socket.socket(socket.AF_UNIX) as server:
        server.bind("metadata.json")
        with pytest.raises(FileKindError, match="is a socket, not a regular file"):
            finishes(lambda: read_json_file(path))


@pytest.mark.parametrize("load", [read_json_file, load_tensors, load_vecnormalize])
def test_a_directory_where_a_file_is_expected_is_refused(tmp_path, load):
    path = tmp_path / "expert.json"
    path.mkdir()
    with pytest.raises(FileKindError, match=refusal(path, "a directory")):
        load(path)


def test_a_clustering_model_with_a_directory_for_its_weights_is_refused(tmp_path):
    models = scorer_folder(tmp_path)
    (models / "cluster" / "state.pt").unlink()
    (models / "cluster" / "state.pt").mkdir()
    with pytest.raises(FileKindError,
                       match=refusal(models / "cluster" / "state.pt", "a directory")):
        ClusterModel.load(models / "cluster")


# --- Regular files: within their limit, read no further than it -----------------------------

@pytest.mark.parametrize("load", [read_json_file, load_tensors, load_vecnormalize])
def test_a_regular_file_over_the_limit_is_refused(tmp_path, monkeypatch, load):
    path = write_json(tmp_path / "scorer.json", {"pad": "x" * 1000})
    monkeypatch.setenv("OODIL_LIMIT_MODEL_BYTES", "100")
    with pytest.raises(LimitError, match="its size in bytes is 1011, above the limit of 100 "
                                         r"\(raise it with OODIL_LIMIT_MODEL_BYTES"):
        load(path)


def test_a_file_longer_than_it_says_is_read_no_further_than_the_limit(tmp_path, monkeypatch):
    path = tmp_path / "scorer.json"
    path.write_bytes(b" " * 10_000)
    monkeypatch.setenv("OODIL_LIMIT_MODEL_BYTES", "1000")
    real = os.fstat

    def says_one_byte(fd: int) -> os.stat_result:
        info = list(real(fd))
        info[6] = 1  # st_size
        return os.stat_result(info)

    monkeypatch.setattr(os, "fstat", says_one_byte)
    with pytest.raises(LimitError, match="its size in bytes is 1001, above the limit of 1000"):
        read_regular(path)


def test_normal_files_still_load(tmp_path, monkeypatch):
    spec = write_json(tmp_path / "scorer.json", {"clustering": "../../cluster", "score": "t"})
    assert read_json_file(spec) == {"clustering": "../../cluster", "score": "t"}
    (tmp_path / "link.json").symlink_to(spec)  # a symlink to a regular file is fine
    assert read_json_file(tmp_path / "link.json") == read_json_file(spec)
    assert read_regular(spec) == spec.read_bytes()
    monkeypatch.setenv("OODIL_LIMIT_MODEL_BYTES", str(spec.stat().st_size))  # exactly at it
    assert read_regular(spec) == spec.read_bytes()
    monkeypatch.delenv("OODIL_LIMIT_MODEL_BYTES")

    models = scorer_folder(tmp_path)
    demos = read_demos(tmp_path / "new.parquet")
    assert Scorer.load(models).score(demos).far.shape == (3,)
    state = load_tensors(models / "cluster" / "state.pt")
    assert state["centres"].shape == (2, 9)

    table = make_table()
    pq.write_table(table, tmp_path / "d.parquet")
    (tmp_path / "d-link.parquet").symlink_to(tmp_path / "d.parquet")
    for path in ("d.parquet", "d-link.parquet"):
        problems, demos = validate_file(tmp_path / path)
        assert not problems and demos.n_trajectories == 3
    assert content_sha256(tmp_path / "d-link.parquet") == content_sha256(tmp_path / "d.parquet")
    import hashlib

    assert content_sha256(tmp_path / "d.parquet") == hashlib.sha256(
        (tmp_path / "d.parquet").read_bytes()).hexdigest()
    folder = hashlib.sha256()
    for f in sorted(p for p in models.rglob("*") if p.is_file()):
        folder.update(str(f.relative_to(models)).encode() + b"\0" + f.read_bytes())
    assert content_sha256(models) == folder.hexdigest()


# --- Source names: printable, or refused naming the row -------------------------------------

def test_sources_differing_after_a_nul_are_refused_naming_the_row(tmp_path, capsys):
    lengths = (5, 4, 6)
    table = make_table(lengths=lengths, source=pa.array(
        np.repeat(["ok", "A\x00one", "A\x00two"], lengths).tolist()))
    pq.write_table(table, tmp_path / "d.parquet")
    problems, demos = validate_file(tmp_path / "d.parquet")
    assert demos is None and len(problems) == 1
    assert problems[0].column == "source" and problems[0].traj_id == 11
    assert "'A\\x00one'" in str(problems[0]) and "control character" in str(problems[0])
    assert main(["validate", str(tmp_path / "d.parquet")]) == 1
    out = capsys.readouterr().out
    assert "\x00" not in out and "'A\\x00one'" in out and "first offending traj_id 11" in out


@pytest.mark.parametrize("name", ["tab\there", "\x1b[2J", "bell\x07", "del\x7f", "c1\x80",
                                  "nel\x85", "c1\x9f", "line\nbreak"])
def test_every_control_character_in_a_source_name_is_refused(tmp_path, name):
    lengths = (5, 4, 6)
    table = make_table(lengths=lengths, source=pa.array(
        np.repeat(["ok", "ok", name], lengths).tolist()))
    problems, demos = validate_file(write_table(tmp_path, table))
    assert demos is None and [(p.column, p.traj_id) for p in problems] == [("source", 12)]
    assert repr(name) in str(problems[0])


def test_printable_source_names_are_kept(tmp_path):
    names = ["lab arm", "é-ü", "non\u00a0breaking", "日本", "x" * 300]
    lengths = (3,) * len(names)
    table = make_table(lengths=lengths, source=pa.array(np.repeat(names, lengths).tolist()))
    problems, demos = validate_file(write_table(tmp_path, table))
    assert not problems and demos.source.tolist() == names
    write_demos(tmp_path / "out.parquet", read_table_demos(table))
    assert read_demos(tmp_path / "out.parquet").source.tolist() == names


def write_table(tmp_path: Path, table: pa.Table) -> Path:
    pq.write_table(table, tmp_path / "d.parquet")
    return tmp_path / "d.parquet"
