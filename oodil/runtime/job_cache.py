"""Finished jobs of a stage kept outside its outputs, so a killed stage resumes where it was.

DVC removes a stage's outputs before it runs, so each finished job is also kept in
``.oodil/jobs/<stage>/<key>/``: its result (arrays in ``arrays.npz``, the rest in
``result.json``; nothing pickled), the files it wrote, and a digest of all of it checked on
restore (an entry edited, truncated or holding a link is a miss, recomputed). The key hashes
everything the job depends on: its class, every field but its output path (arrays by bytes, the
files it reads by content) and the source of the ``oodil`` package and the stage scripts, so a
job whose inputs or code changed is run again. A stage that completes clears its cache.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import os
import shutil
import sys
from pathlib import Path
from typing import Any

import numpy as np

from oodil.data.atomic import atomic_path
from oodil.data.digest import content_sha256
from oodil.runtime.jobs import input_paths

ROOT = Path(".oodil") / "jobs"
DIGEST_FILE = "digest"  # SHA-256 of the entry's key and every other file in it


class DamagedEntry(ValueError):
    """A job cache entry whose content is not what was stored."""


def entry_digest(entry: Path, key: str) -> str:
    """SHA-256 of ``key`` and the entry's files (names and bytes, in name order, the digest
    file left out); a link anywhere in the entry is refused."""
    own = entry / DIGEST_FILE
    files = []
    for folder, dirs, names in os.walk(entry):  # one walk: links refused, files collected
        for name in (*dirs, *names):
            if Path(folder, name).is_symlink():
                raise DamagedEntry(f"{Path(folder, name)} is a link")
        files += [Path(folder, name) for name in names if Path(folder, name) != own]
    digest = hashlib.sha256(key.encode())
    for f in sorted(files):
        digest.update(str(f.relative_to(entry)).encode() + b"\0" + f.read_bytes())
    return digest.hexdigest()


@functools.cache
def code_digest() -> str:
    """The sources of the oodil package and the stage scripts beside it."""
    package = Path(__file__).resolve().parents[1]
    return "".join(content_sha256(folder, "*.py")
                   for folder in (package, package.parent / "stages"))


def _feed(digest: Any, value: Any) -> None:
    if isinstance(value, np.ndarray):
        digest.update(f"array{value.dtype}{value.shape}".encode())
        digest.update(np.ascontiguousarray(value).tobytes())
    elif dataclasses.is_dataclass(value) and not isinstance(value, type):
        digest.update(type(value).__qualname__.encode())
        for f in dataclasses.fields(value):
            digest.update(f.name.encode())
            _feed(digest, getattr(value, f.name))
    elif isinstance(value, dict):
        for k in sorted(value, key=str):
            digest.update(repr(k).encode())
            _feed(digest, value[k])
    elif isinstance(value, list | tuple):
        digest.update(f"{type(value).__name__}{len(value)}".encode())
        for v in value:
            _feed(digest, v)
    else:
        digest.update(repr(value).encode())


def job_key(job: Any) -> str:
    """What the job's result depends on, as a hex digest."""
    digest = hashlib.sha256(code_digest().encode())
    digest.update(type(job).__qualname__.encode())
    output = getattr(type(job), "OUTPUT", None)
    inputs = input_paths(job)
    for f in dataclasses.fields(job):
        if output is not None and f.name == output[0]:
            continue
        digest.update(f.name.encode())
        if f.name in inputs and Path(inputs[f.name]).exists():
            digest.update(content_sha256(inputs[f.name]).encode())
        else:
            _feed(digest, getattr(job, f.name))
    return digest.hexdigest()


def _job_files(job: Any) -> tuple[Path, list[Path]] | None:
    """The folder the job writes to and its files there (a file output: the files named after
    it, e.g. seed_0.zip, seed_0_discriminator.pt, seed_0.json)."""
    output = getattr(type(job), "OUTPUT", None)
    if output is None:
        return None
    name, kind = output
    path = Path(getattr(job, name))
    if kind == "folder":
        return path, [path]
    return path.parent, [p for p in path.parent.glob(f"{path.stem}*")
                         if p.stem == path.stem or p.name.startswith(path.stem + "_")]


