"""The reference recording writer: Foxglove message objects built step by step (foxglove-sdk typed channels).

This is how `mcap_writer` wrote every recording until the per-step messages were encoded for
all steps at once, the tracks and path were sent in two parts (format 3) and the metrics as
protobuf (format 4); this is format 2: each whole track re-sent at every update, the metrics as
JSON. It stays as the reference the encoded writer is checked against: the same bytes on every
topic but the tracks, path and metrics, the same decoded dict on the metrics
(tests/harness/storage/test_mcap_fast.py) and the same content on all of them
(`recording_state`, tests/harness/storage/test_recording_state.py), and as the yardstick of
`benchmarks.recording_cost`. Use it through `write_run_mcap(..., reference=True)`.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from harness.storage.mcap_writer import (
    OWN_RGBA, STATIC_RGBA, TARGET_RGBA, METRICS_JSON_SCHEMA, McapOptions, _RunSteps, _Scene, _event_log,
)
from harness.storage.topics import (
    OWN_SHIP_FRAME, TOPIC_FIX, TOPIC_METRICS, TOPIC_ORACLE_LOG, TOPIC_PATH, TOPIC_SCENE_SHIPS, TOPIC_SCENE_STATIC,
    TOPIC_SCENE_TRACKS, TOPIC_TF, WORLD_FRAME,
)
from mvff.sim.trajectory import GuidanceMode, Trajectory


def _finite(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _diagnostics_at(traj: Trajectory, k: int, step: int) -> dict[str, float]:
    """Run k's diagnostics at one step, leaving out those its navigator does not report (NaN)."""
    values = {name: _finite(series[k, step]) for name, series in traj.diagnostics.items()}
    return {name: v for name, v in values.items() if v is not None}


def _thinned(items: list, k: int, max_points: int) -> list:
    """items[0..k] thinned to at most max_points + 1: every `stride`-th from 0, then items[k]
    when the stride does not land on it (slices: the tracks are re-sent often)."""
    stride = max(1, math.ceil((k + 1) / max_points))
    kept = items[0:k + 1:stride]
    return kept + [items[k]] if k % stride else kept


class _EventLog:
    """Oracle events (sorted by time, untimed last) logged as the timeline passes them."""

    def __init__(self, events: list[dict[str, Any]], s: _Scene, send, run: _RunSteps, start_time_ns: int):
        # send(message, log_time_ns): the typed channel's log, or its encoding onto a raw channel.
        self.events, self.s, self.send, self.run, self.start_ns = events, s, send, run, start_time_ns
        self.next = 0

    def flush(self, until_min: float | None) -> None:
        """Log every pending event timed at or before `until_min` (None: all that remain)."""
        events = self.events
        while self.next < len(events) and (until_min is None or (
                events[self.next]["t_min"] is not None and events[self.next]["t_min"] <= until_min)):
            self.send(*_event_log(events[self.next], self.s, self.run, self.start_ns))
            self.next += 1


class _Channels:
    """The recording's channels (`topics`), in one foxglove context."""

    def __init__(self, foxglove, ch, ctx):
        self.tf = ch.FrameTransformChannel(TOPIC_TF, context=ctx)
        self.static = ch.SceneUpdateChannel(TOPIC_SCENE_STATIC, context=ctx)
        self.ships = ch.SceneUpdateChannel(TOPIC_SCENE_SHIPS, context=ctx)
        self.tracks = ch.SceneUpdateChannel(TOPIC_SCENE_TRACKS, context=ctx)
        self.path = ch.PosesInFrameChannel(TOPIC_PATH, context=ctx)
        self.fix = ch.LocationFixChannel(TOPIC_FIX, context=ctx)
        self.log = ch.LogChannel(TOPIC_ORACLE_LOG, context=ctx)
        self.metrics = foxglove.Channel(TOPIC_METRICS, schema=METRICS_JSON_SCHEMA, context=ctx)


def _log_ships(chs: _Channels, s: _Scene, run: _RunSteps, j: int, t_ns: int, mode: str) -> list[dict[str, Any]]:
    """Step j's own ship and targets on the ships topic; returns the targets' metrics."""
    entities = [s.ship(t_ns, "own_ship", float(run.own_x[j]), float(run.own_y[j]), float(run.heading[j]),
                       float(run.course_over_ground_deg[j]), float(run.speed_over_ground_kn[j]), OWN_RGBA,
                       f"own ship · {mode}")]
    targets_json = []
    for i, tid in enumerate(run.ids):
        label = " · ".join(x for x in (tid, run.enc[i], f"{run.tdist[i, j]:.2f} nm") if x)
        # A target's heading is not recorded (only its course and speed over ground), so its
        # symbol points along its course.
        entities.append(s.ship(t_ns, f"target/{tid}", float(run.tx[i, j]), float(run.ty[i, j]),
                               float(run.tcourse[i, j]), float(run.tcourse[i, j]), float(run.tspeed[i, j]),
                               STATIC_RGBA if run.is_static[i] else TARGET_RGBA, label, static=run.is_static[i]))
        targets_json.append({"id": tid, "encounter": run.enc[i], "distance_nm": _finite(run.tdist[i, j]),
                             "dcpa_nm": _finite(run.dcpa[i, j]), "tcpa_min": _finite(run.tcpa[i, j])})
    chs.ships.log(s.m.SceneUpdate(entities=entities), log_time=t_ns)
    return targets_json


