"""The math libraries' dispatch is pinned before any torch math: importing oodil sets ATen's,
MKL's and oneDNN's instruction sets to AVX2 on x86-64, a user's own value stands, and a run
records what its CPU computed with."""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys

import pytest

from oodil.runtime import machine

X86 = platform.machine().lower() in ("x86_64", "amd64")


def test_pins_are_set_where_unset_and_a_users_value_stands(monkeypatch):
    monkeypatch.setattr(machine.platform, "machine", lambda: "x86_64")
    environ = {"MKL_CBWR": "COMPATIBLE"}
    machine.pin_math(environ)
    assert environ == {"ATEN_CPU_CAPABILITY": "avx2", "MKL_CBWR": "COMPATIBLE",
                       "ONEDNN_MAX_CPU_ISA": "AVX2"}


def test_no_pins_off_x86(monkeypatch):
    monkeypatch.setattr(machine.platform, "machine", lambda: "arm64")
    environ: dict[str, str] = {}
    machine.pin_math(environ)
    assert environ == {}


@pytest.mark.skipif(not X86, reason="the pins name x86 instruction sets")
def test_importing_oodil_pins_torchs_kernels_before_any_math():
    """In a fresh interpreter with none of the variables set, ``import oodil`` then torch's
    first computation runs ATen's AVX2 kernels (or the CPU's own, where it has fewer)."""
    env = {k: v for k, v in os.environ.items() if k not in machine.MATH_PINS}
    code = ("import json, os, oodil, torch; torch.ones(2) + 1; "
            "from oodil.runtime.machine import MATH_PINS, cpu_description; "
            "print(json.dumps(cpu_description()))")
    run = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         check=True)
    described = json.loads(run.stdout)
    assert described["math_pins"] == machine.MATH_PINS
    assert described["torch_kernels"] in ("AVX2", "DEFAULT")
