"""The compiled loop of `mvff.fuzzy.compiled` (imported on first use: it imports numba).

Module-level functions, so numba can cache the machine code on disk (`cache=True`).
"""

from __future__ import annotations

import numba
import numpy as np


# Ties of +0.0 and -0.0: numba's min(a, b) and max(a, b) return a, numpy's minimum(a, b) returns
# b and its clip keeps x; the arguments are ordered to give numpy's zero, though no result depends
# on it. Both builtins compile to branch-free min/max instructions (faster than a conditional
# expression here, by about a third).


@numba.njit(cache=True, nogil=True)
def _t_norm(p, q, product):
    if product:
        return p * q
    return min(q, p)


@numba.njit(cache=True, nogil=True)
def _memberships(x, lo, hi, a, rise, d, fall, first_term, n_terms, mu):
    """mu[k] of every term at x in `Partition.rows`' fast form; returns the (first, last) firing
    term, (n_terms, -1) when none fires."""
    if x < lo:
        x = lo
    if x > hi:
        x = hi
    first, last = n_terms, -1
    for k in range(n_terms):
        t = first_term + k
        up = (x - a[t]) * rise[t]
        down = (d[t] - x) * fall[t]
        m = min(max(min(down, up), 0.0), 1.0)
        mu[k] = m
        if m > 0.0:
            if first > k:
                first = k
            last = k
    return first, last


@numba.njit(cache=True, nogil=True, error_model="numpy")
def sugeno_loop(x0, x1, x2, x3, lo, hi, a, rise, d, fall, n_terms, offsets, strides, table, product, out):
    """Weighted average of the firing corner rules per input; the tree t(t(m0, m1), t(m2, m3))."""
    width = 1
    for k in range(4):
        width = max(width, n_terms[k])
    m0, m1, m2, m3 = np.empty(width), np.empty(width), np.empty(width), np.empty(width)
    s0, s1, s2, s3 = strides[0], strides[1], strides[2], strides[3]
    for j in range(out.size):
        if x0[j] != x0[j] or x1[j] != x1[j] or x2[j] != x2[j] or x3[j] != x3[j]:
            out[j] = np.nan
            continue
        f0, l0 = _memberships(x0[j], lo[0], hi[0], a, rise, d, fall, offsets[0], n_terms[0], m0)
        f1, l1 = _memberships(x1[j], lo[1], hi[1], a, rise, d, fall, offsets[1], n_terms[1], m1)
        f2, l2 = _memberships(x2[j], lo[2], hi[2], a, rise, d, fall, offsets[2], n_terms[2], m2)
        f3, l3 = _memberships(x3[j], lo[3], hi[3], a, rise, d, fall, offsets[3], n_terms[3], m3)
        num = 0.0
        den = 0.0
        for i0 in range(f0, l0 + 1):
            for i1 in range(f1, l1 + 1):
                p = _t_norm(m0[i0], m1[i1], product)
                base = i0 * s0 + i1 * s1
                for i2 in range(f2, l2 + 1):
                    row = base + i2 * s2
                    for i3 in range(f3, l3 + 1):
                        s = _t_norm(p, _t_norm(m2[i2], m3[i3], product), product)
                        num += s * table[row + i3 * s3]
                        den += s
        out[j] = (num + 0.0) / den
    return out
