"""Training in one torch thread: every training job does (``oodil.runtime.parallel``), and so
does the clustering fit, because with two threads the same seed did not always give the same
clusters (docs/benchmarks.md#determinism)."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import torch


@contextmanager
def one_torch_thread() -> Iterator[None]:
    """Run the block with ``torch.set_num_threads(1)``; the caller's count comes back after."""
    previous = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(previous)
