"""The compiled form of MVFF's track keeping (imported on first use: it imports numba).

Module-level functions, so numba caches the machine code on disk (`cache=True`). What the kernel
takes, and why its bits equal the numpy form's (`mvff.guidance.track_keeping.track_keeping_heading`),
is in that module's `track_keeping_heading_compiled`.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, nogil=True, inline="always")
def _one_input_sugeno(x, header, fast, table):
    """A one-input Sugeno controller at x as `mvff.fuzzy._loop.sugeno_loop` evaluates it: x
    clipped to the domain, each term's membership in `Partition.rows`' fast form, the weighted
    average of the firing terms in term order (the padding inputs' membership is exactly 1, so
    each rule's strength is its own term's membership under either t-norm); NaN for NaN."""
    if x != x:
        return np.nan
    n_terms, stride, lo, hi = int(header[0]), int(header[1]), header[2], header[3]
    if x < lo:
        x = lo
    if x > hi:
        x = hi
    num = 0.0
    den = 0.0
    for i in range(n_terms):
        m = min(max(min((fast[2, i] - x) * fast[3, i], (x - fast[0, i]) * fast[1, i]), 0.0), 1.0)
        if m > 0.0:
            num += m * table[i * stride]
            den += m
    return (num + 0.0) / den


@numba.njit(cache=True, nogil=True, error_model="numpy")
def track_keeping_kernel(to_wp, dist_wp, direction, cross, mode_number, mode_max, safe_width,
                         a_header, a_fast, a_table, b_header, b_fast, b_table, vec, e_a, escape):
    """Eq. (3)'s weighted sum `vec`, the unit vector to the waypoint `e_a` (n, 2) and the escape
    flag (n,) of every row, from the vector to the waypoint and its length (numpy's hypot, taken
    by the caller: on CPUs with AVX-512 numpy's transcendental functions are not the C
    library's, so they stay numpy's, and the loop does arithmetic alone)."""
    for j in range(escape.size):
        d_wp = dist_wp[j]
        norm = d_wp if d_wp > 0.0 else 1.0
        ea_n = to_wp[j, 0] / norm
        ea_e = to_wp[j, 1] / norm
        c = cross[j]
        # -np.sign(cross): np.sign gives +0.0 for either zero (so -0.0 here), NaN for NaN.
        s = -1.0 if c > 0.0 else (1.0 if c < 0.0 else (-0.0 if c == 0.0 else -c))
        ep_n = s * -direction[j, 1]
        ep_e = s * direction[j, 0]
        d = abs(c)
        out = d > safe_width[j]
        escape[j] = out
        if out:
            wa = 0.0
            wp = 1.0
        else:
            frac = d / safe_width[j]
            # np.minimum(frac, 1.0): NaN stays NaN.
            if frac > 1.0:
                frac = 1.0
            wa = mode_number[j] * _one_input_sugeno(frac, a_header, a_fast, a_table)
            wp = (mode_max[j] - mode_number[j]) * _one_input_sugeno(frac, b_header, b_fast, b_table)
        vec[j, 0] = wa * ea_n + wp * ep_n
        vec[j, 1] = wa * ea_e + wp * ep_e
        e_a[j, 0] = ea_n
        e_a[j, 1] = ea_e
    return vec
