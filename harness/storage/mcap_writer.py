"""One run as an MCAP recording for Foxglove (or Lichtblick).

Why Foxglove's well-known types: the 3D, Map and Log panels recognise them with no hand-kept
schemas. The foxglove-sdk provides their protobuf schemas and encodes each message's constant
parts; every per-step message is encoded for all steps at once to the bytes the SDK's typed
channels write (`pbprog`, checked against the reference writer `mcap_reference`, which logs SDK
message objects step by step). The metrics (Plot panel) are `mvff.RunMetrics` protobuf
(`metrics_pb`). The encoded messages are written in one pass by `mcap_container`, in zstd
chunks of at most about `CHUNK_BYTES` (one for a typical run). Files read back with `mcap`'s
reader (see `mcap_reader.read_run_mcap`).

Frames and units (the 3D panel works in metres, right-handed): the `world` frame has
x = east, y = north, z = up, in metres from the scenario origin, so a top-down view reads like a
chart with north up; the internal frame (x = north, y = east, nm) is converted here and nowhere
else. `own_ship` is attached to the ship (x = bow, z = up); a FrameTransform world -> own_ship at
every step lets the 3D panel follow the ship. Compass heading h becomes the yaw 90 - h (deg)
about z. Ships are drawn as symbols of `McapOptions.ship_length_m`, not to scale.

Velocity arrows are over ground, like a radar's ground-stabilised true vectors: each ship's
arrow points along its course over ground with the length its speed over ground covers in
`McapOptions.vector_time_min`, while its symbol points along its heading, so a ship set by a
current is seen crabbing. Own ship's ground velocity is the oracles' (`own_velocity_kn`:
through the water plus the scenario's current and wind drift); the targets' recorded course
and speed are over ground already.

Time: log_time = start_time_ns + t_min * 60 s, so the timeline reads as elapsed scenario time.

Several runs of one batch (`write_run_mcaps`): the messages (per step, and the tracks and path)
of runs with the same number of target slots are encoded together, then each run's file is
written alone, with the bytes
`write_run_mcap` writes for it (own ship's ground velocity is computed per run: a batch's
currents are built padded to its most breakpoints, which can move a value by an ulp).

Topics (see `topics`): static scene once at t0 (route, CA circle locked to own_ship, static
obstacles), ships every step, and the tracks and path at a bounded number of update steps, each
in two parts on two topics (format 3): the part up to the last block boundary, re-sent once per
block of updates, and the recent part since the boundary, sent at every update. A panel that
seeks shows the latest message per topic, so the two latest messages together must be the whole
track: they are, and a playing panel, which replaces an entity by the next one of its id on its
topic, shows the same. Format 2 (`mcap_reference`) re-sent each whole track at every update,
87 % of a recording's message bytes. `recording_state` rebuilds what a panel shows at every
message time from either format; tests/harness/storage/test_recording_state.py checks both agree.
"""

from __future__ import annotations

import errno
import functools
import json
import math
from dataclasses import dataclass
from importlib import metadata as importlib_metadata
from pathlib import Path
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

from harness.atomic_files import atomic_write_via_path, check_destination, file_mode, fsync_dirs
from harness.storage.sdk_log import first_sdk_error
from harness.trajectory_geometry import course_over_ground_deg, own_velocity_kn
from mvff.errors import InputError
from mvff.scenario import ObstacleKind
from mvff.scenario_io import scenario_to_toml
from mvff.sim.trajectory import GuidanceMode, Trajectory
from mvff.units import METRES_PER_NM, ne_nm_to_latlon

from harness.storage import metrics_pb, pbwire as pb
from harness.storage.mcap_container import CHUNK_BYTES, Attached, Messages, Topic, write_mcap
from harness.storage.pbprog import Program
from harness.storage.schema import oracle_as_dict, versions
from harness.storage.topics import (
    METRICS_SCHEMA_NAME,
    OWN_SHIP_FRAME,
    TOPIC_FIX,
    TOPIC_METRICS,
    TOPIC_ORACLE_LOG,
    TOPIC_PATH,
    TOPIC_PATH_RECENT,
    TOPIC_SCENE_SHIPS,
    TOPIC_SCENE_STATIC,
    TOPIC_SCENE_TRACKS,
    TOPIC_SCENE_TRACKS_RECENT,
    TOPIC_TF,
    WORLD_FRAME,
)

# 2: own ship's arrow and metrics are over ground (current and wind drift), the arrow along the
# course over ground; 1 drew the speed through the water along the heading.
# 3: the tracks and path in two parts (the boundary part once per block, the recent part at every
# update), on the stride grid of the whole run; 2 re-sent each whole track at every update.
# 4: the metrics as `mvff.RunMetrics` protobuf (harness.storage.metrics_pb); 3 sent them as JSON.
MCAP_FORMAT_VERSION = 4
REFERENCE_FORMAT_VERSION = 2     # what `mcap_reference` writes
NS_PER_MIN = 60_000_000_000


@dataclass(frozen=True)
class McapOptions:
    """Drawing and size choices of a recording. Defaults:

    ship_length_m / ship_beam_m: 300 x 60 m symbols, big enough to see at a 10 nm view (a real
        ship would be a dot); they are symbols, not hulls.
    vector_time_min: 6 min velocity vectors (over ground), the radar convention of a tenth of an hour.
    track_updates_max: tracks and path are updated at most 200 times per run (in two parts,
        see `track_blocks`), and
    track_points_max: with at most about 500 points each (every `track_stride`-th step).
    circle_segments: 72 segments (5 deg) for the collision-avoidance circle.
    start_time_ns: 0, so times read as elapsed scenario time.
    """

    ship_length_m: float = 300.0
    ship_beam_m: float = 60.0
    vector_time_min: float = 6.0
    track_updates_max: int = 200
    track_points_max: int = 500
    circle_segments: int = 72
    start_time_ns: int = 0


METRICS_JSON_SCHEMA: dict[str, Any] = {
    "title": METRICS_SCHEMA_NAME,
    "description": "Per-step values of one mvff run for the Plot panel (units in the names).",
    "type": "object",
    "properties": {
        "t_min": {"type": "number"},
        "heading_deg": {"type": "number"},
        "surge_kn": {"type": "number"},
        "speed_over_ground_kn": {"type": "number", "description": "through the water plus current and wind drift"},
        "course_over_ground_deg": {"type": "number"},
        "rudder_deg": {"type": "number"},
        "psi_tk_deg": {"type": "number"},
        "psi_ca_deg": {"type": "number"},
        "psi_d_deg": {"type": "number"},
        "cross_track_nm": {"type": "number"},
        "speed_cmd_kn": {"type": ["number", "null"], "description": "null = no speed command (service speed)"},
        # The navigator's diagnostics under their own names: one schema for every navigator.
        "diagnostics": {"type": "object", "additionalProperties": {"type": ["number", "null"]}},
        "mode": {"type": "string", "enum": [m.label for m in GuidanceMode]},
        "mode_code": {"type": "integer"},
        "nearest_target_id": {"type": ["string", "null"]},
        "nearest_distance_nm": {"type": ["number", "null"]},
        "nearest_dcpa_nm": {"type": ["number", "null"]},
        "nearest_tcpa_min": {"type": ["number", "null"]},
        "targets": {
            "type": "array",
            "items": {
                "type": "object",
                "properties": {
                    "id": {"type": "string"},
                    "encounter": {"type": ["string", "null"]},
                    "distance_nm": {"type": "number"},
                    "dcpa_nm": {"type": "number"},
                    "tcpa_min": {"type": "number"},
                },
            },
        },
    },
}


def _fg():
    # Imported lazily: the Parquet side of storage must not need the foxglove-sdk.
    import foxglove
    import foxglove.channels as ch
    import foxglove.messages as msg
    from foxglove.mcap import MCAPWriteOptions

    return foxglove, ch, msg, MCAPWriteOptions


