"""A Recording as the Trajectory the oracles and metrics read, with no simulation.

The judging window is the span every ship covers (or the metadata's start_s / end_s, which every
ship must cover). Each ship is resampled onto one uniform grid of step dt_s by linear
interpolation: positions directly, course and speed over ground through their north and east
velocity components (so 359 -> 001 interpolates through 000), heading unwrapped. A gap between
two fixes longer than max_gap_s inside the window is an error: nothing is invented across it.

Own ship's state: heading = the recorded heading (course over ground where none is recorded),
surge = SOG cos(COG - heading), sway = SOG sin(COG - heading), so its velocity over ground is
exactly the recorded COG / SOG (mvff.units.body_to_ne_velocity), and the scenario has no current.
What a recording cannot provide is not invented: route and guidance fields (psi_*, cross-track)
are NaN, the mode is track keeping, the goal is never reached (harness.tracks.judge says which
oracles do not apply).
"""

from __future__ import annotations

import numpy as np

from harness.tracks.reader import RecordedShip, Recording
from harness.tracks.recorded import RECORDED_SPEC
from mvff.errors import InputError
from mvff.scenario import Scenario
from mvff.scenario_io import scenario_from_dict
from mvff.sim.trajectory import GuidanceMode, Trajectory

_MODE = GuidanceMode.TRACK_KEEPING


def window_s(rec: Recording) -> tuple[float, float]:
    start = max(s.t_s[0] for s in rec.ships.values())
    end = min(s.t_s[-1] for s in rec.ships.values())
    meta = rec.meta
    for name, value in (("start_s", meta.start_s), ("end_s", meta.end_s)):
        if value is not None:
            late = [s.ship_id for s in rec.ships.values() if not s.t_s[0] <= value <= s.t_s[-1]]
            if late:
                raise InputError(rec.source, name, f"a time every ship's track covers (ships {', '.join(late)[:200]} do not)",
                                 value)
    start = meta.start_s if meta.start_s is not None else start
    end = meta.end_s if meta.end_s is not None else end
    if not end > start:
        raise InputError(rec.source, "start_s/end_s" if meta.start_s is not None or meta.end_s is not None else "t_s",
                         "a judging window of positive length (the span every ship's track covers)",
                         f"{start:g} s to {end:g} s")
    return start, end


def step_s(rec: Recording) -> float:
    return rec.meta.dt_s if rec.meta.dt_s is not None else float(np.median(np.diff(rec.own.t_s)))


def _check_gaps(ship: RecordedShip, start: float, end: float, max_gap_s: float, source: str) -> None:
    t = ship.t_s
    inside = (t[1:] > start) & (t[:-1] < end)
    gap = np.diff(t) > max_gap_s
    bad = np.flatnonzero(inside & gap)
    if bad.size:
        k = bad[0]
        raise InputError(source, f"ship {ship.ship_id} between t = {t[k]:g} s and {t[k + 1]:g} s",
                         f"fixes at most max_gap_s = {max_gap_s:g} s apart inside the judging window",
                         f"a gap of {t[k + 1] - t[k]:g} s")


def _interp_angle(t: np.ndarray, ts: np.ndarray, deg: np.ndarray) -> np.ndarray:
    have = ~np.isnan(deg)
    if have.sum() < 2:
        return np.full(t.shape, np.nan) if not have.any() else np.full(t.shape, float(deg[have][0]))
    unwrapped = np.unwrap(deg[have], period=360.0)
    out = np.interp(t, ts[have], unwrapped) % 360.0
    # Heading recorded only at some fixes: NaN between fixes that have none on either side.
    if not have.all():
        near = np.interp(t, ts, have.astype(float)) >= 1.0
        out = np.where(near, out, np.nan)
    return out


