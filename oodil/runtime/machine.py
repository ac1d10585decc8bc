"""What a run was computed on: the CPU, where it changes the bits.

The demonstration pools are the same bytes on every CPU, but torch's kernels are not: the
clustering fit gives another clustering on an AVX-512 CPU than on an AVX2 one
(docs/benchmarks.md#determinism), so each sweep run records its CPU.
"""

from __future__ import annotations

import platform
from pathlib import Path


def cpu_model() -> str:
    """The CPU's model name (Linux's /proc/cpuinfo, else ``platform.processor()``)."""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.partition(":")[2].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def cpu_description() -> dict:
    """The CPU's model and the vector kernels torch runs on it (e.g. AVX2, AVX512)."""
    import torch

    return {"model": cpu_model(), "torch_kernels": torch.backends.cpu.get_cpu_capability()}
