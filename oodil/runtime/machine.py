"""What a run was computed on: the CPU, and the math libraries' code paths pinned on it.

The demonstration pools are the same bytes on every CPU; torch's kernels are not unless their
dispatch is pinned (``pin_math``): ATen's vector kernels, MKL's conditional numerical
reproducibility branch and oneDNN's instruction set, each at AVX2. So pinned, an AMD EPYC with
AVX-512 writes the clustering an AVX2 EPYC writes; an Intel Xeon still rounds otherwise
(docs/benchmarks.md#the-math-pinned-by-default). Each sweep run records its CPU and pins.
"""

from __future__ import annotations

import os
import platform
from collections.abc import MutableMapping
from pathlib import Path

# read by ATen, MKL and oneDNN when each first computes, so set before any torch math
MATH_PINS = {"ATEN_CPU_CAPABILITY": "avx2", "MKL_CBWR": "AVX2", "ONEDNN_MAX_CPU_ISA": "AVX2"}


def pin_math(environ: MutableMapping[str, str] = os.environ) -> None:
    """Set every ``MATH_PINS`` variable the environment does not set already (a user's own
    value stands), on x86-64 only: the values name x86 instruction sets."""
    if platform.machine().lower() in ("x86_64", "amd64"):
        for name, value in MATH_PINS.items():
            environ.setdefault(name, value)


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
    """The CPU's model, the vector kernels torch runs on it (e.g. AVX2, AVX512) and the pins."""
    import torch

    return {"model": cpu_model(), "torch_kernels": torch.backends.cpu.get_cpu_capability(),
            "math_pins": {name: os.environ.get(name) for name in MATH_PINS}}
