"""Run a script as another CPU would: numpy's float64 functions whose result depends on the CPU
(the ones with an X86_V4 variant: SVML on AVX-512 machines, libm or numpy's own elsewhere) give
a result one ulp away from this machine's. ``python last_bits.py SCRIPT [ARGS]``."""

from __future__ import annotations

import runpy
import sys

import numpy as np

# float64 functions with CPU-dependent variants (np.lib.introspect.opt_func_info), exact ones
# (comparisons, min/max, abs, frexp/ldexp) left out
DISPATCHED = ("arccos", "arccosh", "arcsin", "arcsinh", "arctan", "arctan2", "arctanh", "cbrt",
              "cos", "cosh", "exp", "exp2", "expm1", "log", "log10", "log1p", "log2", "power",
              "sin", "sinh", "tan", "tanh", "hypot")


class OneUlpUp:
    """A ufunc whose float64 results are one ulp higher (its other attributes unchanged)."""

    def __init__(self, ufunc: np.ufunc) -> None:
        self.ufunc = ufunc

    def __call__(self, *args, **kwargs):
        out = self.ufunc(*args, **kwargs)
        if isinstance(out, np.ndarray | np.floating) and np.asarray(out).dtype == np.float64:
            return np.nextafter(out, np.inf)
        return out

    def __getattr__(self, name: str):
        return getattr(self.ufunc, name)


if __name__ == "__main__":
    for name in DISPATCHED:
        setattr(np, name, OneUlpUp(getattr(np, name)))
    script, *args = sys.argv[1:]
    sys.argv = [script, *args]
    runpy.run_path(script, run_name="__main__")
