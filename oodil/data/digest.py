"""Content digests of files and folders: what the demos stage records of a user's pool and what
the job cache keys a job's input files and code by."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import Any

from oodil.data.limits import CHUNK, open_regular


def _feed_file(digest: Any, path: Path) -> None:
    """Feed ``digest`` the bytes of ``path`` (``open_regular``), a chunk at a time."""
    with open_regular(path) as f:
        while chunk := f.read(CHUNK):
            digest.update(chunk)


def content_sha256(path: str | os.PathLike, pattern: str = "*") -> str:
    """A file's SHA-256 (refused unless it is a regular file); for a folder, that of its
    regular files matching ``pattern`` (relative names and bytes, in name order)."""
    root = Path(path)
    digest = hashlib.sha256()
    if not root.is_dir() and os.path.lexists(root):
        _feed_file(digest, root)
        return digest.hexdigest()
    for f in sorted(q for q in root.rglob(pattern) if q.is_file()):
        digest.update(str(f.relative_to(root)).encode() + b"\0")
        _feed_file(digest, f)
    return digest.hexdigest()
