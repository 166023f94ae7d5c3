"""COLREG properties of the MVFF navigator over generated encounters (the real simulator).

One test per (encounter type, oracle): for every generated encounter of that type the oracle
passes (vacuously only where it legitimately does not apply, see `_violation`). Each Hypothesis
example is a batch of 1..BATCH_MAX encounters simulated in one vectorised `evaluate_batch` call;
a failure shrinks to a batch of one, the simplest failing encounter.

Cost control (ci: about 20 s of CPU for the 26 cases):
- dt_min 0.2 (the generated scenarios' own 0.1 doubles the cost; the nominal head-on verdicts
  move by under 0.1 deg and 0.01 nm);
- the number of batches is the profile's max_examples // 3 (ci: 8 batches, up to 64 encounters
  per type; nightly: 333);
- the properties of one type are parametrisations of one test whose inner Hypothesis function
  is the same for all of them, so under the derandomized ci profile they draw the same batches
  and share one simulation per batch (`BatchCache`). For that, every property of a type steers
  with the same targets (`hypothesis.target`: the negated margin of each of the type's
  oracles, towards violations). Editing `check` changes the derandomized sequence.
- `hypothesis.target` only steers once Hypothesis starts optimising (after half of
  max_examples, and at least 10 examples): in the nightly profile, not in ci's 8 batches.

When a property fails, the failing encounter is promoted into the regressions folder (see
conftest) under a stable per-test id, `prop-mvff-<type>-<oracle>`. It is written on every
failing call, and the last write wins: Hypothesis executes the shrunk, minimal example last
(to report it), and keeping a per-test name means the shrinking steps before it just overwrite
each other instead of leaving a trail of intermediate files.

Known failures of the reconstructed navigator are strict xfails (`raises=KnownFailure`,
tests/measured_xfail.py) whose quoted numbers are asserted within a stated tolerance on the
failing run: a moved number or any other error fails the test instead of passing as the known
failure. The shrunk examples are committed under scenarios/regressions/ and replayed by
test_regressions_replay.py. Each case first checks its committed example (an explicit example,
so a known failure is confirmed whatever the random draw finds: several are boundary cases,
0.001 min or 0.1 deg past a threshold), then searches. Unless failures are being promoted
(nightly, or MVFF_REGRESSIONS_DIR set), a known failure is not re-shrunk (shrinking a boundary
case costs minutes of simulation). When the navigator is fixed, the strict xfail turns into a
failure that asks for the mark to be removed (and `python -m harness.regressions rerecord`).
To refresh the committed examples: `MVFF_REGRESSIONS_DIR=scenarios/regressions pytest
tests/harness/properties/test_colreg_properties.py` (shrinks every failure, 20-30 min).
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import Phase, currently_in_test_context, event, given, settings, target
from hypothesis import strategies as st
from hypothesis.database import ExampleDatabase

from harness.encounters.strategies import encounter_to_scenario, encounters
from harness.encounters.types import EncounterType
from harness.oracles import OracleName, OracleResult
from harness.pipeline import BatchResult
from harness.regressions import default_regressions_dir, promote_failure
from measured_xfail import KnownFailure, Measured, quote
from mvff.scenario import NavigatorKind
from mvff.scenario_io import load_scenario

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

# The navigator's known failures under the default (identified) rule base. Each quotes, within a
# stated tolerance, what `_measured` finds on the failing run: the oracle's actual value
# ("actual"), the time of its first violation ("t_min") and the minimum distance ("min_dist_nm").
# The numbers are those of the committed example scenarios/regressions/prop-mvff-<type>-<oracle>.toml
# (dt 0.2; own ship 15 kn unless stated), which fails the property. Most examples were shrunk
# under the first rule base (`ruspini`) and still fail under the identified one; six were
# re-shrunk under the identified one (head-on no-collision and action-readily-apparent,
# crossing-give-way no-collision, overtaking-give-way min-passing-distance and action-early,
# overtaking-stand-on min-passing-distance): for the last four the search's first failing draw
# did not shrink further.
NM, DEG, MIN = "nm", "deg", "min"


def _m(text: str, **quotes) -> Measured:
    return Measured(text, {name: quote(*q) for name, q in quotes.items()})


KNOWN_FAILURES: dict[tuple[EncounterType, OracleName], Measured] = {
    (ET.HEAD_ON, ON.NO_COLLISION): _m(
        "collides, minimum range {actual:.3f} nm at t {t_min:.1f} min, with a 15.0 kn head-on target 10.01 nm "
        "away at bearing 2.3 deg that would pass starboard to starboard (DCPA -0.40 nm, TCPA 20.0 min)",
        actual=(0.040, 0.001, NM), t_min=(20.0, 0.05, MIN)),
    (ET.HEAD_ON, ON.MIN_PASSING_DISTANCE): _m(
        "passes at {actual:.3f} nm (< 0.5) at t {t_min:.1f} min, target 0.08 nm to starboard of the "
        "reciprocal track (DCPA -0.08 nm)",
        actual=(0.489, 0.001, NM), t_min=(19.8, 0.05, MIN)),
    (ET.HEAD_ON, ON.READILY_APPARENT): _m(
        "course change {actual:.2f} deg (< 30) against a 15.0 kn head-on target 10.01 nm away at bearing "
        "2.5 deg (DCPA -0.43 nm, TCPA 20.0 min); passes at {min_dist_nm:.3f} nm",
        actual=(22.35, 0.01, DEG), min_dist_nm=(0.078, 0.001, NM)),
    (ET.HEAD_ON, ON.EARLY_ACTION): _m(
        "first action at TCPA {actual:.3f} min (< 6) against a 16.5 kn target (closing 31.5 kn): "
        "the turn begins at the 4 nm circle; passes at {min_dist_nm:.3f} nm",
        actual=(5.195, 0.001, MIN), min_dist_nm=(0.570, 0.001, NM)),
    (ET.CROSSING_GIVE_WAY, ON.NO_COLLISION): _m(
        "collides, minimum range {actual:.3f} nm at t {t_min:.1f} min: own 18.3 kn, a 25.1 kn crossing target "
        "5.48 nm away at bearing 73.0 deg (relative course 296.2 deg, DCPA -0.07 nm, TCPA 13.9 min)",
        actual=(0.042, 0.001, NM), t_min=(13.0, 0.05, MIN)),
    (ET.CROSSING_GIVE_WAY, ON.MIN_PASSING_DISTANCE): _m(
        "passes at {actual:.3f} nm (< 0.5, a collision) at t {t_min:.1f} min in a 90 deg crossing with "
        "DCPA -0.28 nm (target would pass astern)",
        actual=(0.028, 0.001, NM), t_min=(18.2, 0.05, MIN)),
    (ET.CROSSING_GIVE_WAY, ON.READILY_APPARENT): _m(
        "course change {actual:.2f} deg (< 30) in the nominal 90 deg crossing (15 kn each, DCPA 0); "
        "passes at {min_dist_nm:.3f} nm",
        actual=(14.57, 0.01, DEG), min_dist_nm=(0.285, 0.001, NM)),
    (ET.CROSSING_GIVE_WAY, ON.EARLY_ACTION): _m(
        "first action at TCPA {actual:.3f} min (< 6): own 19.7 kn, crossing angle 105 deg; passes at "
        "{min_dist_nm:.3f} nm",
        actual=(4.688, 0.001, MIN), min_dist_nm=(0.234, 0.001, NM)),
    (ET.OVERTAKING_GIVE_WAY, ON.MIN_PASSING_DISTANCE): _m(
        "passes at {actual:.3f} nm (< 0.5) at t {t_min:.1f} min: own 18.5 kn overtaking a 10.0 kn vessel "
        "5.04 nm away at bearing 16.9 deg (relative course 349.3 deg, DCPA -0.42 nm, TCPA 34.0 min)",
        actual=(0.445, 0.001, NM), t_min=(33.0, 0.05, MIN)),
    (ET.OVERTAKING_GIVE_WAY, ON.READILY_APPARENT): _m(
        "course change {actual:.2f} deg (< 30) overtaking a 7.5 kn vessel 5.03 nm dead ahead on the same "
        "course (DCPA 0); passes at {min_dist_nm:.3f} nm",
        actual=(11.54, 0.01, DEG), min_dist_nm=(0.760, 0.001, NM)),
    # Found after merging the identified default with the encounter-defined risk window: the
    # risk window of a slow overtaking opens at TCPA 12 min, long before MVFF's 4 nm circle
    # matters, and its first alteration counts at TCPA 0.
    (ET.OVERTAKING_GIVE_WAY, ON.EARLY_ACTION): _m(
        "first action at TCPA {actual:.3f} min (< 6), t {t_min:.1f} min: own 14.6 kn overtaking a 10.7 kn "
        "vessel 5.04 nm away at bearing 341.3 deg (relative course 5.2 deg, DCPA +0.43 nm, TCPA 74.2 min); "
        "passes at {min_dist_nm:.3f} nm",
        actual=(0.0, 0.001, MIN), t_min=(71.2, 0.05, MIN), min_dist_nm=(1.164, 0.001, NM)),
    # Found when generator version 3 gave own ship a 15 min goal slack (docs/witness.md): the
    # strategies' runs last longer, past the slow overtaking's close quarters.
    (ET.OVERTAKING_GIVE_WAY, ON.NO_COLLISION): _m(
        "collides, minimum range {actual:.3f} nm at t {t_min:.1f} min: own 13.1 kn overtaking an 8.8 kn vessel "
        "5.05 nm away at bearing 339.6 deg (relative course 14.2 deg, DCPA -0.43 nm, TCPA 59.7 min); "
        "the committed regression of this case (an earlier failure) passes",
        actual=(0.0830, 0.001, NM), t_min=(63.2, 0.05, MIN)),
    (ET.CROSSING_STAND_ON, ON.NO_COLLISION): _m(
        "manoeuvres as stand-on vessel and collides: minimum range {actual:.3f} nm at t {t_min:.1f} min "
        "with a 19.6 kn target from port, own 15.7 kn, DCPA -0.46 nm",
        actual=(0.064, 0.001, NM), t_min=(21.8, 0.05, MIN)),
    (ET.CROSSING_STAND_ON, ON.MIN_PASSING_DISTANCE): _m(
        "passes at {actual:.3f} nm (< 0.5) at t {t_min:.1f} min in the 90 deg crossing from port with "
        "DCPA -0.34 nm",
        actual=(0.242, 0.001, NM), t_min=(20.8, 0.05, MIN)),
    (ET.CROSSING_STAND_ON, ON.STAND_ON_COURSE): _m(
        "manoeuvres as stand-on vessel: heading change {actual:.2f} deg (> 5) at t {t_min:.1f} min in the "
        "nominal crossing from port (15 kn each, DCPA 0)",
        actual=(19.15, 0.01, DEG), t_min=(11.8, 0.05, MIN)),
    (ET.OVERTAKING_STAND_ON, ON.MIN_PASSING_DISTANCE): _m(
        "passes at {actual:.3f} nm (< 0.5) at t {t_min:.1f} min: own 11.9 kn overtaken by a 19.4 kn vessel "
        "5.04 nm away at bearing 150.1 deg (relative course 349.7 deg, DCPA +0.36 nm, TCPA 37.8 min)",
        actual=(0.112, 0.001, NM), t_min=(30.6, 0.05, MIN)),
    (ET.OVERTAKING_STAND_ON, ON.NO_COLLISION): _m(
        "collides, minimum range {actual:.3f} nm at t {t_min:.1f} min: own 11.9 kn overtaken by a 19.4 kn vessel "
        "5.04 nm away at bearing 150.1 deg (relative course 349.7 deg, DCPA +0.36 nm, TCPA 37.8 min); "
        "the committed regression of this case (an earlier failure) passes",
        actual=(0.0717, 0.001, NM), t_min=(34.0, 0.05, MIN)),
    (ET.OVERTAKING_STAND_ON, ON.STAND_ON_COURSE): _m(
        "heading change {actual:.2f} deg (> 5) at t {t_min:.1f} min while being overtaken by a 22.5 kn "
        "vessel from 144.7 deg relative (DCPA +0.43 nm); then collides at {min_dist_nm:.3f} nm",
        actual=(24.72, 0.01, DEG), t_min=(21.6, 0.05, MIN), min_dist_nm=(0.024, 0.001, NM)),
}


def regression_id(encounter_type: EncounterType, oracle: OracleName) -> str:
    return f"prop-{NAVIGATOR.value}-{encounter_type.value}-{oracle.value}"


def _case(encounter_type: EncounterType, oracle: OracleName):
    marks = []
    if (encounter_type, oracle) in KNOWN_FAILURES:
        marks.append(KNOWN_FAILURES[(encounter_type, oracle)].mark())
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


def _violation(result: BatchResult, oracle: OracleName,
               encounter_type: EncounterType) -> tuple[int, str] | None:
    """(run, why) of the first run where the property does not hold.

    The property holds vacuously where the oracle legitimately does not apply: a stand-on
    obligation that never held (the target closes so fast that at the 4 nm circle the TCPA is
    already under the overdue threshold). It is violated where it does not apply because the
    encounter is not what the generator built (classified otherwise, or never inside the
    collision-avoidance circle), or where the oracle fails.
    """
    min_dist_nm = result.metrics.per_target["min_dist_nm"]
    for i, scenario in enumerate(result.trajectory.scenarios):
        results = _results(result, i, oracle)
        if not results:
            return i, "no result (target missing)"
        if result.encounters[i, 0] != encounter_type.value:
            return i, f"classified as {result.encounters[i, 0]}"
        if not min_dist_nm[i, 0] <= scenario.own_ship.navigator.ca_radius_nm:
            return i, "never inside the collision-avoidance circle"
        for r in results:
            if not r.applicable:
                if currently_in_test_context():
                    event(f"{oracle.value} not applicable: {r.note}")
            elif not r.passed:
                return i, "failed"
    return None


def _describe(summary: dict, oracle: OracleName) -> str:
    own = [o for o in summary["oracles"] if o["name"] == oracle.value]
    verdict = "; ".join(
        f"actual {o['actual']} {o['units']} (expected {o['expected']}), margin {o['margin']}, "
        f"t {o['t_min']} min" for o in own) or "oracle not applicable when rerun alone"
    return f"{verdict}; min distance {summary['min_distance_nm']} nm, collision {summary['collision']}"


class _KeyedDatabase(ExampleDatabase):
    """The profile's example database under a per-case key prefix.

    Every case runs the same inner function, so Hypothesis would file all their saved failures
    under one key, and each case would then delete the others' entries as not reproducing.
    """

    def __init__(self, inner: ExampleDatabase, prefix: bytes) -> None:
        super().__init__()
        self.inner, self.prefix = inner, prefix + b"\0"

    def save(self, key: bytes, value: bytes) -> None:
        self.inner.save(self.prefix + key, value)

    def fetch(self, key: bytes):
        return self.inner.fetch(self.prefix + key)

    def delete(self, key: bytes, value: bytes) -> None:
        self.inner.delete(self.prefix + key, value)

    def move(self, src: bytes, dest: bytes, value: bytes) -> None:
        self.inner.move(self.prefix + src, self.prefix + dest, value)


def _settings(test_name: str, known_failure: bool, promoting: bool) -> settings:
    phases = [p for p in settings.default.phases if p is not Phase.explain]
    if known_failure and not promoting:
        # Confirming a known failure needs no shrinking: its shrunk example is committed.
        phases = [p for p in phases if p is not Phase.shrink]
    db = settings.default.database
    return settings(settings.default, max_examples=BATCHES, phases=phases, report_multiple_bugs=False,
                    database=None if db is None else _KeyedDatabase(db, test_name.encode()))


def _measured(result: BatchResult, i: int, oracle: OracleName) -> dict[str, float]:
    """The quantities a known failure quotes, on run i: the oracle's actual value and the time
    of its first violation (first failing result of the oracle), and the minimum distance."""
    measured = {"min_dist_nm": float(result.metrics.per_target["min_dist_nm"][i, 0])}
    results = _results(result, i, oracle)
    failing = [r for r in results if r.applicable and not r.passed] or results
    if failing:
        measured.update(actual=float(failing[0].actual), t_min=float(failing[0].t_min))
    return measured


def _check_committed(encounter_type: EncounterType, oracle: OracleName, batch_cache,
                     directory: Path | None = None) -> None:
    """The property on the case's committed regression, if there is one (an explicit example).

    A known failure found there is confirmed at its quoted numbers (KnownFailure)."""
    path = (directory or default_regressions_dir()) / f"{regression_id(encounter_type, oracle)}.toml"
    if not path.exists():
        return
    scenario = load_scenario(path)
    result = batch_cache.evaluate([scenario])
    found = _violation(result, oracle, encounter_type)
    if found is None:
        return
    where = f"MVFF {encounter_type.value}: {oracle.value} {found[1]} on the kept regression {path.name}"
    known = KNOWN_FAILURES.get((encounter_type, oracle))
    if known is not None:
        known.confirm(_measured(result, 0, oracle), where)
    raise AssertionError(f"{where}; {_describe(result.summary(0), oracle)}")


@pytest.mark.parametrize(("encounter_type", "oracle"), CASES)
def test_mvff_colreg_property(encounter_type, oracle, batch_cache, regressions_out, promoting):
    test_name = f"{Path(__file__).name}::test_mvff_colreg_property[{encounter_type.value}/{oracle.value}]"
    known = (encounter_type, oracle) in KNOWN_FAILURES
    # The kept regression first, as an explicit example: a known failure is then confirmed
    # whatever the random draw finds (an edit of `check` below changes the derandomized
    # sequence). When promoting, search first so a simpler example can replace it.
    if not promoting:
        _check_committed(encounter_type, oracle, batch_cache)

    # One inner function for every case: derandomized, all cases of a type draw the same batches.
    @_settings(test_name, known, promoting)
    @given(data=st.data())
    def check(data):
        batch = data.draw(st.lists(encounters(encounter_type), min_size=1, max_size=BATCH_MAX,
                                   unique_by=lambda e: e.fingerprint()), label="encounters")
        scenarios = [encounter_to_scenario(e, navigator=NAVIGATOR, dt_min=DT_MIN) for e in batch]
        result = batch_cache.evaluate(scenarios)
        _steer(result, PROPERTIES[encounter_type])
        found = _violation(result, oracle, encounter_type)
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

    try:
        check()
    except AssertionError:
        if known:
            # The failing example the search kept (shrunk when promoting; else its first failing
            # draw): confirm the known failure's quote on it.
            _check_committed(encounter_type, oracle, batch_cache, directory=regressions_out)
        raise
    if promoting:
        _check_committed(encounter_type, oracle, batch_cache)


def test_keyed_database_separates_cases():
    from hypothesis.database import InMemoryExampleDatabase

    inner = InMemoryExampleDatabase()
    a, b = _KeyedDatabase(inner, b"case-a"), _KeyedDatabase(inner, b"case-b")
    a.save(b"k", b"v1")
    b.save(b"k", b"v2")
    assert list(a.fetch(b"k")) == [b"v1"] and list(b.fetch(b"k")) == [b"v2"]
    a.move(b"k", b"k2", b"v1")
    a.delete(b"k2", b"v1")
    assert list(a.fetch(b"k2")) == [] and list(b.fetch(b"k")) == [b"v2"]
