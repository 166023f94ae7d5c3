"""The recorder: every guidance-step sample of a batch, and the Trajectory made of them."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from mvff.ships.lee2004 import EAST, NORTH, PSI, SURGE, SWAY, YAW_RATE
from mvff.sim.batch import ScenarioBatch
from mvff.sim.groups import Commands
from mvff.sim.trajectory import GuidanceMode, Trajectory
from mvff.units import MINUTES_PER_HOUR

__all__ = ["PSI_CA", "PSI_TK", "Recorder"]


PSI_TK = "psi_tk_rad"   # diagnostics recorded in the trajectory's own psi_tk / psi_ca columns
PSI_CA = "psi_ca_rad"


class Recorder:
    """Every guidance-step sample of a batch, and the Trajectory made of them.

    Samples are kept step-major, (n_steps, N) and (n_steps, N, M), so that each step writes
    contiguous rows instead of one strided column per series (6x less CPU over a 1,000-encounter
    campaign, docs/benchmarks.md); `trajectory` hands them out as C-contiguous (N, n_steps) and
    (N, M, n_steps) copies, the layout the Trajectory has always had, with the same values."""

    def __init__(self, n: int, m: int, n_steps: int):
        self.shape = (n_steps, n)
        self.own = {name: np.zeros((n_steps, n)) for name in (
            "north", "east", "psi", "u", "v", "r", "rudder", "psi_d", "cross")}
        self.speed_cmd = np.full((n_steps, n), np.nan)
        self.diagnostics: dict[str, np.ndarray] = {}
        self.mode = np.zeros((n_steps, n), dtype=np.int8)
        self.leg = np.zeros((n_steps, n), dtype=np.int16)
        self.target = {name: np.zeros((n_steps, n, m)) for name in ("n", "e", "vn", "ve")}

    def sample(self, k: int, x: np.ndarray, delta: np.ndarray, commands: Commands, cross: np.ndarray,
               leg: np.ndarray, tgt_pos: np.ndarray, tgt_vel: np.ndarray) -> None:
        own = self.own
        own["north"][k], own["east"][k], own["psi"][k] = x[NORTH], x[EAST], x[PSI]
        own["u"][k], own["v"][k], own["r"][k] = x[SURGE], x[SWAY], x[YAW_RATE]
        own["rudder"][k], own["psi_d"][k], own["cross"][k] = delta, commands.psi_d, cross
        self.speed_cmd[k] = commands.speed
        for name, values in commands.diagnostics.items():
            if name not in self.diagnostics:
                self.diagnostics[name] = np.full(self.shape, np.nan)
            self.diagnostics[name][k] = values
        self.mode[k], self.leg[k] = commands.mode, leg
        self.targets(k, tgt_pos, tgt_vel)

    def targets(self, k: int, tgt_pos: np.ndarray, tgt_vel: np.ndarray) -> None:
        tg = self.target
        tg["n"][k], tg["e"][k] = tgt_pos[..., 0], tgt_pos[..., 1]
        tg["vn"][k], tg["ve"][k] = tgt_vel[..., 0], tgt_vel[..., 1]

    def hold_after(self, k: int) -> None:
        """Every run has ended at step k: own ships stay as they are from k + 1 on."""
        for series in (*self.own.values(), self.speed_cmd, *self.diagnostics.values()):
            series[k + 1:] = series[k]
        self.mode[k + 1:] = GuidanceMode.FINISHED
        self.leg[k + 1:] = self.leg[k]

    def trajectory(self, batch: ScenarioBatch, t_grid: np.ndarray, goal_time: np.ndarray) -> Trajectory:
        # The own-ship and target series are released once written run-major (the recorder is
        # done), so the peak holds one extra series, not a second copy of all of them. The
        # conversions are made in the same pass as the transposition (mvff.sim._recorder_kernels:
        # numpy's bits in about half this method's former time).
        own, tg = self.own, self.target
        psi_tk, psi_ca = self.diagnostics.pop(PSI_TK, None), self.diagnostics.pop(PSI_CA, None)
        heading = _compass(own.pop("psi"))
        psi_d = _compass(own.pop("psi_d"))
        # A diagnostic no navigator of the batch reports is NaN, an array of its own per field.
        psi_tk = np.full(self.shape[::-1], np.nan) if psi_tk is None else _compass(psi_tk)
        psi_ca = np.full(self.shape[::-1], np.nan) if psi_ca is None else _scaled(psi_ca, _DEG_PER_RAD)
        surge, sway = _scaled(own.pop("u"), MINUTES_PER_HOUR), _scaled(own.pop("v"), MINUTES_PER_HOUR)
        yaw_rate, rudder = _scaled(own.pop("r"), _DEG_PER_RAD), _scaled(own.pop("rudder"), _DEG_PER_RAD)
        speed_cmd = _scaled(self.speed_cmd, MINUTES_PER_HOUR)
        vn, ve = tg.pop("vn"), tg.pop("ve")
        speed = np.hypot(vn, ve)
        # numpy's arctan2, not the kernel's: on CPUs with AVX-512 numpy takes SVML's, a few ulp
        # from the C library's that numba calls.
        course = _course(np.arctan2(ve, vn), speed)
        del vn, ve
        target_speed = _scaled(speed, MINUTES_PER_HOUR)
        del speed
        own, tg, diagnostics = _run_major_all(own), _run_major_all(tg), _run_major_all(self.diagnostics)
        return Trajectory(
            scenarios=batch.scenarios,
            t_min=t_grid,
            own_north_nm=own["north"],
            own_east_nm=own["east"],
            own_heading_deg=heading,
            own_surge_kn=surge,
            own_sway_kn=sway,
            own_yaw_rate_deg_per_min=yaw_rate,
            rudder_deg=rudder,
            psi_tk_deg=psi_tk,
            psi_ca_deg=psi_ca,
            psi_d_deg=psi_d,
            mode=_run_major(self.mode),
            leg_index=_run_major(self.leg),
            cross_track_nm=own["cross"],
            target_north_nm=tg["n"],
            target_east_nm=tg["e"],
            target_course_deg=course,
            target_speed_kn=target_speed,
            target_present=batch.obstacles.present.copy(),
            goal_reached=~np.isnan(goal_time),
            goal_time_min=goal_time,
            speed_cmd_kn=speed_cmd,
            diagnostics=diagnostics,
        )


# np.degrees multiplies by this constant (180 / pi); nm_per_min_to_kn by MINUTES_PER_HOUR.
_DEG_PER_RAD = 180.0 / np.pi


def _run_major(step_major: np.ndarray) -> np.ndarray:
    """(n_steps, N[, M]) samples as a C-contiguous (N[, M], n_steps) array."""
    return np.ascontiguousarray(np.moveaxis(step_major, 0, -1))


def _run_major_all(series: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """`_run_major` of every series, emptying `series` as it goes."""
    return {name: _run_major(series.pop(name)) for name in list(series)}


def _into_run_major(kernel, *step_major: np.ndarray, args: tuple) -> np.ndarray:
    """kernel(*(n_steps, K) views of the samples, *args, out (K, n_steps)), shaped as `_run_major`."""
    first = step_major[0]
    n_steps = first.shape[0]
    if first.size == 0:
        return np.empty(first.shape[1:] + (n_steps,))
    out = np.empty((first.size // n_steps, n_steps))
    kernel(*(np.ascontiguousarray(a).reshape(n_steps, -1) for a in step_major), *args, out)
    return out.reshape(first.shape[1:] + (n_steps,))


def _scaled(step_major: np.ndarray, scale: float) -> np.ndarray:
    """`_run_major(step_major) * scale` (np.degrees, nm_per_min_to_kn), the same bits."""
    return _into_run_major(_kernels().run_major, step_major, args=(scale, False))


def _compass(step_major_rad: np.ndarray) -> np.ndarray:
    """`compass_deg(_run_major(step_major_rad))`, the same bits."""
    return _into_run_major(_kernels().run_major, step_major_rad, args=(_DEG_PER_RAD, True))


def _course(angle_rad: np.ndarray, speed: np.ndarray) -> np.ndarray:
    """`where(speed > 0, compass_deg(angle_rad), 0)` run-major, the same bits."""
    return _into_run_major(_kernels().course_run_major, angle_rad, speed, args=(_DEG_PER_RAD,))


@lru_cache(maxsize=1)
def _kernels():
    from mvff.sim import _recorder_kernels
    return _recorder_kernels