@dataclass(frozen=True)
class RunToRecord:
    """One run of a batch to record: `write_run_mcap`'s arguments but the trajectory (see there)."""

    path: str | Path
    index: int
    tcpa_min: np.ndarray
    dcpa_nm: np.ndarray
    oracle_events: Iterable[Any] = ()
    scenario_toml: str | None = None
    metadata: Mapping[str, Any] | None = None
    target_encounters: Sequence[str | None] | None = None


@dataclass(frozen=True)
class _Prepared:
    """A RunToRecord checked against its trajectory, its inputs in the writer's form."""

    path: Path
    k: int
    cpa: dict[str, np.ndarray]
    slots: list[int]
    encounters: list[str | None]
    events: list[dict[str, Any]]
    toml_text: str
    run_meta: dict[str, Any]


def write_run_mcap(
    path: str | Path,
    trajectory: Trajectory,
    index: int,
    *,
    tcpa_min: np.ndarray,
    dcpa_nm: np.ndarray,
    oracle_events: Iterable[Any] = (),
    scenario_toml: str | None = None,
    metadata: Mapping[str, Any] | None = None,
    target_encounters: Sequence[str | None] | None = None,
    options: McapOptions = McapOptions(),
    reference: bool = False,
) -> Path:
    """Write run `index` of `trajectory` (its active steps) to `path` atomically.

    tcpa_min, dcpa_nm: run `index`'s predicted CPA per target slot and step, (M, T) each: its
        evaluation's (`BatchResult.cpa`), recorded as they are; the writer computes none.
    oracle_events: violations (dicts, dataclasses or pydantic models) with name, t_min (None =
        end of run) and optionally message, expected, actual, margin, units, target, passed;
        each becomes a foxglove.Log at its time (ERROR unless passed is true).
    scenario_toml: the scenario file text to attach; None attaches `scenario_to_toml(scenario)`.
    metadata: run metadata (run id, hashes, versions) stored as the MCAP metadata record
        "mvff.run" (values converted to strings).
    target_encounters: encounter type per target slot, for the labels and the metrics channel.
    reference: write with the reference writer (`mcap_reference`: message objects step by step,
        typed channels, format 2: whole tracks re-sent), which shows the same content
        (`recording_state`) and gives the same bytes on every topic but the tracks and path.
    """
    run = RunToRecord(path, index, tcpa_min, dcpa_nm, oracle_events, scenario_toml, metadata, target_encounters)
    return write_run_mcaps(trajectory, [run], options, reference=reference)[0]


# Steps encoded together at most (a group's messages are about 2 KiB a step while they are
# logged; each group's arrays are built when it is encoded): bounds the memory of a large
# batch, and is far above the size where the encoders' fixed cost per call stops mattering.
GROUP_STEPS_MAX = 20_000


def write_run_mcaps(trajectory: Trajectory, runs: Sequence[RunToRecord],
                    options: McapOptions = McapOptions(), *, reference: bool = False) -> list[Path]:
    """Write several runs of one batch, each to its path atomically, exactly as `write_run_mcap`
    writes each alone (the same bytes, tests/harness/storage/test_mcap_batched.py).

    Every run and destination is checked before any file is written (`check_runs`); the files
    are then written group by group, each atomically. The messages (frame transform, ships,
    fix, metrics; tracks and path) of runs with the same number of target slots are encoded
    together, one `pbprog` program per kind of message for all their steps, since the encoders' fixed
    cost per call, not per step, was about half of a recording's (benchmarks.recording_cost).
    Returns the paths in the order of `runs`. reference: as `write_run_mcap`'s, run by run."""
    return write_checked(trajectory, check_runs(trajectory, runs), options, reference=reference)


def write_checked(trajectory: Trajectory, prepared: Sequence[_Prepared], options: McapOptions = McapOptions(),
                  *, reference: bool = False) -> list[Path]:
    """`write_run_mcaps` of runs `check_runs` has checked already (a caller that checks several
    batches before writing any)."""
    # The files' mode is read once and their directories are synced once each, after the last
    # rename (even when a later file fails): reading the umask from /proc and syncing the same
    # directory for every file had taken about 2.6 % of a recording's CPU (py-spy, 10 a call).
    mode = file_mode()
    try:
        if reference:
            return [_write_atomically(p.path, lambda tmp, p=p: _write(tmp, trajectory, p,
                                                                      _steps_of(trajectory, p, options), options, None),
                                      mode, sdk=True)
                    for p in prepared]
        paths: list[Path | None] = [None] * len(prepared)
        n_steps = [int(np.count_nonzero(trajectory.active_of(p.k))) for p in prepared]
        for group in _groups([len(p.slots) for p in prepared], n_steps):
            steps = [_steps_of(trajectory, prepared[i], options) for i in group]
            encoded = _encode_group(trajectory, [prepared[i] for i in group], steps, options)
            for i, run, messages in zip(group, steps, encoded):
                p = prepared[i]
                paths[i] = _write_atomically(
                    p.path, lambda tmp, p=p, run=run, messages=messages: _write(tmp, trajectory, p, run, options,
                                                                                messages), mode, sdk=False)
        return paths
    finally:
        fsync_dirs(p.path.parent for p in prepared)


def check_runs(trajectory: Trajectory, runs: Sequence[RunToRecord]) -> list[_Prepared]:
    """Check every run against its trajectory, and its destination (InputError naming it);
    returns them in the writer's form, for `write_checked`. `write_run_mcaps` calls it before
    writing anything, and so can a caller about to write several batches."""
    prepared = [_prepare(trajectory, r) for r in runs]
    for p in prepared:
        check_destination(p.path)
    return prepared


def _prepare(trajectory: Trajectory, run: RunToRecord) -> _Prepared:
    index = run.index
    n = trajectory.n_scenarios
    if not 0 <= index < n:
        raise InputError("write_run_mcap", "index", f"a scenario index in [0, {n})", index)
    scenario = trajectory.scenarios[index]
    cpa = {"tcpa_min": np.asarray(run.tcpa_min, dtype=float), "dcpa_nm": np.asarray(run.dcpa_nm, dtype=float)}
    for name, values in cpa.items():
        if values.shape != (trajectory.max_targets, trajectory.n_steps):
            raise InputError("write_run_mcap", name, f"run {index}'s CPA per target slot and step, shape "
                             f"{(trajectory.max_targets, trajectory.n_steps)}", values.shape)
    slots = [m for m in range(trajectory.max_targets) if trajectory.target_present[index, m]]
    encounters = list(run.target_encounters) if run.target_encounters is not None else [None] * trajectory.max_targets
    if len(encounters) < trajectory.max_targets:
        encounters += [None] * (trajectory.max_targets - len(encounters))
    events = sorted((_event(e) for e in run.oracle_events), key=lambda e: (e["t_min"] is None, e["t_min"] or 0.0))
    toml_text = run.scenario_toml if run.scenario_toml is not None else scenario_to_toml(scenario)
    return _Prepared(Path(run.path), index, cpa, slots, encounters, events, toml_text, dict(run.metadata or {}))


def _groups(n_slots: Sequence[int], n_steps: Sequence[int]) -> list[list[int]]:
    """Runs (their positions) encoded together: the same number of target slots, in their order,
    at most GROUP_STEPS_MAX steps a group (or one run)."""
    groups: list[list[int]] = []
    open_group: dict[int, tuple[list[int], int]] = {}
    for i, (m, t) in enumerate(zip(n_slots, n_steps)):
        group, total = open_group.get(m, (None, 0))
        if group is None or total + t > GROUP_STEPS_MAX:
            group, total = [], 0
            groups.append(group)
        group.append(i)
        open_group[m] = (group, total + t)
    return groups


