"""MCAP recordings: Foxglove types, frames in metres, decodes with CRCs, passes pymcap-cli doctor."""

from __future__ import annotations

import json
import math
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from mcap.reader import make_reader

from mvff.errors import InputError
from mvff.scenario_io import scenario_from_dict
from mvff.units import METRES_PER_NM, ne_nm_to_latlon

from harness.storage import McapOptions, read_run_mcap, topics, write_run_mcap
from harness.storage.recording_state import states

from storage_fakes import fake_cpa, fake_encounters, fake_trajectory, without_targets


def cpa_of(traj, index: int) -> dict[str, np.ndarray]:
    """write_run_mcap's tcpa_min and dcpa_nm for run `index`, as the store passes them."""
    return {k: v[index] for k, v in fake_cpa(traj).items()}

EVENTS = [
    {"name": "min-passing-distance", "t_min": 12.0, "expected": ">= 1.0 nm", "actual": 0.4, "margin": -0.6,
     "units": "nm", "target": "t0", "passed": False},
    {"name": "goal-reached", "t_min": None, "expected": "goal reached", "passed": False},
]


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    traj = fake_trajectory(3, n_steps=41)
    _, per_target = fake_encounters(traj)
    path = tmp_path_factory.mktemp("mcap") / "run.mcap"
    write_run_mcap(path, traj, 1, **cpa_of(traj, 1), oracle_events=EVENTS, metadata={"run_id": "fake-0001:c:0", "code_version": "t"},
                   target_encounters=list(per_target[1]))
    return traj, path, read_run_mcap(path)


def test_topics_and_foxglove_schemas(recording):
    traj, _, run = recording
    assert run.schema_by_topic == {
        topics.TOPIC_TF: "foxglove.FrameTransform",
        topics.TOPIC_SCENE_STATIC: "foxglove.SceneUpdate",
        topics.TOPIC_SCENE_SHIPS: "foxglove.SceneUpdate",
        topics.TOPIC_SCENE_TRACKS: "foxglove.SceneUpdate",
        topics.TOPIC_SCENE_TRACKS_RECENT: "foxglove.SceneUpdate",
        topics.TOPIC_PATH: "foxglove.PosesInFrame",
        topics.TOPIC_PATH_RECENT: "foxglove.PosesInFrame",
        topics.TOPIC_FIX: "foxglove.LocationFix",
        topics.TOPIC_METRICS: topics.METRICS_SCHEMA_NAME,
        topics.TOPIC_ORACLE_LOG: "foxglove.Log",
    }
    n_active = int(traj.active()[1].sum())
    for topic in (topics.TOPIC_TF, topics.TOPIC_SCENE_SHIPS, topics.TOPIC_FIX, topics.TOPIC_METRICS):
        assert len(run.messages[topic]) == n_active
    assert len(run.messages[topics.TOPIC_SCENE_STATIC]) == 1


def test_transforms_are_metres_east_north(recording):
    traj, _, run = recording
    steps = np.flatnonzero(traj.active()[1])
    tfs = run.messages[topics.TOPIC_TF]
    for (log_ns, tf), j in zip(tfs, steps):
        assert log_ns == round(traj.t_min[j] * 60e9)
        assert tf.parent_frame_id == topics.WORLD_FRAME and tf.child_frame_id == topics.OWN_SHIP_FRAME
        assert tf.translation.x == pytest.approx(traj.own_east_nm[1, j] * METRES_PER_NM)
        assert tf.translation.y == pytest.approx(traj.own_north_nm[1, j] * METRES_PER_NM)
        yaw = 2 * math.atan2(tf.rotation.z, tf.rotation.w)
        assert math.degrees(yaw) == pytest.approx(90.0 - traj.own_heading_deg[1, j])


def test_location_fix_from_scenario_origin(recording):
    traj, _, run = recording
    sc = traj.scenarios[1]
    j = 7
    _, fix = run.messages[topics.TOPIC_FIX][j]
    lat, lon = ne_nm_to_latlon(traj.own_north_nm[1, j], traj.own_east_nm[1, j], sc.origin.lat_deg, sc.origin.lon_deg)
    assert fix.latitude == pytest.approx(float(lat), abs=1e-12)
    assert fix.longitude == pytest.approx(float(lon), abs=1e-12)
    assert 59.8 < fix.latitude < 60.5


