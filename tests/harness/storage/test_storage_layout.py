"""The shipped Foxglove layout: generated from the code, and every topic/field it names exists."""

from __future__ import annotations

import json
from pathlib import Path

from harness.storage import foxglove_layout, layout_json, read_run_mcap, topics, write_run_mcap

from storage_fakes import fake_cpa, fake_trajectory

SHIPPED = Path(__file__).resolve().parents[3] / "reports" / "foxglove_layout.json"


def _leaves(node):
    if isinstance(node, str):
        return [node]
    return _leaves(node["first"]) + _leaves(node["second"])


def test_shipped_layout_is_the_generated_one():
    assert SHIPPED.read_text() == layout_json()


def test_layout_panels_and_references(tmp_path):
    layout = foxglove_layout()
    panels = layout["configById"]
    assert sorted(_leaves(layout["layout"])) == sorted(panels)
    kinds = {pid.split("!")[0] for pid in panels}
    assert {"3D", "Plot", "map", "RosOut", "RawMessages"} <= kinds

    path = tmp_path / "run.mcap"
    traj = fake_trajectory(2, n_steps=6)
    cpa = fake_cpa(traj)
    write_run_mcap(path, traj, 0, tcpa_min=cpa["tcpa_min"][0], dcpa_nm=cpa["dcpa_nm"][0],
                   oracle_events=[{"name": "x", "t_min": 1.0}])
    run = read_run_mcap(path)
    written = set(run.schema_by_topic)
    _, metrics = run.messages[topics.TOPIC_METRICS][0]

    three_d = panels["3D!mvff"]
    assert three_d["followTf"] == topics.OWN_SHIP_FRAME
    _, tf = run.messages[topics.TOPIC_TF][0]
    assert tf.child_frame_id == three_d["followTf"]
    assert set(three_d["topics"]) <= written
    assert panels["map!mvff"]["followTopic"] == topics.TOPIC_FIX
    assert panels["RosOut!oracle"]["topicToRender"] == topics.TOPIC_ORACLE_LOG
    assert panels["RawMessages!metrics"]["topicPath"] in written
    series = [p["value"] for pid, cfg in panels.items() if pid.startswith("Plot!") for p in cfg["paths"]]
    assert {"nearest_distance_nm", "nearest_dcpa_nm", "nearest_tcpa_min", "rudder_deg", "speed_over_ground_kn",
            "speed_cmd_kn"} <= {s.split(".", 1)[1] for s in series}
    for s in series:
        topic, field = s.split(".", 1)
        assert topic in written and field in metrics, s
    json.dumps(layout, allow_nan=False)