def _write_atomically(path: Path, write: Callable[[Path], None], mode: int, *, sdk: bool) -> Path:
    """`write(tmp)` committed to `path`; sdk: the SDK writes the file (the reference writer), so
    its failures are turned into the OSError that says why."""
    if not sdk:
        return atomic_write_via_path(path, write, mode=mode, sync_dir=False)

    def write_to(tmp: Path) -> None:
        with first_sdk_error() as sdk:
            try:
                write(tmp)
            except RuntimeError as exc:
                # The SDK reports I/O failures (a full disk) as RuntimeError("FoxgloveError: MCAP error: ...");
                # its first logged error says why (harness.storage.sdk_log).
                if "FoxgloveError" not in str(exc):
                    raise
                raise _sdk_os_error(str(exc), sdk.first) from None
            if sdk.first is not None:
                raise _sdk_os_error("the recording is incomplete", sdk.first)

    return atomic_write_via_path(path, write_to, mode=mode, sync_dir=False)


def _event(raw: Any) -> dict[str, Any]:
    ev = oracle_as_dict(raw)
    if "name" not in ev:
        raise InputError("write_run_mcap", "oracle_events", "events with a 'name'", ev)
    t = ev.get("t_min")
    ev["t_min"] = None if t is None or not math.isfinite(float(t)) else float(t)
    return ev


def _event_text(ev: Mapping[str, Any]) -> str:
    if ev.get("message"):
        return str(ev["message"])
    parts = [f"{ev['name']} violated"]
    for key in ("expected", "actual", "margin", "units", "target"):
        if ev.get(key) is not None:
            parts.append(f"{key}={ev[key]}")
    return ", ".join(parts)


class _Scene:
    """Builders of Foxglove messages for one run, in metres in the world frame."""

    def __init__(self, msg, options: McapOptions):
        self.m = msg
        self.o = options
        # Messages are immutable values: the few colours and symbol sizes are built once.
        self._colors: dict[tuple[float, float, float, float], Any] = {}
        self.cube_size = msg.Vector3(x=options.ship_length_m, y=options.ship_beam_m, z=20.0)
        self.cylinder_size = msg.Vector3(x=options.ship_beam_m * 2, y=options.ship_beam_m * 2, z=20.0)

    def ts(self, ns: int):
        return self.m.Timestamp(sec=ns // 1_000_000_000, nsec=ns % 1_000_000_000)

    def quat(self, heading_deg: float):
        yaw = math.radians(90.0 - heading_deg)
        return self.m.Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))

    def pose(self, x_m: float, y_m: float, heading_deg: float = 90.0, z_m: float = 0.0):
        return self.m.Pose(position=self.m.Vector3(x=x_m, y=y_m, z=z_m), orientation=self.quat(heading_deg))

    def color(self, rgba: tuple[float, float, float, float]):
        color = self._colors.get(rgba)
        if color is None:
            color = self._colors[rgba] = self.m.Color(r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])
        return color

    def ship(self, ns: int, entity_id: str, x: float, y: float, heading_deg: float, course_deg: float,
             speed_kn: float, rgba, label: str, static: bool = False):
        """A ship's symbol along heading_deg and its velocity arrow along course_deg (over ground)."""
        m, o = self.m, self.o
        pose = self.pose(x, y, heading_deg)
        kw: dict[str, Any] = {}
        if static:
            kw["cylinders"] = [m.CylinderPrimitive(pose=pose, size=self.cylinder_size,
                                                   bottom_scale=1.0, top_scale=1.0, color=self.color(rgba))]
        else:
            kw["cubes"] = [m.CubePrimitive(pose=pose, size=self.cube_size, color=self.color(rgba))]
            vector_m = speed_kn / 60.0 * o.vector_time_min * METRES_PER_NM
            if vector_m > 0:
                arrow_pose = pose if course_deg == heading_deg else self.pose(x, y, course_deg)
                kw["arrows"] = [m.ArrowPrimitive(pose=arrow_pose, shaft_length=vector_m, shaft_diameter=o.ship_beam_m / 3,
                                                 head_length=o.ship_length_m / 2, head_diameter=o.ship_beam_m,
                                                 color=self.color(rgba))]
        kw["texts"] = [m.TextPrimitive(pose=self.pose(x, y + o.ship_length_m, 90.0, 40.0), billboard=True,
                                       font_size=14.0, scale_invariant=True, color=self.color((1, 1, 1, 1)), text=label)]
        return m.SceneEntity(timestamp=self.ts(ns), frame_id=WORLD_FRAME, id=entity_id, **kw)

    def points(self, xs, ys) -> list:
        return [self.m.Point3(x=float(x), y=float(y), z=0.0) for x, y in zip(xs, ys)]

    def line(self, points: list, rgba, *, loop: bool = False, thickness: float = 2.0):
        m = self.m
        kind = m.LinePrimitiveLineType.LineLoop if loop else m.LinePrimitiveLineType.LineStrip
        return m.LinePrimitive(type=kind, pose=self.pose(0.0, 0.0), thickness=thickness, scale_invariant=True,
                               points=points, color=self.color(rgba))


OWN_RGBA = (0.15, 0.55, 1.0, 1.0)
TARGET_RGBA = (1.0, 0.55, 0.0, 1.0)
STATIC_RGBA = (0.6, 0.6, 0.6, 1.0)
ROUTE_RGBA = (1.0, 1.0, 1.0, 0.6)
CIRCLE_RGBA = (0.2, 0.9, 0.35, 0.9)


@dataclass(frozen=True)
class _RunSteps:
    """Run k's active steps as the recording draws them, vectorised, in metres (x = east,
    y = north); target arrays are (present slots, steps)."""

    steps: np.ndarray
    t_min: np.ndarray
    ns: np.ndarray
    own_x: np.ndarray
    own_y: np.ndarray
    heading: np.ndarray
    speed_over_ground_kn: np.ndarray
    course_over_ground_deg: np.ndarray
    lat: np.ndarray
    lon: np.ndarray
    tx: np.ndarray
    ty: np.ndarray
    tcourse: np.ndarray
    tspeed: np.ndarray
    tdist: np.ndarray
    tcpa: np.ndarray
    dcpa: np.ndarray
    ids: list[str]
    is_static: list[bool]
    enc: list[str | None]
    modes: np.ndarray
    update_at: set[int]


def _steps_of(traj: Trajectory, p: _Prepared, o: McapOptions) -> _RunSteps:
    return _run_steps(traj, p.k, p.cpa, p.slots, p.encounters, o)


def _run_steps(traj: Trajectory, k: int, cpa: Mapping[str, np.ndarray], slots: list[int],
               encounters: list[str | None], o: McapOptions) -> _RunSteps:
    sc = traj.scenarios[k]
    steps = np.flatnonzero(traj.active_of(k))
    t_min = traj.t_min[steps]
    ns = o.start_time_ns + np.round(t_min * NS_PER_MIN).astype(np.int64)
    own_x = traj.own_east_nm[k, steps] * METRES_PER_NM
    own_y = traj.own_north_nm[k, steps] * METRES_PER_NM
    heading = traj.own_heading_deg[k, steps]
    # Own ship's ground velocity from this run alone: the drift of several runs' currents and
    # winds is built padded to the most breakpoints among them, which can move a value by an ulp.
    own = traj.select([k])
    (vn,), (ve,) = own_velocity_kn(own)
    cog = course_over_ground_deg(vn, ve, own.own_heading_deg[0])
    lat, lon = ne_nm_to_latlon(traj.own_north_nm[k, steps], traj.own_east_nm[k, steps],
                               sc.origin.lat_deg, sc.origin.lon_deg)
    slots = np.asarray(slots, dtype=np.intp)  # an empty list would index as float
    tx = traj.target_east_nm[k][np.ix_(slots, steps)] * METRES_PER_NM
    ty = traj.target_north_nm[k][np.ix_(slots, steps)] * METRES_PER_NM
    tcourse = traj.target_course_deg[k][np.ix_(slots, steps)]
    tspeed = traj.target_speed_kn[k][np.ix_(slots, steps)]
    tcpa, dcpa = cpa["tcpa_min"][np.ix_(slots, steps)], cpa["dcpa_nm"][np.ix_(slots, steps)]
    update_at = set(np.unique(np.round(np.linspace(0, steps.size - 1, min(steps.size, o.track_updates_max)))).astype(int).tolist())
    return _RunSteps(
        steps=steps, t_min=t_min, ns=ns, own_x=own_x, own_y=own_y, heading=heading,
        speed_over_ground_kn=np.hypot(vn[steps], ve[steps]),
        course_over_ground_deg=cog[steps],
        lat=lat, lon=lon, tx=tx, ty=ty, tcourse=tcourse, tspeed=tspeed,
        tdist=np.hypot(tx - own_x, ty - own_y) / METRES_PER_NM, tcpa=tcpa, dcpa=dcpa,
        ids=[traj.target_ids(k)[m] for m in slots],
        is_static=[m < len(sc.obstacles) and sc.obstacles[m].kind is ObstacleKind.STATIC for m in slots],
        enc=[encounters[m] for m in slots], modes=traj.mode[k, steps].astype(int), update_at=update_at)


