"""sin, cos, arctan, arctan2 and hypot of float64 arrays from IEEE-exact operations only.

numpy picks its float64 ``sin``/``cos`` (X86_V2, X86_V3, X86_V4) and ``tan``/``arctan``/
``arctan2`` (X86_V2 libm or X86_V4 SVML) by the CPU it runs on, and the variants differ in the
last bits, so a simulation written with them gives other states on another CPU
(docs/benchmarks.md, "The same bytes on every CPU"). These use only +, −, ×, ÷, sqrt, floor
and comparisons, which IEEE 754 rounds the same way on every CPU and SIMD width: fdlibm's
kernels (within 3 ulp of numpy's sin/cos and 1 ulp of its arctan for |x| ≤ 10), not correctly
rounded, but the same bytes everywhere. A simulator's steps call them in place of numpy's.
"""

from __future__ import annotations

import numpy as np

_PIO2_HI = 1.57079632673412561417e00  # π/2 in three parts (fdlibm's Cody–Waite split)
_PIO2_MID = 6.07710050650619224932e-11
_PIO2_LO = 2.02226624879595063154e-21
_TWO_OVER_PI = 6.36619772367581382433e-01
_SIN = (-1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04,
        2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10)
_COS = (4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05,
        -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11)
_ATAN = (3.33333333333329318027e-01, -1.99999999998764832476e-01, 1.42857142725034663711e-01,
         -1.11111104054623557880e-01, 9.09088713343650656196e-02, -7.69187620504482999495e-02,
         6.66107313738753120669e-02, -5.83357013379057348645e-02, 4.97687799461593236017e-02,
         -3.65315727442169155270e-02, 1.62858201153657823623e-02)
_ATAN_HI = (4.63647609000806093515e-01, 7.85398163397448278999e-01, 9.82793723247329054082e-01,
            1.57079632679489655800e00)  # atan(0.5), atan(1), atan(1.5), atan(inf)
_ATAN_LO = (2.26987774529616870924e-17, 3.06161699786838301793e-17, 1.39033110312309984516e-17,
            6.12323399573676603587e-17)
PI = 3.14159265358979311600e00


_ATAN_BANDS = np.array([0.4375, 0.6875, 1.1875, 2.4375])
_ATAN_CENTRE = np.array([0.0, 0.5, 1.0, 1.5, 0.0])  # band -1 (no reduction), 0, 1, 2; 3: -1/x
_ATAN_HI_OF = np.array([0.0, *_ATAN_HI])
_ATAN_LO_OF = np.array([0.0, *_ATAN_LO])


def _poly(z: np.ndarray, coefficients: tuple[float, ...]) -> np.ndarray:
    """c0 + z (c1 + z (c2 + ...)), Horner's rule."""
    out = z * coefficients[-1] + coefficients[-2]
    for c in coefficients[-3::-1]:
        out = out * z + c
    return out


def sincos(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(sin x, cos x): x = k π/2 + r with |r| ≲ π/4 (Cody–Waite), fdlibm's kernels on r, then
    the quadrant k mod 4 swaps and signs them (exactly: a swap and a product with ±1)."""
    x = np.asarray(x, dtype=np.float64)
    k = np.floor(x * _TWO_OVER_PI + 0.5)
    r = ((x - k * _PIO2_HI) - k * _PIO2_MID) - k * _PIO2_LO
    z = r * r
    s = r + r * z * _poly(z, _SIN)
    c = (1.0 - 0.5 * z) + z * z * _poly(z, _COS)
    quadrant = k.astype(np.int64) & 3
    swap = (quadrant & 1).astype(bool)
    sign = 1.0 - 2.0 * (quadrant >> 1)
    return np.where(swap, c, s) * sign, np.where(swap, -s, c) * sign


def sin(x: np.ndarray) -> np.ndarray:
    return sincos(x)[0]


def cos(x: np.ndarray) -> np.ndarray:
    return sincos(x)[1]


def arctan(x: np.ndarray) -> np.ndarray:
    """fdlibm's atan: |x| reduced against 0.5, 1, 1.5 (t = (|x| - c) / (1 + c |x|)) or ∞
    (t = -1/|x|), then atan(c) + an odd polynomial in t."""
    x = np.asarray(x, dtype=np.float64)
    a = np.abs(x)
    band = np.searchsorted(_ATAN_BANDS, a, side="right")  # 0: no reduction, ..., 4: ∞
    centre = _ATAN_CENTRE[band]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(band == 4, -1.0 / a, (a - centre) / (1.0 + centre * a))
    z = t * t
    w = z * z
    tail = t * (z * _poly(w, _ATAN[0::2]) + w * _poly(w, _ATAN[1::2]))
    out = _ATAN_HI_OF[band] - ((tail - _ATAN_LO_OF[band]) - t)
    return np.where(x < 0, -out, out)
def arctan2(y: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The angle of (x, y) in (-π, π]; (0, 0) gives 0."""
    y, x = np.broadcast_arrays(np.asarray(y, dtype=np.float64), np.asarray(x, dtype=np.float64))
    with np.errstate(divide="ignore", invalid="ignore"):
        base = arctan(np.where(x != 0, y / np.where(x != 0, x, 1.0), 0.0))
    half = np.where(y < 0, -PI / 2, PI / 2)
    turned = np.where(y < 0, base - PI, base + PI)
    return np.select([x > 0, x < 0, y != 0], [base, turned, half], 0.0)


def hypot(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    return np.sqrt(x * x + y * y)