def test_scene_holds_ships_circle_and_route(recording):
    traj, _, run = recording
    sc = traj.scenarios[1]
    _, static = run.messages[topics.TOPIC_SCENE_STATIC][0]
    by_id = {e.id: e for e in static.entities}
    circle = by_id["ca_circle"]
    assert circle.frame_id == topics.OWN_SHIP_FRAME and circle.frame_locked
    radii = {round(math.hypot(p.x, p.y), 6) for p in circle.lines[0].points}
    assert radii == {round(sc.own_ship.navigator.ca_radius_nm * METRES_PER_NM, 6)}
    route = by_id["route"].lines[0].points
    assert (route[-1].x, route[-1].y) == pytest.approx((sc.own_ship.waypoints[-1].east_nm * METRES_PER_NM,
                                                         sc.own_ship.waypoints[-1].north_nm * METRES_PER_NM))
    _, ships = run.messages[topics.TOPIC_SCENE_SHIPS][5]
    ids = [e.id for e in ships.entities]
    assert ids == ["own_ship"] + [f"target/{o.id}" for o in sc.obstacles]
    target = ships.entities[1]
    assert target.cubes[0].pose.position.x == pytest.approx(traj.target_east_nm[1, 0, 5] * METRES_PER_NM)
    _, per_target = fake_encounters(traj)
    assert per_target[1, 0] in target.texts[0].text
    # the last update shows the whole track: the part up to the boundary joined to the recent part
    _, final = states(recording[1])[-1]
    own_track = next(points for eid, _, points in final.tracks if eid == "track/own_ship")
    steps = np.flatnonzero(traj.active()[1])
    assert own_track == tuple((x * METRES_PER_NM, y * METRES_PER_NM, 0.0) for x, y in
                              zip(traj.own_east_nm[1, steps], traj.own_north_nm[1, steps]))
    frame, poses = final.path
    assert frame == topics.WORLD_FRAME and len(poses) == steps.size
    assert len(run.messages[topics.TOPIC_SCENE_TRACKS]) < len(run.messages[topics.TOPIC_SCENE_TRACKS_RECENT])


def test_metrics_channel_and_oracle_logs(recording):
    traj, _, run = recording
    _, m = run.messages[topics.TOPIC_METRICS][10]
    assert m["t_min"] == traj.t_min[10]
    assert m["rudder_deg"] == pytest.approx(traj.rudder_deg[1, 10])
    assert m["mode"] in {"track-keeping", "escape", "collision-avoidance", "finished"}
    dist = [t["distance_nm"] for t in m["targets"]]
    assert m["nearest_distance_nm"] == min(dist)
    assert {"dcpa_nm", "tcpa_min", "encounter"} <= set(m["targets"][0])
    # The CPA recorded is the one supplied (the run's evaluation's), value for value.
    supplied = cpa_of(traj, 1)
    steps = np.flatnonzero(traj.active()[1])
    for (_, msg), j in zip(run.messages[topics.TOPIC_METRICS], steps):
        slots = np.flatnonzero(traj.target_present[1])
        assert [t["dcpa_nm"] for t in msg["targets"]] == [float(supplied["dcpa_nm"][s, j]) for s in slots]
        assert [t["tcpa_min"] for t in msg["targets"]] == [float(supplied["tcpa_min"][s, j]) for s in slots]
    logs = run.messages[topics.TOPIC_ORACLE_LOG]
    assert [t for t, _ in logs] == [12 * 60_000_000_000, round(traj.t_min[traj.active()[1]][-1] * 60e9)]
    assert logs[0][1].name == "oracle/min-passing-distance"
    assert "margin=-0.6" in logs[0][1].message
    assert logs[0][1].level == 4                             # ERROR in foxglove.Log's LogLevel


def test_attachments_and_metadata(recording):
    traj, _, run = recording
    toml_text = run.attachments["scenario.toml"].decode()
    assert scenario_from_dict(tomllib.loads(toml_text)) == traj.scenarios[1]
    assert json.loads(run.attachments["scenario.json"]) == json.loads(traj.scenarios[1].canonical_json())
    assert run.metadata["mvff.run"]["run_id"] == "fake-0001:c:0"
    assert {"foxglove_sdk", "mvff", "storage_format"} <= set(run.metadata["mvff.versions"])