_STEP_FIELDS = ("ns", "t_min", "own_x", "own_y", "heading", "speed_over_ground_kn", "course_over_ground_deg",
                "lat", "lon", "modes")
_TARGET_FIELDS = ("tx", "ty", "tcourse", "tspeed", "tdist", "tcpa", "dcpa")


@dataclass(frozen=True)
class _Group:
    """Runs of one batch with the same number of target slots, their active steps end to end:
    `arrays` holds each per-step array of `_RunSteps` (_STEP_FIELDS, _TARGET_FIELDS) concatenated
    (targets: (slots, all steps)), read as attributes (g.ns, g.tx); `run` is the run (0..) of
    each step and `at` indexes a trajectory's (N, T) arrays at every step."""

    runs: list[_RunSteps]
    n_slots: int
    run: np.ndarray
    at: tuple[np.ndarray, np.ndarray]
    bounds: list[int]            # run r's steps are [bounds[r], bounds[r + 1])
    arrays: dict[str, np.ndarray]

    def __getattr__(self, name: str) -> np.ndarray:
        try:
            return self.__dict__["arrays"][name]
        except KeyError:
            raise AttributeError(name) from None

    @property
    def n(self) -> int:
        return self.ns.size

    def split(self, rows: pb.Rows) -> list[pb.Rows]:
        """Rows of one message per step, cut into the runs' rows (views of them)."""
        b = self.bounds
        return [_rows_between(rows, b[r], b[r + 1]) for r in range(len(self.runs))]


def _group(runs: Sequence[_RunSteps], ks: Sequence[int]) -> _Group:
    n_slots = len(runs[0].ids)
    if any(len(r.ids) != n_slots for r in runs):
        raise ValueError("a group's runs have one number of target slots")
    lengths = np.array([r.steps.size for r in runs], dtype=np.int64)
    bounds = np.concatenate([[0], np.cumsum(lengths)]).tolist()
    step_fields = {f: np.concatenate([getattr(r, f) for r in runs]) for f in _STEP_FIELDS}
    target_fields = {f: np.concatenate([np.reshape(getattr(r, f), (n_slots, r.steps.size)) for r in runs], axis=1)
                     for f in _TARGET_FIELDS}
    at = (np.repeat(np.asarray(ks, dtype=np.intp), lengths), np.concatenate([r.steps for r in runs]))
    return _Group(runs=list(runs), n_slots=n_slots, run=np.repeat(np.arange(len(runs)), lengths), at=at,
                  bounds=bounds, arrays={**step_fields, **target_fields})


@dataclass(frozen=True)
class _Encoded:
    """One run's messages, encoded: a row per step for each per-step topic, and the tracks and
    path at the run's update steps."""

    tf: pb.Rows
    ships: pb.Rows
    fix: pb.Rows
    metrics: pb.Rows
    tracks: _Tracks


def _encode_group(traj: Trajectory, prepared: Sequence[_Prepared], runs: Sequence[_RunSteps],
                  o: McapOptions) -> list[_Encoded]:
    """The messages of runs with one number of target slots, encoded together."""
    m = _fg()[2]
    s = _Scene(m, o)
    g = _group(runs, [p.k for p in prepared])
    modes = _Modes.of(g.modes)
    own_labels, target_labels = _labels(g, modes)
    topics = (_tf_messages(m, g), _ship_messages(s, g, own_labels, target_labels), _fix_messages(g),
              _metrics_messages(traj, g, modes))
    per_run = [g.split(rows) for rows in topics]
    tracks = _group_tracks(s, g, o)
    return [_Encoded(*(topic[r] for topic in per_run), tracks[r]) for r in range(len(runs))]


# ----------------------------------------------------------------------------- encoded messages
# Every per-step message of a group of runs (`_Group`) is encoded for all their steps at once,
# to the bytes the foxglove-sdk's typed channels write for the same message objects (the
# reference, harness.storage.mcap_reference): each message's fields are listed once as a
# `pbprog.Program` and one compiled loop writes every row; the constant parts of a message are
# encoded once by the SDK. Values (positions, quaternions, lengths) are computed by numpy here.

_DEG = math.pi / 180.0      # math.radians' factor: the same doubles as the reference's quaternions


