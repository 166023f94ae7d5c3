"""The nonlinear surge-sway-yaw model of eq. (8) in Lee, Kwon & Joh (2004), cited there from [11].

State (arrays of shape (N,), one entry per scenario), internal units nm, min, rad:
    north_nm, east_nm   position of the centre of gravity
    psi_rad             heading, clockwise from north
    r_rad_per_min       yaw rate, + = turning to starboard
    u_nm_per_min        surge (forward) speed
    v_nm_per_min        sway speed, + = to starboard
Input: rudder angle delta_rad, + = starboard rudder (turns the ship to starboard).

    dn/dt   = u cos psi - v sin psi
    de/dt   = u sin psi + v cos psi
    dpsi/dt = r
    dr/dt   = -a r - b r^3 + c delta
    du/dt   = -f u - W r^2 + S
    dv/dt   = -g1 r - d_v v - g2 v^3        (reconstructed, see below)

Parameters (paper, Section 5): a = 1.084 /min, b = 0.62 min, c = 3.553 /min, f = 0.86 /min,
W = 0.067 nm/rad^2, S = 0.215 nm/min^2 (thrust; here set from the service speed: S = f u0),
g1 = -0.0375 nm/min, g2 = 0 (units not given; we take min/nm^2 so g2 v^3 is nm/min^2).

The sway line is garbled in the extracted text ("v = - g1 u - g2 v13"). Its only dimensionally
consistent reading with g1 in nm/min is a yaw-rate coupling -g1 r (nm/min x rad/min). With
g2 = 0 the published terms alone have no sway damping, so sway would grow without bound in a
steady turn; we add linear damping d_v v with d_v = f (the surge damping) unless a scenario sets
`sway_damping_per_min`. In a hard-over turn this gives a steady sway of -g1 r / f ~ 0.05 nm/min
against a surge of ~0.15 nm/min. The paper's sign (-g1 with g1 < 0) is kept: it puts the drift
inward of the turn; the magnitude is small and the guidance only sees the resulting track.

Integration: classical fourth-order Runge-Kutta with the rudder held over the step (the rudder
actuator is rate-limited between steps by the controller module). Fixed step: the inner-loop
step (guidance step / 10 by default).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Lee2004Params:
    """Per-scenario parameters, each an array of shape (N,) (or a scalar, broadcast)."""

    a_per_min: np.ndarray
    b_min: np.ndarray
    c_per_min: np.ndarray
    f_per_min: np.ndarray
    w_nm_per_rad2: np.ndarray
    thrust_nm_per_min2: np.ndarray
    g1_nm_per_min: np.ndarray
    g2_min_per_nm2: np.ndarray
    sway_damping_per_min: np.ndarray

    @staticmethod
    def thrust_for_speed(speed_nm_per_min, f_per_min):
        """The thrust S that makes `speed` the steady straight-line surge speed (S / f)."""
        return np.asarray(f_per_min) * np.asarray(speed_nm_per_min)


# Rows of the stacked state array (6, N).
NORTH, EAST, PSI, YAW_RATE, SURGE, SWAY = range(6)
STATE_SIZE = 6


def derivatives(x: np.ndarray, delta_rad: np.ndarray, p: Lee2004Params) -> np.ndarray:
    """d/dt of the stacked state x (6, N)."""
    _, _, psi, r, u, v = x
    cos_psi = np.cos(psi)
    sin_psi = np.sin(psi)
    return np.stack([
        u * cos_psi - v * sin_psi,
        u * sin_psi + v * cos_psi,
        r,
        # Products, not `**`: numpy's power calls pow(), about 50x slower for small exponents.
        -p.a_per_min * r - p.b_min * (r * r * r) + p.c_per_min * delta_rad,
        -p.f_per_min * u - p.w_nm_per_rad2 * (r * r) + p.thrust_nm_per_min2,
        -p.g1_nm_per_min * r - p.sway_damping_per_min * v - p.g2_min_per_nm2 * (v * v * v),
    ])


def rk4_step(x: np.ndarray, delta_rad: np.ndarray, p: Lee2004Params, dt_min: float) -> np.ndarray:
    """One fixed RK4 step of length dt_min for the stacked state (6, N)."""
    k1 = derivatives(x, delta_rad, p)
    k2 = derivatives(x + 0.5 * dt_min * k1, delta_rad, p)
    k3 = derivatives(x + 0.5 * dt_min * k2, delta_rad, p)
    k4 = derivatives(x + dt_min * k3, delta_rad, p)
    return x + (dt_min / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)


def steady_turn(delta_rad: float, p: Lee2004Params) -> tuple[float, float, float]:
    """Analytic steady state for a constant rudder: (r rad/min, u nm/min, v nm/min).

    Solves a r + b r^3 = c delta (monotone in r, so bisection is exact enough), then the
    surge and sway balances; used by the tests to check the integrator.
    """
    a, b, c = float(p.a_per_min), float(p.b_min), float(p.c_per_min)
    target = c * delta_rad
    lo, hi = -abs(target) / a - 1.0, abs(target) / a + 1.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if a * mid + b * mid ** 3 < target:
            lo = mid
        else:
            hi = mid
    r = 0.5 * (lo + hi)
    u = (float(p.thrust_nm_per_min2) - float(p.w_nm_per_rad2) * r * r) / float(p.f_per_min)
    # -g1 r - d v - g2 v^3 = 0: with g2 >= 0 the left side falls monotonically in v.
    g1, d, g2 = float(p.g1_nm_per_min), float(p.sway_damping_per_min), float(p.g2_min_per_nm2)
    lo, hi = -10.0, 10.0
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if -g1 * r - d * mid - g2 * mid ** 3 > 0:
            lo = mid
        else:
            hi = mid
    return r, u, 0.5 * (lo + hi)