def _step_metrics(traj: Trajectory, k: int, run: _RunSteps, j: int, mode: str,
                  targets_json: list[dict[str, Any]]) -> dict[str, Any]:
    """The metrics channel's message for step j (METRICS_JSON_SCHEMA)."""
    step = run.steps[j]
    nearest = int(np.argmin(run.tdist[:, j])) if run.ids else None
    near = targets_json[nearest] if nearest is not None else None
    return {
        "t_min": float(run.t_min[j]),
        "heading_deg": _finite(run.heading[j]),
        "surge_kn": _finite(traj.own_surge_kn[k, step]),
        "speed_over_ground_kn": _finite(run.speed_over_ground_kn[j]),
        "course_over_ground_deg": _finite(run.course_over_ground_deg[j]),
        "rudder_deg": _finite(traj.rudder_deg[k, step]),
        "psi_tk_deg": _finite(traj.psi_tk_deg[k, step]),
        "psi_ca_deg": _finite(traj.psi_ca_deg[k, step]),
        "psi_d_deg": _finite(traj.psi_d_deg[k, step]),
        "cross_track_nm": _finite(traj.cross_track_nm[k, step]),
        "speed_cmd_kn": None if traj.speed_cmd_kn is None else _finite(traj.speed_cmd_kn[k, step]),
        "diagnostics": _diagnostics_at(traj, k, step),
        "mode": mode,
        "mode_code": int(run.modes[j]),
        "nearest_target_id": run.ids[nearest] if nearest is not None else None,
        "nearest_distance_nm": near["distance_nm"] if near is not None else None,
        "nearest_dcpa_nm": near["dcpa_nm"] if near is not None else None,
        "nearest_tcpa_min": near["tcpa_min"] if near is not None else None,
        "targets": targets_json,
    }


class _Tracks:
    """Tracks and the own path, re-sent in full at the update steps. Message objects are
    immutable: each step's point and pose is built once and reused in every update (most of
    the writing time otherwise)."""

    def __init__(self, s: _Scene, run: _RunSteps):
        self.s, self.run = s, run
        self.own_pts = s.points(run.own_x, run.own_y)
        self.own_poses = [s.pose(float(x), float(y), float(h)) for x, y, h in zip(run.own_x, run.own_y, run.heading)]
        self.tgt_pts = [s.points(run.tx[i], run.ty[i]) for i in range(len(run.ids))]

    def log(self, chs: _Channels, j: int, t_ns: int, o: McapOptions) -> None:
        s, msg, run = self.s, self.s.m, self.run
        n = o.track_points_max
        lines = [msg.SceneEntity(timestamp=s.ts(t_ns), frame_id=WORLD_FRAME, id="track/own_ship",
                                 lines=[s.line(_thinned(self.own_pts, j, n), OWN_RGBA)])]
        for i, tid in enumerate(run.ids):
            if not run.is_static[i]:
                lines.append(msg.SceneEntity(timestamp=s.ts(t_ns), frame_id=WORLD_FRAME, id=f"track/{tid}",
                                             lines=[s.line(_thinned(self.tgt_pts[i], j, n), TARGET_RGBA)]))
        chs.tracks.log(msg.SceneUpdate(entities=lines), log_time=t_ns)
        chs.path.log(msg.PosesInFrame(timestamp=s.ts(t_ns), frame_id=WORLD_FRAME,
                                      poses=_thinned(self.own_poses, j, n)), log_time=t_ns)


def _log_steps(chs: _Channels, s: _Scene, traj: Trajectory, k: int, run: _RunSteps,
               events: _EventLog, o: McapOptions) -> None:
    """Every active step, in time order: the events due, frame, ships, fix, metrics, tracks."""
    msg = s.m
    labels = {g.value: g.label for g in GuidanceMode}
    tracks = _Tracks(s, run)
    for j in range(run.steps.size):
        t_ns = int(run.ns[j])
        events.flush(float(run.t_min[j]) - 1e-9)
        chs.tf.log(msg.FrameTransform(timestamp=s.ts(t_ns), parent_frame_id=WORLD_FRAME, child_frame_id=OWN_SHIP_FRAME,
                                      translation=msg.Vector3(x=float(run.own_x[j]), y=float(run.own_y[j]), z=0.0),
                                      rotation=s.quat(float(run.heading[j]))), log_time=t_ns)
        mode = labels.get(int(run.modes[j]), str(int(run.modes[j])))
        targets_json = _log_ships(chs, s, run, j, t_ns, mode)
        chs.fix.log(msg.LocationFix(timestamp=s.ts(t_ns), frame_id=OWN_SHIP_FRAME, latitude=float(run.lat[j]),
                                    longitude=float(run.lon[j]), altitude=0.0), log_time=t_ns)
        chs.metrics.log(_step_metrics(traj, k, run, j, mode, targets_json), log_time=t_ns)
        if j in run.update_at:
            tracks.log(chs, j, t_ns, o)


def log_run(foxglove, ch, ctx, s: _Scene, traj: Trajectory, k: int, run: _RunSteps,
            events: list[dict[str, Any]], o: McapOptions, static_scene) -> None:
    """Every message of run k on typed channels (the order `mcap_writer._ordered_messages` keeps)."""
    chs = _Channels(foxglove, ch, ctx)
    event_log = _EventLog(events, s, lambda m, t: chs.log.log(m, log_time=t), run, o.start_time_ns)
    chs.static.log(static_scene, log_time=int(run.ns[0]))
    _log_steps(chs, s, traj, k, run, event_log, o)
    event_log.flush(None)
