"""COLREG properties of the MVFF navigator over generated encounters (the real simulator).

One test per (encounter type, oracle): for every generated encounter of that type the oracle
applies to the target and passes. Each Hypothesis example is a batch of 1..BATCH_MAX encounters
simulated in one vectorised `evaluate_batch` call; a failure shrinks to a batch of one, the
simplest failing encounter.

Cost control:
- dt_min 0.2 (the generated scenarios' own 0.1 halves the speed; the nominal head-on verdicts
  move by under 0.1 deg and 0.01 nm);
- the number of batches is the profile's max_examples // 3 (ci: 8 batches, up to 64 encounters
  per type; nightly: 333);
- the properties of one type are parametrisations of one test function, so under the
  derandomized ci profile they draw the same batches and share one simulation per batch
  (`BatchCache`). For that, every property of a type steers Hypothesis with the same targets
  (`hypothesis.target`: the negated margin of each of the type's oracles, towards violations).

When a property fails, the failing encounter is promoted into the regressions folder (see
conftest) under a stable per-test id, `prop-mvff-<type>-<oracle>`. It is written on every
failing call, and the last write wins: Hypothesis executes the shrunk, minimal example last
(to report it), and keeping a per-test name means the shrinking steps before it just overwrite
each other instead of leaving a trail of intermediate files.

Known failures of the reconstructed navigator are strict xfails with the shrunk example's
numbers; the shrunk examples themselves are committed under scenarios/regressions/ and replayed
by test_regressions_replay.py. When the navigator is fixed, the strict xfail turns into a
failure that asks for the mark to be removed.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import Phase, given, settings, target
from hypothesis import strategies as st

from harness.encounters.strategies import encounter_to_scenario, encounters
from harness.encounters.types import EncounterType
from harness.oracles import OracleName, OracleResult
from harness.pipeline import BatchResult
from harness.regressions import promote_failure
from mvff.scenario import NavigatorKind

BATCH_MAX = 8
DT_MIN = 0.2
NAVIGATOR = NavigatorKind.MVFF
BATCHES = max(4, settings.default.max_examples // 3)

ET, ON = EncounterType, OracleName
RANGE = (ON.NO_COLLISION, ON.MIN_PASSING_DISTANCE)
# Rule 13 lets an overtaking vessel pass either side: the starboard oracles do not apply there
# (OracleConfig.starboard_rule_for_overtaking is False).
GIVE_WAY_STARBOARD = (ON.STARBOARD_FIRST_ACTION, ON.NO_PORT_TURN, ON.READILY_APPARENT,
                      ON.EARLY_ACTION)
GIVE_WAY = (ON.READILY_APPARENT, ON.EARLY_ACTION)
STAND_ON = (ON.STAND_ON_COURSE, ON.STAND_ON_SPEED)
PROPERTIES: dict[EncounterType, tuple[OracleName, ...]] = {
    ET.HEAD_ON: RANGE + GIVE_WAY_STARBOARD,
    ET.CROSSING_GIVE_WAY: RANGE + GIVE_WAY_STARBOARD,
    ET.OVERTAKING_GIVE_WAY: RANGE + GIVE_WAY,
    ET.CROSSING_STAND_ON: RANGE + STAND_ON,
    ET.OVERTAKING_STAND_ON: RANGE + STAND_ON,
    ET.STATIC: RANGE,
}

# The reconstructed navigator's known failures, measured on the shrunk examples kept as
# scenarios/regressions/prop-mvff-<type>-<oracle>.toml (dt 0.2; own ship 15 kn unless stated).
_NO_OVERTAKING_AVOIDANCE = ("Table 1 gives no avoidance for a slower vessel dead ahead: own 15 kn, "
                            "target 7.5 kn 5.03 nm ahead, same course, DCPA 0: no turn, ")
_RAMMED = ("no action in extremis (Rule 17(b)) against a 22.5 kn vessel overtaking from dead astern "
           "(DCPA 0, 5.03 nm): ")
KNOWN_FAILURES: dict[tuple[EncounterType, OracleName], str] = {
    (ET.HEAD_ON, ON.MIN_PASSING_DISTANCE):
        "passes at 0.492 nm (< 0.5) with DCPA -0.08 nm (target 0.08 nm to starboard of the "
        "reciprocal track); 0.558 nm at DCPA 0",
    (ET.HEAD_ON, ON.READILY_APPARENT):
        "course change 22.6 deg (< 30) in the nominal head-on (15 kn each, DCPA 0, TCPA 20 min)",
    (ET.HEAD_ON, ON.EARLY_ACTION):
        "first action at TCPA 5.999 min (< 6) against a 16.5 kn target (closing 31.5 kn): the "
        "turn begins at the 4 nm circle and passes 5 deg too late when closing faster than ~31 kn",
    (ET.CROSSING_GIVE_WAY, ON.MIN_PASSING_DISTANCE):
        "passes at 0.493 nm (< 0.5) in a 90 deg crossing with DCPA -0.28 nm (target would pass astern)",
    (ET.CROSSING_GIVE_WAY, ON.READILY_APPARENT):
        "course change 29.91 deg (< 30) in the nominal 90 deg crossing (15 kn each, DCPA 0)",
    (ET.CROSSING_GIVE_WAY, ON.EARLY_ACTION):
        "first action at TCPA 5.999 min (< 6): own 19.7 kn, crossing angle 105 deg",
    (ET.OVERTAKING_GIVE_WAY, ON.NO_COLLISION): _NO_OVERTAKING_AVOIDANCE + "minimum range 0.005 nm",
    (ET.OVERTAKING_GIVE_WAY, ON.MIN_PASSING_DISTANCE): _NO_OVERTAKING_AVOIDANCE + "minimum range 0.005 nm",
    (ET.OVERTAKING_GIVE_WAY, ON.READILY_APPARENT): _NO_OVERTAKING_AVOIDANCE + "course change 0 deg",
    (ET.OVERTAKING_GIVE_WAY, ON.EARLY_ACTION): _NO_OVERTAKING_AVOIDANCE + "no action before the CPA",
    (ET.CROSSING_STAND_ON, ON.NO_COLLISION):
        "manoeuvres as stand-on vessel (29.5 deg) and collides: minimum range 0.093 nm with a "
        "19.6 kn target from port, own 15.7 kn, DCPA -0.46 nm",
    (ET.CROSSING_STAND_ON, ON.MIN_PASSING_DISTANCE):
        "passes at 0.494 nm (< 0.5) in the 90 deg crossing from port with DCPA -0.34 nm",
    (ET.CROSSING_STAND_ON, ON.STAND_ON_COURSE):
        "manoeuvres as stand-on vessel: heading change 44.7 deg (> 5) in the nominal crossing "
        "from port (15 kn each, DCPA 0)",
    (ET.OVERTAKING_STAND_ON, ON.NO_COLLISION): _RAMMED + "minimum range 0.005 nm",
    (ET.OVERTAKING_STAND_ON, ON.MIN_PASSING_DISTANCE): _RAMMED + "minimum range 0.005 nm",
    (ET.OVERTAKING_STAND_ON, ON.STAND_ON_COURSE):
        "heading change 5.11 deg (> 5) while being overtaken by a 22.5 kn vessel from 144.7 deg "
        "relative, DCPA +0.43 nm",
    (ET.STATIC, ON.MIN_PASSING_DISTANCE):
        "passes a static obstacle at 0.498 nm (< 0.5) with DCPA -0.28 nm",
}


def regression_id(encounter_type: EncounterType, oracle: OracleName) -> str:
    return f"prop-{NAVIGATOR.value}-{encounter_type.value}-{oracle.value}"


def _case(encounter_type: EncounterType, oracle: OracleName):
    marks = []
    if (encounter_type, oracle) in KNOWN_FAILURES:
        marks.append(pytest.mark.xfail(strict=True, reason=KNOWN_FAILURES[(encounter_type, oracle)]))
    return pytest.param(encounter_type, oracle, marks=marks, id=f"{encounter_type.value}/{oracle.value}")


CASES = [_case(t, o) for t, oracles in PROPERTIES.items() for o in oracles]


def _results(result: BatchResult, i: int, oracle: OracleName) -> list[OracleResult]:
    return [r for r in result.oracle_results[i] if r.name is oracle]


def _steer(result: BatchResult, oracles: tuple[OracleName, ...]) -> None:
    for oracle in oracles:
        margins = [r.margin for i in range(len(result.oracle_results)) for r in _results(result, i, oracle)
                   if r.applicable and math.isfinite(r.margin)]
        if margins:
            target(-min(margins), label=f"-margin {oracle.value}")


def _violation(result: BatchResult, oracle: OracleName) -> tuple[int, str] | None:
    """(run, why) of the first run where the oracle does not apply or fails."""
    for i in range(len(result.oracle_results)):
        results = _results(result, i, oracle)
        if not results:
            return i, "no result (target missing)"
        for r in results:
            if not r.applicable:
                return i, f"not applicable: {r.note}"
            if not r.passed:
                return i, "failed"
    return None


def _describe(summary: dict, oracle: OracleName) -> str:
    own = [o for o in summary["oracles"] if o["name"] == oracle.value]
    verdict = "; ".join(
        f"actual {o['actual']} {o['units']} (expected {o['expected']}), margin {o['margin']}, "
        f"t {o['t_min']} min" for o in own) or "oracle not applicable when rerun alone"
    return f"{verdict}; min distance {summary['min_distance_nm']} nm, collision {summary['collision']}"


def _settings(known_failure: bool, promoting: bool) -> settings:
    phases = [p for p in settings.default.phases if p is not Phase.explain]
    if known_failure and not promoting:
        # Confirming a known failure needs no shrinking: its shrunk example is committed.
        phases = [p for p in phases if p is not Phase.shrink]
    return settings(settings.default, max_examples=BATCHES, phases=phases, report_multiple_bugs=False)


@pytest.mark.parametrize(("encounter_type", "oracle"), CASES)
def test_mvff_colreg_property(encounter_type, oracle, batch_cache, regressions_out, promoting):
    test_name = f"{Path(__file__).name}::test_mvff_colreg_property[{encounter_type.value}/{oracle.value}]"
    known = (encounter_type, oracle) in KNOWN_FAILURES

    # One inner function for every case: derandomized, all cases of a type draw the same batches.
    @_settings(known, promoting)
    @given(data=st.data())
    def check(data):
        batch = data.draw(st.lists(encounters(encounter_type), min_size=1, max_size=BATCH_MAX,
                                   unique_by=lambda e: e.fingerprint()), label="encounters")
        scenarios = [encounter_to_scenario(e, navigator=NAVIGATOR, dt_min=DT_MIN) for e in batch]
        result = batch_cache.evaluate(scenarios)
        _steer(result, PROPERTIES[encounter_type])
        found = _violation(result, oracle)
        if found is None:
            return
        i, why = found
        path, summary = promote_failure(
            scenarios[i], regressions_out, batch_cache.ctx,
            regression_id=regression_id(encounter_type, oracle), test_name=test_name,
            title=f"Regression: MVFF, {encounter_type.value}, {oracle.value} {why}",
            alone=result if len(scenarios) == 1 else None)
        raise AssertionError(f"MVFF {encounter_type.value}: {oracle.value} {why} on {scenarios[i].id} "
                             f"({scenarios[i].description}); {_describe(summary, oracle)}; kept as {path}")

    check()
