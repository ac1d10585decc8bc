"""The default demonstration pool is the same bytes on every CPU: the demos stage, run under
every dispatch restriction this machine can emulate, writes the file whose md5 dvc.lock holds.

numpy runs other float64 sin/cos/tan/arctan/arctan2 code on other CPUs (X86_V2, X86_V3, and
SVML on AVX-512, which this machine lacks); ``last_bits.py`` stands in for such a CPU by moving
every result of those functions one ulp. The Driving world and demonstrators compute with
``oodil.envs.exact_math`` instead, so none of this reaches the pool (docs/benchmarks.md)."""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from conftest import REPO

RESTRICTIONS = {
    "as is": ({}, False),
    # OpenBLAS's kernel choice is left as the machine sets it (some CPUs need theirs)
    "numpy without X86_V3, ATen without vector kernels": (
        {"NPY_DISABLE_CPU_FEATURES": "X86_V3", "ATEN_CPU_CAPABILITY": "default"}, False),
    "numpy's CPU-dependent float64 functions one ulp off": ({}, True),
}


def _locked_md5(path: str) -> str:
    lock = yaml.safe_load((REPO / "dvc.lock").read_text())["stages"]
    return next(out["md5"] for out in lock["demos"]["outs"] if out["path"] == path)


@pytest.fixture(scope="module")
def experts(tmp_path_factory) -> Path:
    """The default pool's experts stage outputs (rule evaluations for Driving)."""
    work = tmp_path_factory.mktemp("experts")
    shutil.copy(REPO / "params.yaml", work)
    params = yaml.safe_load((REPO / "params.yaml").read_text())
    for source in params["source_names"]:
        run = subprocess.run([sys.executable, str(REPO / "stages" / "experts.py"), source],
                             cwd=work, capture_output=True, text=True)
        assert run.returncode == 0, run.stderr
    return work / "data"


@pytest.mark.slow
@pytest.mark.parametrize("restriction", RESTRICTIONS)
def test_the_default_pool_is_the_locked_bytes_under_every_emulated_cpu(restriction, experts,
                                                                       tmp_path):
    env_vars, shifted = RESTRICTIONS[restriction]
    shutil.copy(REPO / "params.yaml", tmp_path)
    shutil.copytree(experts, tmp_path / "data")
    runner = [str(REPO / "tests" / "last_bits.py")] if shifted else []
    run = subprocess.run([sys.executable, *runner, str(REPO / "stages" / "demos.py")],
                         cwd=tmp_path, capture_output=True, text=True,
                         env={**os.environ, **env_vars})
    assert run.returncode == 0, run.stderr
    written = hashlib.md5((tmp_path / "data/demos/demos.parquet").read_bytes()).hexdigest()
    assert written == _locked_md5("data/demos/demos.parquet"), restriction


def test_the_stand_in_cpu_moves_numpys_results_and_exact_math_stays_within_ulps_of_numpy():
    import numpy as np
    from last_bits import DISPATCHED, OneUlpUp

    from oodil.envs import exact_math

    x = np.linspace(-3.0, 3.0, 101)
    assert "arctan2" in DISPATCHED and "sin" in DISPATCHED
    assert (OneUlpUp(np.sin)(x) != np.sin(x)).all()
    for name in ("sin", "cos", "arctan"):
        np.testing.assert_allclose(getattr(exact_math, name)(x), getattr(np, name)(x),
                                   rtol=0, atol=4e-16)
    np.testing.assert_allclose(exact_math.arctan2(x, x[::-1]), np.arctan2(x, x[::-1]), atol=1e-15)
