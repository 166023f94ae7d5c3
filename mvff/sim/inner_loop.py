"""The inner loop of Fig. 4/8: the course controller and the ship model, `inner_steps` times per
guidance step, for the runs of a batch still going.

Two forms compute the same bits:
- `advance_numpy`: array operations over the batch, the controller's `CourseController.step` and
  the ship model's `lee2004.rk4_step` (the documented, pure dynamics);
- `advance`: one compiled loop per run (mvff/sim/_inner_loop.py, numba), in new arrays; the
  simulator calls its in-place form, `advance_in_place`, on the live columns of the batch's own
  arrays. Profiles put about half of a simulation's time in the numpy form's RK4 (four
  derivative evaluations, each a stack of six (N,) arrays, per inner step); the compiled loop
  keeps a run's state in registers over all inner steps.
The compiled loop does the same floating-point operations in the same order (no fused
multiply-add, np.clip as max-then-min, Python's float modulo, which numpy's remainder also
follows), and calls the C library's cos and sin, which numpy's float64 cos and sin agree with
where tests/mvff/sim/test_inner_loop.py checks them. The test compares both forms bit for bit on
random states and every packaged scenario's parameters; the regression replay and the nightly
baseline check it on whole runs.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from mvff.control.course import CourseController, RudderLimits
from mvff.ships.lee2004 import PSI, YAW_RATE, Lee2004Params, rk4_step
from mvff.sim.rows import read_only


def advance_numpy(x: np.ndarray, delta: np.ndarray, integral: np.ndarray, target: np.ndarray,
                  ship: Lee2004Params, controller: CourseController, rudder: RudderLimits,
                  dt_inner_min: float, steps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(state (6, n), rudder (n,), integral (n,)) after `steps` inner steps toward heading `target`."""
    for _ in range(steps):
        error = (target - x[PSI] + np.pi) % (2.0 * np.pi) - np.pi
        delta, integral = controller.step(error, x[YAW_RATE], delta, integral, rudder, dt_inner_min)
        x = rk4_step(x, delta, ship, dt_inner_min)
    return x, delta, integral


def advance(x: np.ndarray, delta: np.ndarray, integral: np.ndarray, target: np.ndarray,
            ship: Lee2004Params, controller: CourseController, rudder: RudderLimits,
            dt_inner_min: float, steps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """`advance_numpy`, compiled: the same results to the last bit, in new arrays."""
    n = x.shape[1]
    x = np.array(x, dtype=float, order="C")
    delta, integral = np.array(_column(delta, n)), np.array(_column(integral, n))
    _run_kernel(np.arange(n), x, delta, integral, target, ship, controller, rudder, dt_inner_min, steps)
    return x, delta, integral


def advance_in_place(x: np.ndarray, delta: np.ndarray, integral: np.ndarray, target: np.ndarray,
                     ship: Lee2004Params, controller: CourseController, rudder: RudderLimits,
                     dt_inner_min: float, steps: int, runs: np.ndarray) -> None:
    """`advance` of the columns `runs` of a batch's own arrays x (6, n), delta and integral (n,),
    in place; every per-run parameter is the batch's (n,) or a scalar. The same bits as
    `advance` of those columns, without gathering them and the 17 parameters of the runs still
    going into new arrays and writing them back at every guidance step."""
    n = x.shape[1]
    for name, a, shape in (("x", x, (6, n)), ("delta", delta, (n,)), ("integral", integral, (n,))):
        if type(a) is not np.ndarray or a.shape != shape or a.dtype != np.float64 or not a.flags.c_contiguous \
                or not a.flags.writeable:
            raise TypeError(f"advance_in_place: {name} must be a writeable C-contiguous float64 array of shape "
                            f"{shape}, got {type(a).__name__} {getattr(a, 'shape', None)} {getattr(a, 'dtype', None)}")
    runs = np.asarray(runs, dtype=np.intp)
    if runs.size and (runs.min() < 0 or runs.max() >= n):
        raise IndexError(f"advance_in_place: runs must index the batch's {n} columns, got {runs.min()}..{runs.max()}")
    _run_kernel(runs, x, delta, integral, target, ship, controller, rudder, dt_inner_min, steps)


def _column(v, n: int) -> np.ndarray:
    # A per-run parameter is mostly an (n,) float array already: a read-only view of it is
    # what broadcast_to would give, without its iterator (17 columns a guidance step).
    if type(v) is np.ndarray and v.shape == (n,) and v.dtype == np.float64 and v.flags.c_contiguous:
        return read_only(v)
    return np.ascontiguousarray(np.broadcast_to(np.asarray(v, dtype=float), (n,)))


def _run_kernel(cols: np.ndarray, x: np.ndarray, delta: np.ndarray, integral: np.ndarray, target,
                ship: Lee2004Params, controller: CourseController, rudder: RudderLimits,
                dt_inner_min: float, steps: int) -> None:
    """The compiled loop on the columns `cols` of x, delta and integral, in place."""
    n = x.shape[1]
    _kernel()(cols, x, delta, integral, _column(target, n),
              _column(ship.a_per_min, n), _column(ship.b_min, n), _column(ship.c_per_min, n),
              _column(ship.f_per_min, n), _column(ship.w_nm_per_rad2, n), _column(ship.thrust_nm_per_min2, n),
              _column(ship.g1_nm_per_min, n), _column(ship.g2_min_per_nm2, n), _column(ship.sway_damping_per_min, n),
              _column(controller.kp, n), _column(controller.ki_per_min, n), _column(controller.kd_min, n),
              _column(rudder.angle_rad, n), _column(rudder.rate_rad_per_min, n), float(dt_inner_min), int(steps))


@lru_cache(maxsize=1)
def _kernel():
    from mvff.sim._inner_loop import inner_loop
    return inner_loop
