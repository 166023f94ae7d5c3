"""The recorder: every guidance-step sample of a batch, and the Trajectory made of them."""

from __future__ import annotations

import numpy as np

from mvff.ships.lee2004 import EAST, NORTH, PSI, SURGE, SWAY, YAW_RATE
from mvff.sim.batch import ScenarioBatch
from mvff.sim.groups import Commands
from mvff.sim.trajectory import GuidanceMode, Trajectory
from mvff.units import compass_deg, nm_per_min_to_kn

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
        # Each step-major series is released once copied (the recorder is done), so the peak
        # holds one extra series, not a second copy of all of them.
        own, tg, diagnostics = (_run_major_all(self.own), _run_major_all(self.target),
                                _run_major_all(self.diagnostics))
        nan = np.full(self.shape[::-1], np.nan)
        psi_tk, psi_ca = diagnostics.pop(PSI_TK, nan), diagnostics.pop(PSI_CA, nan)
        speed = np.hypot(tg["vn"], tg["ve"])
        return Trajectory(
            scenarios=batch.scenarios,
            t_min=t_grid,
            own_north_nm=own["north"],
            own_east_nm=own["east"],
            own_heading_deg=compass_deg(own["psi"]),
            own_surge_kn=nm_per_min_to_kn(own["u"]),
            own_sway_kn=nm_per_min_to_kn(own["v"]),
            own_yaw_rate_deg_per_min=np.degrees(own["r"]),
            rudder_deg=np.degrees(own["rudder"]),
            psi_tk_deg=compass_deg(psi_tk),
            psi_ca_deg=np.degrees(psi_ca),
            psi_d_deg=compass_deg(own["psi_d"]),
            mode=_run_major(self.mode),
            leg_index=_run_major(self.leg),
            cross_track_nm=own["cross"],
            target_north_nm=tg["n"],
            target_east_nm=tg["e"],
            target_course_deg=np.where(speed > 0, compass_deg(np.arctan2(tg["ve"], tg["vn"])), 0.0),
            target_speed_kn=nm_per_min_to_kn(speed),
            target_present=batch.obstacles.present.copy(),
            goal_reached=~np.isnan(goal_time),
            goal_time_min=goal_time,
            speed_cmd_kn=nm_per_min_to_kn(_run_major(self.speed_cmd)),
            diagnostics=diagnostics,
        )


def _run_major(step_major: np.ndarray) -> np.ndarray:
    """(n_steps, N[, M]) samples as a C-contiguous (N[, M], n_steps) array."""
    return np.ascontiguousarray(np.moveaxis(step_major, 0, -1))


def _run_major_all(series: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """`_run_major` of every series, emptying `series` as it goes."""
    return {name: _run_major(series.pop(name)) for name in list(series)}