def test_real_reader_validates_crcs(recording):
    _, path, run = recording
    with open(path, "rb") as fh:
        reader = make_reader(fh, validate_crcs=True)
        summary = reader.get_summary()
        assert summary.statistics.message_count == run.message_count
        assert sum(1 for _ in reader.iter_messages()) == run.message_count


def _doctor() -> str | None:
    exe = Path(sys.executable).with_name("pymcap-cli")
    return str(exe) if exe.exists() else shutil.which("pymcap-cli")


@pytest.mark.skipif(_doctor() is None, reason="pymcap-cli is not installed")
def test_pymcap_cli_doctor_finds_nothing(recording):
    _, path, _ = recording
    out = subprocess.run([_doctor(), "doctor", "--format", "jsonl", str(path)], capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0, out.stdout + out.stderr
    lines = [json.loads(line) for line in out.stdout.splitlines() if line.startswith("{")]
    summary = next(rec for rec in lines if rec.get("type") == "summary")
    assert summary["errors"] == 0 and summary["warnings"] == 0 and summary["complete"], lines


def _corruptions(data: bytes):
    flipped = bytearray(data)
    flipped[len(data) // 2] ^= 0xFF
    early = bytearray(data)
    early[200] ^= 0xFF
    return {"half": data[: len(data) // 2], "tail": data[:-10], "empty": b"", "garbage": b"not an mcap" * 20,
            "flip-middle": bytes(flipped), "flip-early": bytes(early)}


@pytest.mark.parametrize("kind", ["half", "tail", "empty", "garbage", "flip-middle", "flip-early"])
def test_corrupted_mcap_raises_input_error_naming_the_file(recording, tmp_path, kind):
    _, path, _ = recording
    bad = tmp_path / f"{kind}.mcap"
    bad.write_bytes(_corruptions(path.read_bytes())[kind])
    with pytest.raises(InputError) as err:
        read_run_mcap(bad)
    assert str(bad) in str(err.value)


def test_a_flipped_byte_in_a_metadata_record_is_found(recording, tmp_path):
    """Metadata records carry no CRC of their own; the data section's (DataEnd) covers them."""
    _, path, _ = recording
    data = bytearray(path.read_bytes())
    at = data.index(b"log_time = start_time_ns")      # the versions record's "time" value
    data[at] ^= 0x01
    bad = tmp_path / "metadata.mcap"
    bad.write_bytes(bytes(data))
    with pytest.raises(InputError, match="crc"):
        read_run_mcap(bad)


def test_write_is_atomic_and_index_checked(tmp_path):
    traj = fake_trajectory(2, n_steps=11)
    target = tmp_path / "out" / "run.mcap"
    target.parent.mkdir()
    target.write_bytes(b"old")
    write_run_mcap(target, traj, 0, **cpa_of(traj, 0), scenario_toml="# given text\n")
    assert read_run_mcap(target).attachments["scenario.toml"] == b"# given text\n"
    assert [p.name for p in target.parent.iterdir()] == ["run.mcap"]
    with pytest.raises(InputError, match="index"):
        write_run_mcap(tmp_path / "x.mcap", traj, 2, **cpa_of(traj, 1))
    # Another run's CPA shape (or the whole batch's) is refused, naming the argument.
    with pytest.raises(InputError, match="dcpa_nm"):
        write_run_mcap(tmp_path / "x.mcap", traj, 0, tcpa_min=cpa_of(traj, 0)["tcpa_min"],
                       dcpa_nm=fake_cpa(traj)["dcpa_nm"])
    assert not (tmp_path / "x.mcap").exists()


def test_run_without_targets(tmp_path):
    traj = without_targets(fake_trajectory(1, n_steps=5))
    run = read_run_mcap(write_run_mcap(tmp_path / "none.mcap", traj, 0, **cpa_of(traj, 0)))
    _, m = run.messages[topics.TOPIC_METRICS][0]
    assert m["targets"] == [] and m["nearest_distance_nm"] is None
    _, ships = run.messages[topics.TOPIC_SCENE_SHIPS][0]
    assert [e.id for e in ships.entities] == ["own_ship"]


def _yaw_to_compass_deg(q) -> float:
    """The compass direction of a pose's x axis (the writer's yaw is 90 - compass)."""
    return (90.0 - math.degrees(2.0 * math.atan2(q.z, q.w))) % 360.0


def _angle_off_deg(a: float, b: float) -> float:
    return abs((a - b + 180.0) % 360.0 - 180.0)


def test_own_velocity_is_recorded_over_ground_under_a_current(tmp_path):
    """A 3 kn current setting north-east: the recorded speed and the arrow are the ground track's
    (its finite difference), not the 15 kn through the water along the heading."""
    from mvff.sim import SimContext, simulate

    sc = scenario_from_dict({
        "id": "sog-current", "duration_min": 30.0, "dt_min": 0.1,
        "own_ship": {"north_nm": 0.0, "east_nm": 0.0, "heading_deg": 0.0, "speed_kn": 15.0,
                     "waypoints": [{"north_nm": 0.0, "east_nm": 0.0}, {"north_nm": 20.0, "east_nm": 0.0}]},
        "environment": {"current": {"set_deg": 45.0, "drift_kn": 3.0}}})
    traj = simulate([sc], SimContext.default())
    empty = np.zeros((traj.max_targets, traj.n_steps))
    run = read_run_mcap(write_run_mcap(tmp_path / "current.mcap", traj, 0, tcpa_min=empty, dcpa_nm=empty))
    metrics = [m for _, m in run.messages[topics.TOPIC_METRICS]]
    own = [next(e for e in ships.entities if e.id == "own_ship") for _, ships in run.messages[topics.TOPIC_SCENE_SHIPS]]
    vector_h = McapOptions().vector_time_min / 60.0
    dt_h = float(traj.t_min[1] - traj.t_min[0]) / 60.0
    steps = range(150, 250)   # 15 to 25 min: past the start, the ship steering up into the current
    for j in steps:
        # Central difference of the recorded ground track.
        dn = (traj.own_north_nm[0, j + 1] - traj.own_north_nm[0, j - 1]) / (2.0 * dt_h)
        de = (traj.own_east_nm[0, j + 1] - traj.own_east_nm[0, j - 1]) / (2.0 * dt_h)
        ground_kn, ground_deg = math.hypot(dn, de), math.degrees(math.atan2(de, dn)) % 360.0
        water_kn = math.hypot(traj.own_surge_kn[0, j], traj.own_sway_kn[0, j])
        heading = float(traj.own_heading_deg[0, j]) % 360.0
        # The case the old writer got wrong: over ground is neither the water speed nor the heading.
        assert abs(ground_kn - water_kn) > 1.5 and _angle_off_deg(ground_deg, heading) > 5.0
        arrow, cube = own[j].arrows[0], own[j].cubes[0]
        assert arrow.shaft_length / METRES_PER_NM / vector_h == pytest.approx(ground_kn, abs=0.01)
        assert _angle_off_deg(_yaw_to_compass_deg(arrow.pose.orientation), ground_deg) < 0.05
        assert _angle_off_deg(_yaw_to_compass_deg(cube.pose.orientation), heading) < 1e-6
        assert metrics[j]["speed_over_ground_kn"] == pytest.approx(ground_kn, abs=0.01)
        assert _angle_off_deg(metrics[j]["course_over_ground_deg"], ground_deg) < 0.05
    assert len(own) == len(metrics) == int(traj.active()[0].sum()) > max(steps) + 1


@pytest.mark.parametrize("max_points", [1, 2, 7, 500])
def test_tracks_keep_every_stride_th_point_and_the_latest(max_points):
    """The thinned track (slices, for speed) keeps what the recording always kept: indices
    0, stride, 2 stride, ... up to k, then k itself; at most max_points + 1 of them."""
    from harness.storage.mcap_reference import _thinned

    items = list(range(3000))
    for k in [0, 1, 2, 6, 7, 8, 499, 500, 501, 999, 1000, 2999]:
        stride = max(1, math.ceil((k + 1) / max_points))
        expected = sorted(set(range(0, k + 1, stride)) | {k})
        assert _thinned(items, k, max_points) == expected
        assert len(expected) <= max_points + 1