def resample(ship: RecordedShip, t: np.ndarray) -> RecordedShip:
    """The ship on the grid t (the module's interpolation)."""
    rad = np.radians(ship.cog_deg)
    vn = np.interp(t, ship.t_s, ship.sog_kn * np.cos(rad))
    ve = np.interp(t, ship.t_s, ship.sog_kn * np.sin(rad))
    sog = np.hypot(vn, ve)
    cog = np.where(sog > 0.0, np.degrees(np.arctan2(ve, vn)) % 360.0, np.interp(t, ship.t_s, np.unwrap(ship.cog_deg, period=360.0)) % 360.0)
    rudder = (np.interp(t, ship.t_s, ship.rudder_deg) if not np.isnan(ship.rudder_deg).any()
              else np.full(t.shape, np.nan))
    return RecordedShip(ship.ship_id, t, np.interp(t, ship.t_s, ship.north_nm), np.interp(t, ship.t_s, ship.east_nm), cog, sog,
                     _interp_angle(t, ship.t_s, ship.heading_deg), rudder)


def grid_s(rec: Recording) -> np.ndarray:
    start, end = window_s(rec)
    dt = step_s(rec)
    n = int(np.floor((end - start) / dt + 1e-9))
    if n < 1:
        raise InputError(rec.source, "dt_s", f"a judging step shorter than the window ({end - start:g} s)", dt)
    for ship in rec.ships.values():
        _check_gaps(ship, start, end, rec.meta.max_gap_s, rec.source)
    return start + dt * np.arange(n + 1)


def recorded_scenario(rec: Recording, own: RecordedShip, targets: list[RecordedShip], dt_s: float) -> Scenario:
    heading0 = own.heading_deg[0] if np.isfinite(own.heading_deg[0]) else own.cog_deg[0]
    if own.sog_kn[0] <= 0.0:
        raise InputError(rec.source, f"ship {rec.meta.own_ship_id} at t = {own.t_s[0]:g} s",
                         "own ship under way (SOG > 0) where the judging window starts", float(own.sog_kn[0]))
    obstacles = []
    for ship, tr in zip(rec.targets, targets):
        if float(tr.sog_kn.max()) <= rec.meta.static_below_kn:
            obstacles.append({"id": ship.ship_id, "kind": "static", "north_nm": float(tr.north_nm[0]),
                              "east_nm": float(tr.east_nm[0])})
        else:
            obstacles.append({"id": ship.ship_id, "kind": "moving", "north_nm": float(tr.north_nm[0]),
                              "east_nm": float(tr.east_nm[0]), "course_deg": float(tr.cog_deg[0]) % 360.0,
                              "speed_kn": float(tr.sog_kn[0])})
    model = {}
    if rec.meta.rudder is not None:
        model = {"rudder_limit_deg": rec.meta.rudder.rudder_limit_deg,
                 "rudder_rate_limit_deg_per_min": rec.meta.rudder.rudder_rate_limit_deg_per_min}
    body = {
        "id": rec.meta.id,
        "title": f"recording {rec.meta.id}: own ship {rec.meta.own_ship_id}",
        "description": (rec.meta.description + "\n" if rec.meta.description else "")
        + f"Recorded tracks judged as they are (harness.tracks), window t = {own.t_s[0]:g} .. {own.t_s[-1]:g} s "
          f"of the file, recording sha256 {rec.sha256}."
        + "".join(f"\nrepair: {r}" for r in rec.repairs),
        "duration_min": (own.t_s[-1] - own.t_s[0]) / 60.0,
        "dt_min": dt_s / 60.0,
        "own_ship": {
            "north_nm": float(own.north_nm[0]), "east_nm": float(own.east_nm[0]),
            "heading_deg": float(heading0) % 360.0, "speed_kn": float(own.sog_kn[0]),
            "waypoints": [{"north_nm": float(own.north_nm[0]), "east_nm": float(own.east_nm[0])},
                          {"north_nm": float(own.north_nm[-1]), "east_nm": float(own.east_nm[-1])}],
            "navigator": {"kind": RECORDED_SPEC},
            **({"model": model} if model else {}),
        },
        "obstacles": obstacles,
    }
    if rec.origin is not None:
        body["origin"] = {"lat_deg": rec.origin[0], "lon_deg": rec.origin[1]}
    return scenario_from_dict(body, rec.source)


