"""From a found failure to a regression: the shrunk encounter has round numbers and still fails
the same oracle, and every promoted search regression replays as a failure of its oracle."""

from __future__ import annotations

import pytest

from harness.encounters import Encounter, EncounterType, GenerationConfig, construct_target
from harness.pipeline import HarnessContext
from harness.regressions import default_regressions_dir, load_regression, replay
from harness.search.shrink import promote_one, shrink_failure


@pytest.fixture(scope="module")
def ctx():
    return HarnessContext.default()


def _head_on(heading: float, speed: float, rel_course: float, ratio: float, tcpa: float, dcpa: float) -> Encounter:
    t = construct_target(EncounterType.HEAD_ON, target_id="t1", own_north_nm=0.0, own_east_nm=0.0,
                         own_heading_deg=heading, own_speed_kn=speed, rel_course_deg=rel_course, speed_ratio=ratio,
                         tcpa_min=tcpa, dcpa_nm=dcpa, config=GenerationConfig())
    return Encounter(0.0, 0.0, heading, speed, (t,))


def test_shrunk_failure_is_round_and_still_fails_the_oracle_when_promoted(ctx, tmp_path):
    # The property tests' head-on collision (prop-mvff-head-on-no-collision), turned and blurred.
    found = _head_on(37.3, 14.7, 180.6, 1.03, 21.7, -0.43)
    shrunk = shrink_failure(found, "mvff", "no-collision", ctx)
    p = shrunk.encounter.targets[0].params
    e = shrunk.encounter
    assert e.own_heading_deg % 5 == 0 and e.own_speed_kn % 1 == 0
    assert round(p.tcpa_min % 1, 6) == 0 and round((p.dcpa_nm * 20) % 1, 6) in (0, 1)
    assert shrunk.runs > 1
    line = promote_one(shrunk, "mvff", ctx, tmp_path, "test_shrink")
    assert "promoted" in line, line
    (path,) = tmp_path.glob("*.toml")
    assert path.stem == "search-mvff-head-on-no-collision"
    res = replay(path, ctx)
    assert res.matches, res.differences
    assert "no-collision" in {f.name for f in res.actual.failing_oracles}


def _promoted():
    return sorted(default_regressions_dir().glob("search-*.toml"))


@pytest.mark.parametrize("path", _promoted(), ids=[p.stem for p in _promoted()])
def test_promoted_search_regression_replays_as_a_failure_of_the_same_oracle(path, ctx):
    reg = load_regression(path)
    oracle = reg.expected.found_by.rsplit("(shrunk for ", 1)[1].rstrip(")")
    assert path.stem.endswith(oracle)
    res = replay(path, ctx)
    assert res.matches, res.differences
    assert oracle in {f.name for f in res.actual.failing_oracles}


def test_there_are_promoted_search_regressions():
    assert _promoted(), "no search-*.toml in scenarios/regressions"