class JobCache:
    """The finished jobs of one stage (``.oodil/jobs/<stage>``)."""

    def __init__(self, stage: str, root: str | Path = ROOT) -> None:
        self.stage = stage
        self.folder = Path(root) / stage
        self.restored = 0  # jobs restored so far
        self._keys: dict[int, str] = {}  # job_key by id(job): restore, then store, hash once

    def _key(self, job: Any) -> str:
        if id(job) not in self._keys:
            self._keys[id(job)] = job_key(job)
        return self._keys[id(job)]

    def report(self) -> None:
        """Say how many jobs were restored, if any."""
        if self.restored:
            print(f"{self.stage}: {self.restored} finished jobs restored from {self.folder}",
                  flush=True)

    def restore(self, job: Any) -> Any | None:
        """The job's result, its files put back where it writes them; None if not kept. An
        entry that fails its digest, holds a link or does not parse is a miss: it is removed
        with a warning and the job runs again; nothing of it is published."""
        entry = self.folder / self._key(job)
        if not entry.is_dir():
            return None
        try:
            result = self._checked_result(entry, job)
        except (DamagedEntry, OSError, ValueError, TypeError, KeyError) as exc:
            print(f"warning: {self.stage}: the job cache entry {entry} is damaged ({exc}); the "
                  f"job runs again", file=sys.stderr, flush=True)
            shutil.rmtree(entry, ignore_errors=True)
            return None
        files = _job_files(job)
        if files is not None:
            parent, _ = files
            parent.mkdir(parents=True, exist_ok=True)
            output = type(job).OUTPUT
            for kept in sorted((entry / "files").iterdir()):
                target = (Path(getattr(job, output[0])) if output[1] == "folder"
                          else parent / kept.name)
                if kept.is_dir():
                    shutil.copytree(kept, target, dirs_exist_ok=True)
                else:
                    shutil.copy2(kept, target)
        self.restored += 1
        return result

    def _checked_result(self, entry: Path, job: Any) -> Any:
        """The entry's result, once its digest matches its content."""
        kept = (entry / DIGEST_FILE).read_text().strip()
        if kept != entry_digest(entry, self._key(job)):
            raise DamagedEntry("its content does not match its digest")
        meta = json.loads((entry / "result.json").read_text())
        with np.load(entry / "arrays.npz", allow_pickle=False) as arrays:
            fields = {**meta["fields"], **{k: arrays[k] for k in arrays.files}}
        return _result_class(meta["class"])(**fields)

    def store(self, job: Any, result: Any) -> None:
        """Keep a finished job's result and files (atomically: a kill leaves no half entry),
        with the digest of its content last."""
        key = self._key(job)
        with atomic_path(self.folder / key) as tmp:
            (tmp / "files").mkdir(parents=True)
            files = _job_files(job)
            if files is not None:
                _, paths = files
                for p in paths:
                    if p.is_dir():
                        shutil.copytree(p, tmp / "files" / p.name)
                    elif p.exists():
                        shutil.copy2(p, tmp / "files" / p.name)
            arrays, plain = {}, {}
            for f in dataclasses.fields(result):
                value = getattr(result, f.name)
                (arrays if isinstance(value, np.ndarray) else plain)[f.name] = value
            np.savez(tmp / "arrays.npz", **arrays)
            cls = type(result)
            (tmp / "result.json").write_text(json.dumps(
                {"class": f"{cls.__module__}.{cls.__qualname__}", "fields": plain}))
            (tmp / DIGEST_FILE).write_text(entry_digest(tmp, key) + "\n")

    def clear(self) -> None:
        shutil.rmtree(self.folder, ignore_errors=True)


RESULT_CLASSES: dict[str, type] = {}  # dotted name -> class, filled by ``cached_result``


def cached_result(cls: type) -> type:
    """Mark a job's result class as one the cache may restore (a decorator, applied where the
    class is defined): a cached entry can only name a class its job's module declared."""
    RESULT_CLASSES[f"{cls.__module__}.{cls.__qualname__}"] = cls
    return cls


def _result_class(name: str) -> type:
    """A job result class by its dotted name, from the declared ones only (nothing imported)."""
    if name not in RESULT_CLASSES:
        raise ValueError(f"the job cache holds a result of class {name}, not one oodil keeps")
    return RESULT_CLASSES[name]
