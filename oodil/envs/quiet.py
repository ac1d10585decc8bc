"""PyBullet's C code prints on import ("pybullet build time") and on
every connection ("argv[0]="): one line per env, so a 32-env GAIL would print 32. These helpers
silence that one source of noise at the file-descriptor level."""

from __future__ import annotations

import ctypes
import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

_libc = ctypes.CDLL(None)


@contextmanager
def silenced_stdout() -> Iterator[None]:
    """fds 1 and 2 go to /dev/null inside the block (C-level prints included), then come back;
    an exception raised inside still reaches the caller (it is printed after the block)."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        _libc.fflush(None)  # C's stdout buffer still holds the text when stdout is not a tty
        for fd, copy in zip((1, 2), saved, strict=True):
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)


def quiet_import() -> tuple[Any, Any, Any]:
    """(pybullet, pybullet_data, BulletClient), imported without the build-time banner."""
    with silenced_stdout():
        import pybullet
        import pybullet_data
        from pybullet_utils.bullet_client import BulletClient
    return pybullet, pybullet_data, BulletClient
