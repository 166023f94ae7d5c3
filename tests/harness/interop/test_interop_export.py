"""Writing imported scenarios as TOML: atomic, and read back equal."""

from __future__ import annotations

import math
import os
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from harness.interop import load_situation, situation_to_scenario, write_scenario_toml
from mvff.errors import InputError
from mvff.scenario_io import load_scenario
from mvff.units import latlon_to_ne_nm, ne_nm_to_latlon

DATA = Path(__file__).parents[2] / "data" / "trafficgen"
FIXTURES = sorted(DATA.glob("*.json"))


@pytest.mark.parametrize("path", FIXTURES, ids=lambda p: p.name)
def test_toml_round_trip(path: Path, tmp_path: Path) -> None:
    scenario = load_situation(path)
    out = write_scenario_toml(scenario, tmp_path / f"{scenario.id}.toml")
    assert load_scenario(out) == scenario
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"{scenario.id}.toml"]


def test_failed_replace_keeps_the_old_file_and_no_temporary(tmp_path: Path, monkeypatch) -> None:
    target = tmp_path / "s.toml"
    target.write_text("old\n")
    scenario = load_situation(DATA / "tg_head_on.json")

    def broken_replace(src, dst):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", broken_replace)
    with pytest.raises(InputError, match="no space left on device"):
        write_scenario_toml(scenario, target)
    assert target.read_text() == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["s.toml"]


def test_missing_directory_writes_nothing(tmp_path: Path) -> None:
    scenario = load_situation(DATA / "tg_head_on.json")
    with pytest.raises(InputError, match="does not exist"):
        write_scenario_toml(scenario, tmp_path / "no" / "s.toml")
    assert list(tmp_path.iterdir()) == []


def test_overwrites_an_existing_file(tmp_path: Path) -> None:
    target = tmp_path / "s.toml"
    target.write_text("old\n")
    scenario = load_situation(DATA / "ms007_head_on.json")
    write_scenario_toml(scenario, target)
    assert load_scenario(target) == scenario


LAT = st.floats(-70.0, 70.0)
LON = st.floats(-179.9, 179.9)
OFFSET_NM = st.floats(-20.0, 20.0)


@given(
    lat0=LAT, lon0=LON,
    target_ne=st.lists(st.tuples(OFFSET_NM, OFFSET_NM, st.floats(0.0, 30.0)), min_size=2, max_size=4),
    own_sog=st.floats(1.0, 30.0),
)
def test_generated_situations_round_trip(tmp_path_factory, lat0, lon0, target_ne, own_sog) -> None:
    """Any situation within tens of nm: target points land where they were put, and TOML is exact."""
    own_goal = ne_nm_to_latlon(5.0, 1.0, lat0, lon0)
    target_ll = [ne_nm_to_latlon(n, e, lat0, lon0) for n, e, _ in target_ne]
    data = {
        "schemaVersion": "0.2.0",
        "title": "generated",
        "ownShip": {"waypoints": [
            {"position": {"lat": lat0, "lon": lon0}, "leg": {"sog": own_sog}},
            {"position": {"lat": float(own_goal[0]), "lon": float(own_goal[1])}, "leg": {"sog": own_sog}},
        ]},
        "targetShips": [{
            "static": {"id": 2},
            "initial": {"heading": 0.0},  # direction if every point coincides
            "waypoints": [
                {"position": {"lat": float(la), "lon": float(lo)}, "leg": {"sog": sog}}
                for (la, lo), (_, _, sog) in zip(target_ll, target_ne)
            ],
        }],
    }
    scenario = situation_to_scenario(data, "generated")
    kept = scenario.obstacles[0].route or []
    for point in kept:
        back = latlon_to_ne_nm(*ne_nm_to_latlon(point.north_nm, point.east_nm, lat0, lon0), lat0, lon0)
        assert math.isclose(float(back[0]), point.north_nm, abs_tol=1e-6)
        assert any(
            math.hypot(point.north_nm - n, point.east_nm - e) < 1e-6 for n, e, _ in target_ne
        )
    path = write_scenario_toml(scenario, tmp_path_factory.mktemp("rt") / "s.toml")
    assert load_scenario(path) == scenario
