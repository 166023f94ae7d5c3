"""The compiled conversions of the recorder's samples (imported on first use: it imports numba).

`Recorder.trajectory` hands out (N, n_steps) series made from the (n_steps, N) samples it kept,
most of them converted to degrees or knots. In numpy that is a transposed copy, then each
conversion's pass over a new array; and compass degrees (`mvff.units.compass_deg`) take three
(degrees, the float remainder, the fold of 360 to 0): about half of `Recorder.trajectory`'s time,
mostly the remainder. Here each series is read once and written once, in its run-major place.

The bits are numpy's (tests/mvff/sim/test_recorder_kernels.py checks them on edge cases):
- a scale is one IEEE multiply, as `np.degrees` (x * (180 / pi)) and `nm_per_min_to_kn` are;
- Python's float `%`, which numba compiles, is numpy's remainder (fmod, then the divisor's
  sign, a zero result +0.0); inside [0, 360) it is the value itself (fmod is exact), so it is
  computed only outside, plus 0.0 so that -0.0 becomes +0.0 as numpy's remainder makes it.
No transcendental function is computed here: numpy's own (SVML's on CPUs with AVX-512) can be an
ulp from the C library's that numba calls, so the targets' arctan2 stays numpy's. Unlike
numpy's, these loops raise no floating-point warning for an infinite value; the values agree.

Module-level functions, so numba caches the machine code on disk (`cache=True`).
"""

from __future__ import annotations

import numba

# Rows of the output written per pass over a block of steps: the reads of one block (a few
# hundred KB of samples) stay in cache while each row of it is written.
_BLOCK = 64


@numba.njit(cache=True, nogil=True, inline="always")
def _compass(d):
    if d >= 0.0 and d < 360.0:
        return d + 0.0
    r = d % 360.0
    # A tiny negative angle modulo 360 rounds to exactly 360.0 (mvff.units.compass_deg).
    return 0.0 if r >= 360.0 else r


@numba.njit(cache=True, nogil=True)
def run_major(step_major, scale, compass, out):
    """out[n, t] = step_major[t, n] * scale, for (T, K) samples into a (K, T) array; in compass
    degrees when `compass` (radians, scale 180 / pi)."""
    n_steps, n = step_major.shape
    for t0 in range(0, n_steps, _BLOCK):
        t1 = min(t0 + _BLOCK, n_steps)
        for i in range(n):
            for t in range(t0, t1):
                value = step_major[t, i] * scale
                out[i, t] = _compass(value) if compass else value
    return out


@numba.njit(cache=True, nogil=True)
def course_run_major(angle, speed, scale, out):
    """out[n, t] = compass degrees of angle[t, n] * scale where speed[t, n] > 0, else 0: a
    target's course over ground from its (T, K) velocity angles (numpy's arctan2) and speeds."""
    n_steps, n = angle.shape
    for t0 in range(0, n_steps, _BLOCK):
        t1 = min(t0 + _BLOCK, n_steps)
        for i in range(n):
            for t in range(t0, t1):
                out[i, t] = _compass(angle[t, i] * scale) if speed[t, i] > 0.0 else 0.0
    return out