def _p_ts(p: Program, ns: np.ndarray) -> None:
    """A Timestamp message's fields (field 1 of its parent is opened by the caller)."""
    p.uint(1, ns // 1_000_000_000)
    p.uint(2, ns % 1_000_000_000)


def _p_quat(p: Program, heading_deg) -> None:
    half_yaw = (90.0 - np.broadcast_to(np.asarray(heading_deg, dtype=float), (p.n,))) * _DEG / 2
    p.double(3, np.sin(half_yaw))
    p.double(4, np.cos(half_yaw))


def _p_pose(p: Program, x: np.ndarray, y: np.ndarray, heading_deg=90.0, z: float = 0.0) -> None:
    """A Pose message's fields: position (x, y, z) and the orientation of a compass heading."""
    with p.message(1):
        p.double(1, x)
        p.double(2, y)
        p.double(3, z)
    with p.message(2):
        _p_quat(p, heading_deg)


def _pb_field(field: int, message) -> bytes:
    """A constant nested message as the bytes of field `field` (tag, length, body)."""
    return _ld(field, message.encode())


def _tf_messages(m, g: _Group) -> pb.Rows:
    """FrameTransform world -> own_ship at every step."""
    p = Program(g.n)
    with p.message(1):
        _p_ts(p, g.ns)
    p.const(m.FrameTransform(parent_frame_id=WORLD_FRAME, child_frame_id=OWN_SHIP_FRAME).encode())
    with p.message(4):
        p.double(1, g.own_x)
        p.double(2, g.own_y)
    with p.message(5):
        _p_quat(p, g.heading)
    return p.run()


def _fix_messages(g: _Group) -> pb.Rows:
    """Own ship's LocationFix at every step."""
    p = Program(g.n)
    p.double(1, g.lat)
    p.double(2, g.lon)
    with p.message(6):
        _p_ts(p, g.ns)
    p.const(_ld(7, OWN_SHIP_FRAME.encode()))
    return p.run()


def _ship_messages(s: _Scene, g: _Group, own_labels: list[str],
                   target_labels: list[list[str]]) -> pb.Rows:
    """The ships scene of every step (`_Scene.ship` per ship: symbol, velocity arrow over
    ground, label): rows are (step, ship) in step order, one SceneUpdate entity each, and a
    step's message is its ships' rows joined."""
    m, o, n = s.m, s.o, g.n
    n_ships = 1 + g.n_slots

    def stacked(own, targets):       # (ships, steps) -> step-major rows
        return np.vstack([own[None, :], np.asarray(targets, dtype=float).reshape(-1, n)]).T.reshape(-1)

    x, y = stacked(g.own_x, g.tx), stacked(g.own_y, g.ty)
    # A target's heading is not recorded (only its course and speed over ground), so its symbol
    # points along its course.
    heading, course = stacked(g.heading, g.tcourse), stacked(g.course_over_ground_deg, g.tcourse)
    speed = stacked(g.speed_over_ground_kn, g.tspeed)
    # Row (step, ship) draws ship `ship` of run g.run[step]: `who` is that (run, ship) pair.
    ship = np.tile(np.arange(n_ships), n)
    who = np.repeat(g.run, n_ships) * n_ships + ship
    static = np.asarray([st for r in g.runs for st in [False, *r.is_static]], dtype=bool)[who]
    palette = [OWN_RGBA, TARGET_RGBA, STATIC_RGBA]
    colour = np.asarray([c for r in g.runs for c in [0, *(2 if st else 1 for st in r.is_static)]], dtype=np.int64)[who]
    ids = [i for r in g.runs for i in ["own_ship", *(f"target/{tid}" for tid in r.ids)]]
    vector_m = speed / 60.0 * o.vector_time_min * METRES_PER_NM
    # One encode for all labels (NUL ends each: no label holds one), not one per label.
    labels = "\x00".join(label for step in zip(own_labels, *target_labels)
                          for label in step).encode("utf-8").split(b"\x00")

    p = Program(x.size)
    with p.message(2):
        with p.message(1):
            _p_ts(p, np.repeat(g.ns, n_ships))
        p.const_by([m.SceneEntity(frame_id=WORLD_FRAME, id=i).encode() for i in ids], who)
        with p.where(~static & (vector_m > 0)), p.message(7):
            with p.message(1):
                _p_pose(p, x, y, course)
            p.double(2, vector_m)
            p.const_by([m.ArrowPrimitive(shaft_diameter=o.ship_beam_m / 3, head_length=o.ship_length_m / 2,
                                         head_diameter=o.ship_beam_m, color=s.color(c)).encode() for c in palette],
                       colour)
        with p.where(~static), p.message(8):
            with p.message(1):
                _p_pose(p, x, y, heading)
            p.const_by([m.CubePrimitive(size=s.cube_size, color=s.color(c)).encode() for c in palette], colour)
        if static.any():
            with p.where(static), p.message(10):
                with p.message(1):
                    _p_pose(p, x, y, heading)
                p.const(m.CylinderPrimitive(size=s.cylinder_size, bottom_scale=1.0, top_scale=1.0,
                                            color=s.color(STATIC_RGBA)).encode())
        with p.message(13):
            with p.message(1):
                _p_pose(p, x, y + o.ship_length_m, 90.0, 40.0)
            p.const(m.TextPrimitive(billboard=True, font_size=14.0, scale_invariant=True,
                                    color=s.color((1, 1, 1, 1))).encode())
            p.string(6, labels)
    return pb.group(p.run(), np.full(n, n_ships))


@dataclass(frozen=True)
class _Modes:
    """The guidance mode of every step as its label: the distinct labels (`names`) and each
    step's index into them (`step`), so a step's text is looked up, not formatted, per step."""

    names: list[str]
    step: np.ndarray

    @classmethod
    def of(cls, codes: np.ndarray) -> _Modes:
        labels = {mode.value: mode.label for mode in GuidanceMode}
        distinct, step = np.unique(np.asarray(codes, dtype=np.int64), return_inverse=True)
        return cls([labels.get(c, str(c)) for c in distinct.tolist()], step.reshape(-1))

    def per_step(self, texts: list) -> list:
        """texts[i] for the label names[i], at every step."""
        return list(map(texts.__getitem__, self.step.tolist()))


def _labels(g: _Group, modes: _Modes) -> tuple[list[str], list[list[str]]]:
    """Per step, own ship's label (its mode) and each target's (id, encounter, range): the
    constant part of a target's label once per run, its ranges formatted in one pass."""
    own = modes.per_step([f"own ship · {mode}" for mode in modes.names])
    targets = []
    for i in range(g.n_slots):
        text = []
        for r in g.runs:
            head = "".join(f"{x} · " for x in (r.ids[i], r.enc[i]) if x)
            text.append((head.replace("%", "%%") + "%.2f nm\x00") * r.steps.size % tuple(r.tdist[i].tolist()))
        targets.append("".join(text).split("\x00")[:-1])
    return own, targets


def _metrics_messages(traj: Trajectory, g: _Group, modes: _Modes) -> pb.Rows:
    """The reference's per-step metrics dict (METRICS_JSON_SCHEMA) as `mvff.RunMetrics`
    protobuf (`metrics_pb`: JSON null is an absent field), every step."""
    at, n = g.at, g.n
    num = metrics_pb.NUMBER
    p = Program(n)
    p.finite(num["t_min"], g.t_min)
    for key, values in (("heading_deg", g.heading), ("surge_kn", traj.own_surge_kn[at]),
                        ("speed_over_ground_kn", g.speed_over_ground_kn),
                        ("course_over_ground_deg", g.course_over_ground_deg), ("rudder_deg", traj.rudder_deg[at]),
                        ("psi_tk_deg", traj.psi_tk_deg[at]), ("psi_ca_deg", traj.psi_ca_deg[at]),
                        ("psi_d_deg", traj.psi_d_deg[at]), ("cross_track_nm", traj.cross_track_nm[at])):
        p.finite(num[key], values)
    if traj.speed_cmd_kn is not None:
        p.finite(num["speed_cmd_kn"], traj.speed_cmd_kn[at])
    with p.message(num["diagnostics"]):
        # One field per name the batch reports, left out at a step where it is not reported (NaN).
        for i, series in enumerate(traj.diagnostics.values()):
            p.finite(i + 1, series[at])
    labels = sorted(set(modes.names))
    rank = np.asarray([labels.index(name) for name in modes.names], dtype=np.int64)
    p.string_by(num["mode"], [m.encode("utf-8") for m in labels], rank[modes.step])
    p.uint(num["mode_code"], g.modes)
    if g.n_slots:
        ids = [[tid.encode("utf-8") for tid in r.ids] for r in g.runs]
        nearest = np.argmin(g.tdist, axis=0)
        p.string_by(num["nearest_target_id"], [tid for run_ids in ids for tid in run_ids],
                    g.run * g.n_slots + nearest, keep_empty=True)
        of_nearest = (nearest, np.arange(n))
        for key, values in (("nearest_distance_nm", g.tdist), ("nearest_dcpa_nm", g.dcpa),
                            ("nearest_tcpa_min", g.tcpa)):
            p.finite(num[key], values[of_nearest])
        tnum = metrics_pb.TARGET_NUMBER
        for i in range(g.n_slots):
            with p.message(num["targets"]):
                # proto3: an empty id is left out; the encounter is optional: set, even when empty.
                p.const_by([_ld(tnum["id"], run_ids[i]) if run_ids[i] else b"" for run_ids in ids], g.run)
                p.const_by([b"" if r.enc[i] is None else _ld(tnum["encounter"], r.enc[i].encode("utf-8"))
                            for r in g.runs], g.run)
                p.finite(tnum["distance_nm"], g.tdist[i])
                p.finite(tnum["dcpa_nm"], g.dcpa[i])
                p.finite(tnum["tcpa_min"], g.tcpa[i])
    return p.run()


def _ld(field: int, payload: bytes) -> bytes:
    """A length-delimited field (tag, varint length, payload) of a constant part."""
    n, head = len(payload), bytearray([field << 3 | pb.LENGTH])
    while n >= 0x80:
        head.append(n & 0x7F | 0x80)
        n >>= 7
    head.append(n)
    return bytes(head) + payload


def track_blocks(n_updates: int) -> int:
    """Updates per block of the tracks and path (format 3): the part up to the block boundary is
    re-sent once per block and the recent part at every update, so a run sends about
    P / 2 * (U / B + B) points for P points and U updates, least at B = sqrt(U) (200 updates:
    14 per block, 7x fewer points than re-sending the whole track at every update)."""
    return max(1, round(math.sqrt(n_updates)))


def track_stride(n_steps: int, max_points: int) -> int:
    """Every `stride`-th step of a run is a track point (plus the current one): one stride for
    the whole run, so the points already sent stay points (format 3; format 2 widened the stride
    as the run went on, which re-sends need)."""
    return max(1, math.ceil(n_steps / max_points))


class _Polyline:
    """Encoded items (points, poses: one repeated field each) of several lines on the stride grid
    of a run, in one blob, and the byte spans of it the two parts send: items[0..b] up to a
    boundary step b on the grid, and items[b..j] (grid points, then step j when off the grid)
    since it. Line l's grid items come first in the blob, then (stride > 1) all its items."""

    def __init__(self, lines: list[pb.Rows], stride: int):
        self.stride = stride
        parts, self.grid, self.full = [], [], []
        base = 0
        for rows in lines:
            on_grid = rows if stride == 1 else pb.take(rows, np.arange(0, rows.n, stride))
            parts.append(on_grid.data)
            self.grid.append(base + on_grid.offsets)
            base += on_grid.data.size
            if stride > 1:
                parts.append(rows.data)
                self.full.append(base + rows.offsets)
                base += rows.data.size
        self.blob = np.concatenate(parts).tobytes() if parts else b""

    def upto(self, line: int, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Spans of items[0..b] (b on the grid)."""
        grid = self.grid[line]
        return np.full(b.size, grid[0]), grid[b // self.stride + 1]

    def since(self, line: int, b: np.ndarray, j: np.ndarray) -> tuple[np.ndarray, ...]:
        """Spans of the grid items b..j and of item j when it is off the grid (else empty)."""
        s, grid = self.stride, self.grid[line]
        start, end = grid[b // s], grid[j // s + 1]
        if s == 1:
            return start, end, end, end
        full, off = self.full[line], j % s != 0
        return start, end, np.where(off, full[j], end), np.where(off, full[j + 1], end)


def _track_boundaries(updates: np.ndarray, stride: int, block: int) -> np.ndarray:
    """The boundary step of each update: the last grid step at or before the update that began
    its block (every `block`-th update)."""
    first = updates[(np.arange(updates.size) // block) * block]
    return stride * (first // stride)


def _recent_from(b: np.ndarray, j: np.ndarray) -> np.ndarray:
    """Where the recent part of an update at step j starts: its boundary step b (a test moves it
    to show that parts which do not join are refused)."""
    return b


@dataclass(frozen=True)
class _Tracks:
    """The tracks and path of a run's update steps (indices into its active steps): the parts up
    to the boundary at the boundary updates, the recent parts at every update; encoded."""

    updates: np.ndarray
    boundary: np.ndarray        # bool per update
    upto: pb.Rows               # one SceneUpdate per boundary update
    recent: pb.Rows             # one SceneUpdate per update
    path_upto: pb.Rows
    path_recent: pb.Rows


def _rows_between(rows: pb.Rows, a: int, b: int) -> pb.Rows:
    """Rows a..b-1 of a row set."""
    off = rows.offsets
    return pb.Rows(rows.data[off[a]:off[b]], off[a:b + 1] - off[a])


@dataclass(frozen=True)
class _TrackPlan:
    """A run's update steps, their boundaries (the last grid step at or before each B-th
    update) and its lines and poses on its stride grid: what its tracks and path send."""

    j: np.ndarray
    b: np.ndarray
    recent_from: np.ndarray
    boundary: np.ndarray
    lines: _Polyline
    poses: _Polyline
    ns: np.ndarray              # the log time of each update


def _group_tracks(s: _Scene, g: _Group, o: McapOptions) -> list[_Tracks]:
    """The tracks and path of every run of a group at its update steps, each kind of message
    (tracks and path, up to the boundary and recent) encoded for all the runs at once."""
    m = s.m
    line_head = m.LinePrimitive(pose=s.pose(0.0, 0.0), thickness=2.0, scale_invariant=True).encode()
    # Each run's lines: own ship's track, then each moving target's.
    lines_of = [[("track/own_ship", run.own_x, run.own_y, OWN_RGBA)]
                + [(f"track/{tid}", run.tx[i], run.ty[i], TARGET_RGBA)
                   for i, tid in enumerate(run.ids) if not run.is_static[i]] for run in g.runs]
    flat = [line for lines in lines_of for line in lines]
    p = Program(sum(line[1].size for line in flat))
    with p.message(5):
        p.double(1, np.concatenate([line[1] for line in flat]))
        p.double(2, np.concatenate([line[2] for line in flat]))
    points = p.run()
    p = Program(g.n)
    with p.message(3):
        _p_pose(p, g.own_x, g.own_y, g.heading)
    poses = p.run()
    heads = [m.SceneEntity(frame_id=WORLD_FRAME, id=line[0]).encode() for line in flat]
    colors = [_pb_field(6, s.color(line[3])) for line in flat]
    first_line = np.cumsum([0] + [len(lines) for lines in lines_of]).tolist()
    point_end = np.cumsum([0] + [line[1].size for line in flat]).tolist()

    plans = []
    for r, run in enumerate(g.runs):
        j = np.asarray(sorted(run.update_at), dtype=np.int64)
        stride = track_stride(run.steps.size, o.track_points_max)
        block = track_blocks(j.size)
        b = _track_boundaries(j, stride, block)
        lines = _Polyline([_rows_between(points, point_end[i], point_end[i + 1])
                           for i in range(first_line[r], first_line[r + 1])], stride)
        plans.append(_TrackPlan(j, b, _recent_from(b, j), np.arange(j.size) % block == 0, lines,
                                _Polyline([_rows_between(poses, g.bounds[r], g.bounds[r + 1])], stride), run.ns[j]))
    line_base = np.cumsum([0] + [len(plan.lines.blob) for plan in plans]).tolist()
    pose_base = np.cumsum([0] + [len(plan.poses.blob) for plan in plans]).tolist()
    line_blob = b"".join(plan.lines.blob for plan in plans)
    pose_blob = b"".join(plan.poses.blob for plan in plans)

    def updates(plan: _TrackPlan, upto: bool) -> np.ndarray:
        return np.flatnonzero(plan.boundary) if upto else np.arange(plan.j.size)

    def scenes(upto: bool) -> list[pb.Rows]:
        """One SceneUpdate per update (boundary updates only when `upto`) of every run: an
        entity per line, its points the part up to the boundary or the recent part."""
        ts, key, cuts, counts = [], [], [], []
        for r, plan in enumerate(plans):
            at, n_lines = updates(plan, upto), first_line[r + 1] - first_line[r]
            spans = [plan.lines.upto(i, plan.b[at]) if upto else plan.lines.since(i, plan.recent_from, plan.j)
                     for i in range(n_lines)]
            cut = [np.stack([sp[c] for sp in spans], axis=1).reshape(-1) for c in range(len(spans[0]))]
            cuts.append([c + line_base[r] for c in _within(cut, len(plan.lines.blob))])
            ts.append(np.repeat(plan.ns[at], n_lines))
            key.append(first_line[r] + np.tile(np.arange(n_lines), at.size))
            counts.append(np.full(at.size, n_lines))
        key_all = np.concatenate(key)
        p = Program(key_all.size)
        with p.message(2):
            with p.message(1):
                _p_ts(p, np.concatenate(ts))
            p.const_by(heads, key_all)
            with p.message(11):
                p.const(line_head)
                _p_spans(p, line_blob, cuts)
                p.const_by(colors, key_all)
        return _split_rows(pb.group(p.run(), np.concatenate(counts)), [c.size for c in counts])

    def paths(upto: bool) -> list[pb.Rows]:
        """Own ship's path as PosesInFrame per update (boundary updates only when `upto`)."""
        ts, cuts = [], []
        for r, plan in enumerate(plans):
            at = updates(plan, upto)
            spans = plan.poses.upto(0, plan.b[at]) if upto else plan.poses.since(0, plan.recent_from, plan.j)
            cuts.append([c + pose_base[r] for c in _within(list(spans), len(plan.poses.blob))])
            ts.append(plan.ns[at])
        p = Program(sum(t.size for t in ts))
        with p.message(1):
            _p_ts(p, np.concatenate(ts))
        p.const(_ld(2, WORLD_FRAME.encode()))
        _p_spans(p, pose_blob, cuts)
        return _split_rows(p.run(), [t.size for t in ts])

    upto, recent, path_upto, path_recent = scenes(True), scenes(False), paths(True), paths(False)
    return [_Tracks(plan.j, plan.boundary, upto[r], recent[r], path_upto[r], path_recent[r])
            for r, plan in enumerate(plans)]


def _p_spans(p: Program, blob: bytes, cuts: list[list[np.ndarray]]) -> None:
    """The spans of `blob` per row: each run's span columns (start, end, start, end, ...), the
    runs' rows one after the other."""
    cut = [np.concatenate([c[i] for c in cuts]) for i in range(len(cuts[0]))]
    for c in range(0, len(cut), 2):
        p.span(blob, cut[c], cut[c + 1])


def _within(cut: list[np.ndarray], size: int) -> list[np.ndarray]:
    """Span columns (start, end, start, end, ...) of one run, checked to lie in its own blob of
    `size` bytes: the group's blob joins the runs', where a span past its run's end would read
    the next run's bytes without an error."""
    for start, end in zip(cut[::2], cut[1::2]):
        if start.size and (start.min() < 0 or end.max() > size or (end < start).any()):
            raise ValueError("a track span outside its run's points")
    return cut


def _split_rows(rows: pb.Rows, sizes: Sequence[int]) -> list[pb.Rows]:
    """Rows cut into consecutive parts of the given sizes (views of them)."""
    ends = np.cumsum([0, *sizes]).tolist()
    return [_rows_between(rows, ends[i], ends[i + 1]) for i in range(len(sizes))]


def _event_log(ev: Mapping[str, Any], s: _Scene, run: _RunSteps, start_time_ns: int) -> tuple[Any, int]:
    """One oracle event as a foxglove Log and its log time: at its t_min (the run's end when
    untimed), never before the first step; ERROR unless it passed. Both writers' rule."""
    msg = s.m
    t_ev = ev["t_min"] if ev["t_min"] is not None else float(run.t_min[-1])
    t_ns = max(int(run.ns[0]), start_time_ns + int(round(t_ev * NS_PER_MIN)))
    level = msg.LogLevel.Info if ev.get("passed") is True else msg.LogLevel.Error
    return msg.Log(timestamp=s.ts(t_ns), level=level, message=_event_text(ev), name=f"oracle/{ev['name']}"), t_ns


def _event_messages(events: list[dict[str, Any]], s: _Scene, run: _RunSteps, start_time_ns: int):
    """The oracle events (sorted by time, untimed last) as (Log message, log time, the step it
    is logged before). An event timed t is logged before the first step j with
    t <= t_min[j] - 1e-9 (so one timed exactly at a step comes after that step's messages), an
    untimed one after the last step: the reference's order (`mcap_reference._EventLog`)."""
    timed = [ev["t_min"] for ev in events if ev["t_min"] is not None]
    before = np.concatenate([np.searchsorted(run.t_min - 1e-9, timed, side="left"),
                             np.full(len(events) - len(timed), run.steps.size)]).astype(int).tolist()
    logs = (_event_log(ev, s, run, start_time_ns) for ev in events)
    return [(log.encode(), t_ns, b) for (log, t_ns), b in zip(logs, before)]


# The encoded recording's topics, by index (`_ordered_messages` gives each message's), with
# their message types' schemas (the SDK's) and the metrics' own (`metrics_pb`).
_STATIC, _TF, _SHIPS, _FIX, _METRICS, _TRACKS, _TRACKS_RECENT, _PATH, _PATH_RECENT, _ORACLE = range(10)


@functools.lru_cache(maxsize=64)
def _container_topics(diagnostic_names: tuple[str, ...]) -> tuple[Topic, ...]:
    foxglove, _, m, _ = _fg()

    def topic(name: str, schema) -> Topic:
        return Topic(name, "protobuf", schema.name, schema.encoding, schema.data)

    scene, poses = _schema(foxglove, m.SceneUpdate), _schema(foxglove, m.PosesInFrame)
    return (topic(TOPIC_SCENE_STATIC, scene), topic(TOPIC_TF, _schema(foxglove, m.FrameTransform)),
            topic(TOPIC_SCENE_SHIPS, scene), topic(TOPIC_FIX, _schema(foxglove, m.LocationFix)),
            topic(TOPIC_METRICS, _metrics_schema(foxglove, diagnostic_names)), topic(TOPIC_SCENE_TRACKS, scene),
            topic(TOPIC_SCENE_TRACKS_RECENT, scene), topic(TOPIC_PATH, poses), topic(TOPIC_PATH_RECENT, poses),
            topic(TOPIC_ORACLE_LOG, _schema(foxglove, m.Log)))


def _ordered_messages(s: _Scene, run: _RunSteps, encoded: _Encoded, events: list[dict[str, Any]], o: McapOptions,
                      static_scene: bytes) -> tuple[np.ndarray, np.ndarray, Messages]:
    """Every message of a run, encoded for all steps at once (`encoded`), in the reference's
    order: the static scene, then per step the events due, the frame transform, ships, fix,
    metrics and, at an update step, the tracks and path. Returns each message's topic (an index
    of `_container_topics`), its log time and the messages, as spans of one blob (the encoders'
    rows end to end: no bytes object a message)."""
    tf, ships, fix, metrics, tracks = encoded.tf, encoded.ships, encoded.fix, encoded.metrics, encoded.tracks
    pending = _event_messages(events, s, run, o.start_time_ns)
    # Format 3's order (the reference's, the recent parts after the boundary parts of their
    # kind) as one sort: a message of step j has the key 9 j + its place in the
    # step (the events due before the step 0, tf 1, ships 2, fix 3, metrics 4, tracks 5, recent
    # tracks 6, path 7, recent path 8; an event due after the last step, 9 n); ties keep their
    # order.
    n, updates = tf.n, np.asarray(tracks.updates, dtype=np.int64)
    every = np.arange(n, dtype=np.int64)
    at_boundary = updates[tracks.boundary]
    kinds = [  # (topic, messages, their steps)
        (_ORACLE, pb.from_bytes([data for data, _, _ in pending]), [before for _, _, before in pending]),
        (_TF, tf, every), (_SHIPS, ships, every), (_FIX, fix, every), (_METRICS, metrics, every),
        (_TRACKS, tracks.upto, at_boundary), (_TRACKS_RECENT, tracks.recent, updates),
        (_PATH, tracks.path_upto, at_boundary), (_PATH_RECENT, tracks.path_recent, updates),
    ]
    for _, rows, steps in kinds:
        if rows.n != len(steps):      # the arrays below would pair the wrong times
            raise ValueError(f"{rows.n} messages for {len(steps)} steps")
    keys = np.concatenate([9 * np.asarray(steps, dtype=np.int64) + place
                           for place, (_, _, steps) in enumerate(kinds)])
    by_key = np.argsort(keys, kind="stable")
    topic_of = np.repeat(np.array([t for t, _, _ in kinds], dtype=np.int64), [rows.n for _, rows, _ in kinds])[by_key]
    step_ns = np.asarray(run.ns, dtype=np.int64)
    times = np.concatenate([np.asarray([t for _, t, _ in pending], dtype=np.int64),
                            *(step_ns[np.asarray(steps, dtype=np.int64)] for _, _, steps in kinds[1:])])[by_key]
    # One blob: the static scene, then each kind's rows; message k of the kinds' order starts
    # at offsets[k + 1].
    all_rows = [pb.from_bytes([static_scene])] + [rows for _, rows, _ in kinds]
    blob = np.concatenate([rows.data[:rows.offsets[-1]] for rows in all_rows])
    offsets = np.zeros(1 + sum(rows.n for rows in all_rows), dtype=np.int64)
    np.cumsum(np.concatenate([rows.lengths for rows in all_rows]), out=offsets[1:])
    order = np.r_[0, 1 + by_key]
    return (np.r_[np.int64(_STATIC), topic_of], np.r_[step_ns[0], times],
            Messages(blob, offsets[order], offsets[order + 1]))


@functools.lru_cache(maxsize=64)
def _metrics_schema(foxglove, diagnostic_names: tuple[str, ...]):
    return foxglove.Schema(name=METRICS_SCHEMA_NAME, encoding="protobuf",
                           data=metrics_pb.schema_bytes(diagnostic_names))


@functools.lru_cache(maxsize=None)
def _schema(foxglove, message_type):
    # Built once per message type: the SDK's get_schema() serialises the descriptor on every call.
    schema = message_type.get_schema()
    return foxglove.Schema(name=schema.name, encoding=schema.encoding, data=schema.data)


def _records(sc, t0: int, toml_text: str, run_meta: dict[str, Any],
             mcap_format: int = MCAP_FORMAT_VERSION) -> tuple[list[Attached], list[tuple[str, dict[str, str]]]]:
    """The scenario attachments and the metadata records (run, versions)."""
    attachments = [Attached("scenario.toml", "application/toml", t0, t0, toml_text.encode("utf-8")),
                   Attached("scenario.json", "application/json", t0, t0, sc.canonical_json().encode("utf-8"))]
    run_meta = {"scenario_id": sc.id, "seed": str(sc.seed), **run_meta}
    metadata = [
        ("mvff.run", {str(key): v if isinstance(v, str) else json.dumps(v, default=str) for key, v in run_meta.items()}),
        ("mvff.versions", {
            **{key: str(v) for key, v in versions().items()},
            "mcap_format": str(mcap_format),
            "foxglove_sdk": _dist_version("foxglove-sdk"),
            "frames": f"{WORLD_FRAME}: x=east y=north z=up [m]; {OWN_SHIP_FRAME}: x=bow z=up [m]",
            "time": "log_time = start_time_ns + t_min * 60 s",
        }),
    ]
    return attachments, metadata


def _write(tmp: Path, traj: Trajectory, p: _Prepared, run: _RunSteps, o: McapOptions,
           encoded: _Encoded | None) -> None:
    """One recording into `tmp`: the encoded messages (format 4) in one pass
    (`mcap_container`), or with the reference writer (format 2, the SDK's typed channels) when
    `encoded` is None."""
    foxglove, ch, msg, _ = _fg()
    sc = traj.scenarios[p.k]
    s = _Scene(msg, o)
    t0 = int(run.ns[0])
    attachments, metadata = _records(sc, t0, p.toml_text, p.run_meta,
                                     REFERENCE_FORMAT_VERSION if encoded is None else MCAP_FORMAT_VERSION)
    if encoded is not None:
        topic_of, times, messages = _ordered_messages(s, run, encoded, p.events, o,
                                                      _static_scene_bytes(s, sc, t0, run.own_x[0], run.own_y[0]))
        write_mcap(tmp, _container_topics(tuple(traj.diagnostics)), topic_of, times, messages, attachments, metadata,
                   library=_library())
        return
    from harness.storage.mcap_reference import log_run

    ctx = foxglove.Context()
    writer = foxglove.open_mcap(str(tmp), allow_overwrite=False, context=ctx, writer_options=writer_options())
    try:
        log_run(foxglove, ch, ctx, s, traj, p.k, run, p.events, o, _static_scene(s, sc, t0, run.own_x[0], run.own_y[0]))
        for a in attachments:
            writer.attach(log_time=a.log_time_ns, create_time=a.create_time_ns, name=a.name, media_type=a.media_type,
                          data=a.data)
        for name, values in metadata:
            writer.write_metadata(name, values)
    finally:
        writer.close()


@functools.lru_cache(maxsize=1)
def _library() -> str:
    """The Header record's writer name: this writer and the mcap library that serialises its records."""
    return f"mvff-harness/{versions()['mvff']} mcap-python/{_dist_version('mcap')}"


@functools.lru_cache(maxsize=1)
def writer_options():
    """The SDK's MCAP writer options of every recording (see CHUNK_BYTES), built once: the SDK
    reads them at open_mcap and a file written with them again is the same bytes."""
    # zstd level 2: the same 40 recordings' messages logged with each level, alternating three
    # times: 3.4-3.5 CPU ms a recording at level 2, 3.1-3.3 at level 1, 3.6-4.0 at the default
    # (3), all within 0.2 % of 157.6 KiB. Level 1 is not taken: on 2 of the 7 runs of
    # tests/harness/storage/recording_runs.py it makes format 3 larger than format 2.
    return _fg()[3](chunk_size=CHUNK_BYTES, compression_threads=0, compression_level=2)


def _sdk_os_error(text: str, first: str | None) -> OSError:
    """The OSError of a failed SDK write: ENOSPC when the SDK's first error was a full disk."""
    if first is not None and ("StorageFull" in first or "No space left" in first):
        return OSError(errno.ENOSPC, "No space left on device")
    cause = f" (first SDK error: {first[:300]})" if first else ""
    return OSError(errno.EIO, text.splitlines()[0][:300] + cause)


@functools.lru_cache(maxsize=None)
def _dist_version(dist: str) -> str:
    try:
        return importlib_metadata.version(dist)
    except importlib_metadata.PackageNotFoundError:
        return "unknown"


def _static_scene(s: _Scene, sc, t_ns: int, own_x0: float, own_y0: float):
    """The static scene as a message (the reference writer's): the route, then the CA circle."""
    return s.m.SceneUpdate(entities=[_route(s, sc, t_ns, own_x0, own_y0),
                                     _ca_circle(s, t_ns, sc.own_ship.navigator.ca_radius_nm)])


def _static_scene_bytes(s: _Scene, sc, t_ns: int, own_x0: float, own_y0: float) -> bytes:
    """`_static_scene` encoded: a SceneUpdate of two entities is their two field-2 entries, and
    the circle's (72 points) is the same for every run of one radius and start time, so it is
    encoded once (tests/harness/storage/test_mcap_fast.py: the same bytes as the reference's)."""
    return (_pb_field(2, _route(s, sc, t_ns, own_x0, own_y0))
            + _ca_circle_field(s.o, t_ns, sc.own_ship.navigator.ca_radius_nm))


@functools.lru_cache(maxsize=256)
def _ca_circle_field(o: McapOptions, t_ns: int, radius_nm: float) -> bytes:
    return _pb_field(2, _ca_circle(_Scene(_fg()[2], o), t_ns, radius_nm))


def _route(s: _Scene, sc, t_ns: int, own_x0: float, own_y0: float):
    m = s.m
    wp_x = [own_x0] + [p.east_nm * METRES_PER_NM for p in sc.own_ship.waypoints]
    wp_y = [own_y0] + [p.north_nm * METRES_PER_NM for p in sc.own_ship.waypoints]
    return m.SceneEntity(
        timestamp=s.ts(t_ns), frame_id=WORLD_FRAME, id="route",
        lines=[s.line(s.points(wp_x, wp_y), ROUTE_RGBA, thickness=1.5)],
        spheres=[m.SpherePrimitive(pose=s.pose(x, y), size=m.Vector3(x=150.0, y=150.0, z=150.0),
                                   color=s.color(ROUTE_RGBA)) for x, y in zip(wp_x[1:], wp_y[1:])],
        texts=[m.TextPrimitive(pose=s.pose(x, y + 200.0, 90.0, 40.0), billboard=True, font_size=12.0,
                               scale_invariant=True, color=s.color(ROUTE_RGBA), text=f"WP{i + 1}")
               for i, (x, y) in enumerate(zip(wp_x[1:], wp_y[1:]))],
    )


def _ca_circle(s: _Scene, t_ns: int, radius_nm: float):
    m = s.m
    r_m = radius_nm * METRES_PER_NM
    a = np.linspace(0.0, 2.0 * np.pi, s.o.circle_segments, endpoint=False)
    return m.SceneEntity(
        timestamp=s.ts(t_ns), frame_id=OWN_SHIP_FRAME, id="ca_circle", frame_locked=True,
        lines=[s.line(s.points(r_m * np.cos(a), r_m * np.sin(a)), CIRCLE_RGBA, loop=True)],
        texts=[m.TextPrimitive(pose=s.pose(0.0, r_m, 90.0, 40.0), billboard=True, font_size=12.0, scale_invariant=True,
                               color=s.color(CIRCLE_RGBA), text=f"CA circle {radius_nm:g} nm")],
    )
