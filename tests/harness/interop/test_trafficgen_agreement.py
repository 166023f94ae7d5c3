"""The project's encounter classifier agrees with the type trafficgen was asked to generate.

Each fixture's `description` lists the intended type of each target, in target order (see
tests/data/trafficgen/README.md). Classified at t=0 from own ship's view, with own ship on its
initial heading and speed and each target on the course and speed of its first leg.
"""

from __future__ import annotations

import math
import re
from pathlib import Path

import pytest

from harness.interop import load_situation

classify_mod = pytest.importorskip("harness.encounters.classify")
types_mod = pytest.importorskip("harness.encounters.types")

DATA = Path(__file__).parents[2] / "data" / "trafficgen"
FIXTURES = sorted(DATA.glob("*.json"))
TYPE_RE = re.compile(r"\b(head-on|overtaking-give-way|overtaking-stand-on|crossing-give-way|crossing-stand-on)\b")


def _target_state(obstacle):
    if obstacle.route is None:
        return obstacle.north_nm, obstacle.east_nm, obstacle.course_deg, obstacle.speed_kn
    first, second = obstacle.route[0], obstacle.route[1]
    course = math.degrees(math.atan2(second.east_nm - first.east_nm, second.north_nm - first.north_nm)) % 360.0
    return first.north_nm, first.east_nm, course, first.speed_kn


@pytest.mark.parametrize("path", FIXTURES, ids=lambda p: p.name)
def test_classifier_agrees_with_intended_type(path: Path) -> None:
    scenario = load_situation(path)
    intended = TYPE_RE.findall(scenario.description)
    assert len(intended) == len(scenario.obstacles), "fixture description must name every target's type"
    own = scenario.own_ship
    for obstacle, want in zip(scenario.obstacles, intended):
        north, east, course, speed = _target_state(obstacle)
        code = classify_mod.classify(
            own.north_nm, own.east_nm, own.heading_deg, own.speed_kn,
            north, east, course, speed, False,
        )
        got = types_mod.encounter_type(int(code))
        assert got.value == want, f"{path.name} target {obstacle.id}"


COLREG_NAMES = ["head-on", "overtaking-give-way", "overtaking-stand-on", "crossing-give-way", "crossing-stand-on"]


@pytest.mark.slow
@pytest.mark.parametrize("encounter", COLREG_NAMES)
def test_classifier_agrees_on_random_trafficgen_situations(encounter: str, tmp_path: Path) -> None:
    """trafficgen draws beta, speed and vector time itself; every situation it finds must classify
    as asked (seeded: trafficgen draws from the `random` module)."""
    import json
    import random

    tg = pytest.importorskip("trafficgen.ship_traffic_generator")
    tg_write = pytest.importorskip("trafficgen.write_traffic_situation_to_file")
    settings_file = Path(tg.__file__).parent / "settings" / "encounter_settings.json"
    situation = {
        "title": encounter, "description": encounter, "numSituations": 12,
        "ownShip": {"initial": {"position": {"lat": 58.0, "lon": 10.0}, "sog": 10.0, "cog": 0.0, "heading": 0.0}},
        "encounters": [{"desiredEncounterType": encounter, "vectorTime": [10.0, 30.0]}],
    }
    (tmp_path / "in.json").write_text(json.dumps(situation))
    state = random.getstate()
    try:
        random.seed(20040601)
        generated = tg.generate_traffic_situations(
            tmp_path / "in.json", DATA / "inputs" / "own_ship.json", DATA / "inputs" / "targets", settings_file,
        )
    finally:
        random.setstate(state)
    tg_write.write_traffic_situations_to_json_file(generated, tmp_path / "out")
    found = 0
    for path in sorted((tmp_path / "out").glob("*.json")):
        scenario = load_situation(path)
        own = scenario.own_ship
        for obstacle in scenario.obstacles:
            north, east, course, speed = _target_state(obstacle)
            code = classify_mod.classify(
                own.north_nm, own.east_nm, own.heading_deg, own.speed_kn, north, east, course, speed, False,
            )
            assert types_mod.encounter_type(int(code)).value == encounter, path.name
            found += 1
    assert found >= 6  # trafficgen gives up on some draws; most succeed
