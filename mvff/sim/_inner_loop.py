"""The compiled form of the simulator's inner loop (imported on first use: it imports numba).

Module-level functions, so numba caches the machine code on disk (`cache=True`). See
mvff/sim/inner_loop.py for what it computes and why its bits equal the numpy form's.
"""

from __future__ import annotations

import math

import numba
import numpy as np

_TWO_PI = 2.0 * np.pi


@numba.njit(cache=True, nogil=True)
def _derivatives(psi, r, u, v, delta, a, b, c, f, w, thrust, g1, g2, damping):
    cos_psi = math.cos(psi)
    sin_psi = math.sin(psi)
    return (u * cos_psi - v * sin_psi,
            u * sin_psi + v * cos_psi,
            r,
            -a * r - b * (r * r * r) + c * delta,
            -f * u - w * (r * r) + thrust,
            -g1 * r - damping * v - g2 * (v * v * v))


@numba.njit(cache=True, nogil=True)
def inner_loop(cols, x, delta, integral, target, a, b, c, f, w, thrust, g1, g2, damping,
               kp, ki, kd, angle, rate, dt, steps):
    """`steps` inner steps of the columns `cols` of x (6, n), in place: the course controller
    (`CourseController.step`), then one RK4 step of eq. (8) (`lee2004.rk4_step`). The per-run
    arrays are (n,), read at those columns; the other columns are not touched."""
    half = 0.5 * dt
    sixth = dt / 6.0
    for j in cols:
        n0, e0, psi0, r0, u0, v0 = x[0, j], x[1, j], x[2, j], x[3, j], x[4, j], x[5, j]
        d, integ = delta[j], integral[j]
        aj, bj, cj, fj, wj, sj = a[j], b[j], c[j], f[j], w[j], thrust[j]
        g1j, g2j, dj = g1[j], g2[j], damping[j]
        for _ in range(steps):
            error = (target[j] - psi0 + np.pi) % _TWO_PI - np.pi
            cmd = kp[j] * error + ki[j] * integ - kd[j] * r0
            max_change = rate[j] * dt
            # np.clip(v, lo, hi) is max(v, lo) then min(.., hi).
            change = min(max(cmd - d, -max_change), max_change)
            new_d = min(max(d + change, -angle[j]), angle[j])
            saturated = (abs(cmd) >= angle[j]) and (np.sign(cmd) == np.sign(error))
            if not saturated:
                integ = integ + error * dt
            d = new_d
            k1 = _derivatives(psi0, r0, u0, v0, d, aj, bj, cj, fj, wj, sj, g1j, g2j, dj)
            k2 = _derivatives(psi0 + half * k1[2], r0 + half * k1[3], u0 + half * k1[4], v0 + half * k1[5],
                              d, aj, bj, cj, fj, wj, sj, g1j, g2j, dj)
            k3 = _derivatives(psi0 + half * k2[2], r0 + half * k2[3], u0 + half * k2[4], v0 + half * k2[5],
                              d, aj, bj, cj, fj, wj, sj, g1j, g2j, dj)
            k4 = _derivatives(psi0 + dt * k3[2], r0 + dt * k3[3], u0 + dt * k3[4], v0 + dt * k3[5],
                              d, aj, bj, cj, fj, wj, sj, g1j, g2j, dj)
            n0 = n0 + sixth * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0])
            e0 = e0 + sixth * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1])
            psi0 = psi0 + sixth * (k1[2] + 2.0 * k2[2] + 2.0 * k3[2] + k4[2])
            r0 = r0 + sixth * (k1[3] + 2.0 * k2[3] + 2.0 * k3[3] + k4[3])
            u0 = u0 + sixth * (k1[4] + 2.0 * k2[4] + 2.0 * k3[4] + k4[4])
            v0 = v0 + sixth * (k1[5] + 2.0 * k2[5] + 2.0 * k3[5] + k4[5])
        x[0, j], x[1, j], x[2, j], x[3, j], x[4, j], x[5, j] = n0, e0, psi0, r0, u0, v0
        delta[j], integral[j] = d, integ
