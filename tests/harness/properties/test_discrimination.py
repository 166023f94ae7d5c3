"""The harness discriminates: the same oracles fail a navigator that does nothing and pass MVFF
where the paper shows it avoiding.

- The no-avoidance baseline (`track-keeping`) collides with, and never turns for, head-on and
  crossing give-way targets on (nearly) collision courses; MVFF, on the very same encounters,
  turns to starboard and does not collide.
- MVFF passes no-collision in the paper's Sim. C cases Figs. 23-29; Fig. 30 (a slower vessel
  dead ahead) is the known failure of the reconstructed rule base.
"""

from __future__ import annotations

import pytest

from harness.encounters.construct import GenerationConfig, construct_target
from harness.encounters.situation import Encounter, encounter_to_scenario
from harness.encounters.types import EncounterType
from harness.oracles import OracleName
from harness.pipeline import evaluate_batch, evaluate_scenarios
from harness.regressions import default_regressions_dir
from measured_xfail import Measured
from mvff.scenario import NavigatorKind
from mvff.scenario_io import load_scenario

DT_MIN = 0.2
PAPER_DIR = default_regressions_dir().parent / "paper"

# (type, own heading deg, own speed kn, relative course deg, speed ratio, TCPA min, DCPA nm):
# the strategies' nominal encounter (DCPA 0) and fixed variations of heading, course, speed and
# a DCPA inside the 0.1 nm collision distance.
ENCOUNTERS = [
    (EncounterType.HEAD_ON, 0.0, 15.0, 180.0, 1.0, 20.0, 0.0),
    (EncounterType.HEAD_ON, 37.0, 12.0, 179.0, 1.3, 15.0, 0.05),
    (EncounterType.HEAD_ON, 250.0, 18.0, 181.5, 0.7, 25.0, -0.05),
    (EncounterType.CROSSING_GIVE_WAY, 0.0, 15.0, 270.0, 1.0, 20.0, 0.0),
    (EncounterType.CROSSING_GIVE_WAY, 123.0, 14.0, 240.0, 1.2, 18.0, 0.05),
    (EncounterType.CROSSING_GIVE_WAY, 300.0, 16.0, 300.0, 0.8, 22.0, -0.05),
]


def _scenario(case, navigator: NavigatorKind):
    kind, heading, speed, rel_course, ratio, tcpa, dcpa = case
    target = construct_target(kind, target_id="t1", own_north_nm=0.0, own_east_nm=0.0,
                              own_heading_deg=heading, own_speed_kn=speed, rel_course_deg=rel_course,
                              speed_ratio=ratio, tcpa_min=tcpa, dcpa_nm=dcpa, config=GenerationConfig())
    encounter = Encounter(own_north_nm=0.0, own_east_nm=0.0, own_heading_deg=heading,
                          own_speed_kn=speed, targets=(target,))
    return encounter_to_scenario(encounter, navigator=navigator, dt_min=DT_MIN)


@pytest.fixture(scope="module")
def both_navigators(harness_ctx):
    """Track-keeping and MVFF on the same encounters, one batch: (results, n encounters)."""
    scenarios = [_scenario(c, nav) for nav in (NavigatorKind.TRACK_KEEPING, NavigatorKind.MVFF)
                 for c in ENCOUNTERS]
    return evaluate_batch(scenarios, harness_ctx), len(ENCOUNTERS)


def _verdict(result, i: int, oracle: OracleName):
    (r,) = [r for r in result.oracle_results[i] if r.name is oracle]
    assert r.applicable, r.note
    return r


CASE_IDS = [f"{c[0].value}-{i}" for i, c in enumerate(ENCOUNTERS)]
DISCRIMINATING = (OracleName.NO_COLLISION, OracleName.STARBOARD_FIRST_ACTION)


@pytest.mark.parametrize("k", range(len(ENCOUNTERS)), ids=CASE_IDS)
def test_encounter_is_what_it_claims(both_navigators, k):
    result, n = both_navigators
    assert result.encounters[k, 0] == ENCOUNTERS[k][0].value
    assert result.encounters[n + k, 0] == ENCOUNTERS[k][0].value


@pytest.mark.parametrize("k", range(len(ENCOUNTERS)), ids=CASE_IDS)
def test_track_keeping_fails_collision_and_give_way(both_navigators, k):
    result, _ = both_navigators
    summary = result.summary(k)
    assert summary["navigator"] == "track-keeping"
    for oracle in (*DISCRIMINATING, OracleName.READILY_APPARENT, OracleName.EARLY_ACTION):
        r = _verdict(result, k, oracle)
        assert not r.passed, f"track-keeping passed {oracle.value}: actual {r.actual} {r.units}"
    assert summary["collision"] and summary["min_distance_nm"] < 0.1
    assert summary["targets"][0]["first_turn"] == "none"


@pytest.mark.parametrize("k", range(len(ENCOUNTERS)), ids=CASE_IDS)
def test_mvff_passes_where_track_keeping_fails(both_navigators, k):
    result, n = both_navigators
    assert result.summary(n + k)["navigator"] == "mvff"
    for oracle in DISCRIMINATING:
        r = _verdict(result, n + k, oracle)
        assert r.passed, f"MVFF failed {oracle.value}: actual {r.actual} {r.units}, margin {r.margin}"
    assert result.summary(n + k)["targets"][0]["first_turn"] == "starboard"


PAPER_CASES = [f"paper-c-fig{n}" for n in range(23, 31)]
# Fig. 30 (overtaking a slower vessel dead ahead) collided under the first rule base (`ruspini`);
# the identified default passes it (0.88 nm). A known failure quotes the minimum range
# ("min_dist_nm") within a tolerance (tests/measured_xfail.py).
PAPER_KNOWN_FAILURES: dict[str, Measured] = {}


@pytest.fixture(scope="module")
def paper_results(harness_ctx):
    scenarios = [load_scenario(PAPER_DIR / f"{name}.toml") for name in PAPER_CASES]
    summaries = {}
    for idx, result in evaluate_scenarios(scenarios, harness_ctx):
        for k, i in enumerate(idx):
            summaries[scenarios[i].id] = result.summary(k)
    return summaries


@pytest.mark.parametrize("name", [
    pytest.param(n, marks=[PAPER_KNOWN_FAILURES[n].mark()] if n in PAPER_KNOWN_FAILURES else [])
    for n in PAPER_CASES])
def test_mvff_avoids_collision_in_paper_cases(paper_results, name):
    summary = paper_results[name]
    assert summary["navigator"] == "mvff"
    (r,) = [o for o in summary["oracles"] if o["name"] == OracleName.NO_COLLISION.value]
    avoided = r["passed"] and not summary["collision"]
    if not avoided and name in PAPER_KNOWN_FAILURES:
        PAPER_KNOWN_FAILURES[name].confirm({"min_dist_nm": summary["min_distance_nm"]}, name)
    assert avoided, f"{name}: minimum range {r['actual']} nm, collision {summary['collision']}"
