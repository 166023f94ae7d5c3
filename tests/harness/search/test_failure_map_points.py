"""The failure map reads every stored run's start geometry, routed targets included."""

from __future__ import annotations

from pathlib import Path

from harness.cli import main
from harness.search.failure_map import _start, stored_points
from harness.storage.runs import load_stored_runs

ROOT = Path(__file__).resolve().parents[3]


def test_a_routed_target_starts_at_its_first_route_point_heading_along_its_first_leg():
    o = {"id": "t1", "kind": "moving", "speed_kn": 12.0,
         "route": [{"north_nm": 8.0, "east_nm": 8.0}, {"north_nm": 8.0, "east_nm": -8.0}]}
    assert _start(o) == (8.0, 8.0, 270.0, 12.0)
    assert _start({"id": "s1", "kind": "static", "north_nm": 1.0, "east_nm": 2.0}) == (1.0, 2.0, 0.0, 0.0)


def test_stored_runs_of_a_traffic_scenario_with_a_routed_target_give_map_points(tmp_path):
    scenario = ROOT / "scenarios" / "traffic" / "crossing-mvff-gives-way-to-sbmpc.toml"
    assert main(["run", str(scenario), "--out", str(tmp_path), "--mcap", "none"]) in (0, 1)
    runs = load_stored_runs(tmp_path).runs
    points = stored_points(runs)
    assert points, "no point for a stored run with a routed target"
    assert all(p.rel_course_deg is None or -180.0 <= p.rel_course_deg <= 180.0 for p in points)