def recorded_trajectory(rec: Recording) -> Trajectory:
    """The Trajectory of one recording (one run; targets in ship-id order)."""
    t = grid_s(rec)
    dt = float(t[1] - t[0])
    own = resample(rec.own, t)
    targets = [resample(s, t) for s in rec.targets]
    scenario = recorded_scenario(rec, own, targets, dt)
    heading = np.where(np.isfinite(own.heading_deg), own.heading_deg, own.cog_deg)
    drift = np.radians(own.cog_deg - heading)
    surge, sway = own.sog_kn * np.cos(drift), own.sog_kn * np.sin(drift)
    t_min = (t - t[0]) / 60.0
    yaw = np.gradient(np.unwrap(heading, period=360.0), t_min)
    nan = np.full(t.shape, np.nan)
    row = lambda x: np.asarray(x, dtype=float)[None, :]   # noqa: E731
    m = len(targets)
    stack = lambda f: np.stack([getattr(tr, f) for tr in targets])[None] if m else np.zeros((1, 0, t.size))  # noqa: E731
    course = stack("cog_deg")
    speed = stack("sog_kn")
    static = np.array([ob.kind.value == "static" for ob in scenario.obstacles], dtype=bool)
    if m:
        course = np.where(static[None, :, None], 0.0, course)
        speed = np.where(static[None, :, None], 0.0, speed)
    return Trajectory(
        scenarios=(scenario,), t_min=t_min,
        own_north_nm=row(own.north_nm), own_east_nm=row(own.east_nm), own_heading_deg=row(heading % 360.0),
        own_surge_kn=row(surge), own_sway_kn=row(sway), own_yaw_rate_deg_per_min=row(yaw),
        rudder_deg=row(own.rudder_deg), psi_tk_deg=row(nan), psi_ca_deg=row(nan), psi_d_deg=row(nan),
        mode=np.full((1, t.size), _MODE.value, dtype=np.int8), leg_index=np.zeros((1, t.size), dtype=np.int16),
        cross_track_nm=row(nan), target_north_nm=stack("north_nm"), target_east_nm=stack("east_nm"),
        target_course_deg=course, target_speed_kn=speed, target_present=np.ones((1, m), dtype=bool),
        goal_reached=np.zeros(1, dtype=bool), goal_time_min=np.full(1, np.nan),
        speed_cmd_kn=row(nan))


__all__ = ["held_counterfactual", "grid_s", "recorded_scenario", "recorded_trajectory", "resample", "window_s"]


def held_counterfactual(traj: Trajectory) -> Trajectory:
    """What own ship would have done without avoiding: its heading, surge and sway at the first
    step of the judging window held, so it sails on at its first course and speed over ground
    (the targets as recorded). The oracles measure alterations against this run, as they measure
    a simulated run against its no-avoidance run (harness.pipeline)."""
    import dataclasses

    from mvff.units import body_to_ne_velocity, kn_to_nm_per_min

    vn, ve = body_to_ne_velocity(traj.own_heading_deg[:, :1], traj.own_surge_kn[:, :1], traj.own_sway_kn[:, :1])
    elapsed = traj.t_min[None, :] - traj.t_min[0]
    held = lambda a: np.broadcast_to(a[:, :1], a.shape).copy()   # noqa: E731
    return dataclasses.replace(
        traj, own_north_nm=traj.own_north_nm[:, :1] + kn_to_nm_per_min(vn) * elapsed,
        own_east_nm=traj.own_east_nm[:, :1] + kn_to_nm_per_min(ve) * elapsed,
        own_heading_deg=held(traj.own_heading_deg), own_surge_kn=held(traj.own_surge_kn),
        own_sway_kn=held(traj.own_sway_kn), own_yaw_rate_deg_per_min=np.zeros_like(traj.own_yaw_rate_deg_per_min),
        rudder_deg=np.zeros_like(traj.rudder_deg))
