"""Content digests of files and folders: what the demos stage records of a user's pool and what
the job cache keys a job's input files and code by."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path


def content_sha256(path: str | os.PathLike, pattern: str = "*") -> str:
    """A file's SHA-256; for a folder, that of its files matching ``pattern`` (relative names
    and bytes, in name order)."""
    root = Path(path)
    if root.is_file():
        return hashlib.sha256(root.read_bytes()).hexdigest()
    digest = hashlib.sha256()
    for f in sorted(q for q in root.rglob(pattern) if q.is_file()):
        digest.update(str(f.relative_to(root)).encode() + b"\0" + f.read_bytes())
    return digest.hexdigest()
