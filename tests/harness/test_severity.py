"""The unit-free severity order shared by recordings, the report headline and campaign summaries."""

from __future__ import annotations

from harness.severity import normalised_margin, run_severity
from harness.storage.store import McapSelection, select_runs


def _r(name, passed, margin, threshold, units="nm", actual=None, applicable=True):
    return {"name": name, "passed": passed, "margin": margin, "threshold": threshold, "units": units,
            "actual": actual, "applicable": applicable, "target": "t1"}


COLLISION = [_r("no-collision", False, -0.02, 0.1, actual=0.08), _r("min-passing-distance", False, -0.42, 0.5, actual=0.08)]
STAND_ON = [_r("no-collision", True, 1.9, 0.1, actual=2.0), _r("stand-on-course", False, -43.5, 10.0, units="deg")]
NEAR_MISS = [_r("no-collision", True, 0.1, 0.1, actual=0.2), _r("min-passing-distance", False, -0.3, 0.5, actual=0.2)]
PASSED = [_r("no-collision", True, 1.9, 0.1, actual=2.0), _r("stand-on-course", True, 2.0, 10.0, units="deg")]


def test_a_collision_outranks_a_large_margin_in_degrees():
    # By raw margin the stand-on run (-43.5 deg) looked far worse than the collision (-0.02 nm).
    order = sorted([STAND_ON, PASSED, COLLISION, NEAR_MISS], key=lambda rs: run_severity(rs).key)
    assert order == [COLLISION, NEAR_MISS, STAND_ON, PASSED]
    assert run_severity(COLLISION).label == "collision" and run_severity(NEAR_MISS).label == "near miss"


def test_margin_is_normalised_by_the_oracles_threshold():
    assert normalised_margin(_r("x", False, -5.0, 10.0, units="deg")) == -0.5
    assert normalised_margin(_r("x", False, -0.25, 0.5)) == -0.5
    # Without a threshold: by the size of what was compared.
    assert normalised_margin(_r("rudder-angle-limit", False, -5.0, None, units="deg", actual=40.0)) == -5.0 / 45.0
    within = sorted([_r("stand-on-course", False, -1.0, 10.0, "deg"), _r("stand-on-course", False, -9.0, 10.0, "deg")],
                    key=lambda r: run_severity([r]).key)
    assert within[0]["margin"] == -9.0


def test_not_applicable_results_are_ignored():
    assert run_severity([_r("no-collision", False, -1.0, 0.1, applicable=False)]).label == "passed"


def test_every_safety_failure_is_selected_beyond_worst_n():
    runs = [STAND_ON] * 6 + [COLLISION] * 3 + [NEAR_MISS] + [PASSED] * 4
    sev = [run_severity(rs) for rs in runs]
    passed = [all(r["passed"] for r in rs) for rs in runs]
    chosen = select_runs(sev, passed, McapSelection.WORST, worst_n=2)
    assert {6, 7, 8, 9} <= set(chosen) and len(chosen) == 4
    assert select_runs(sev, passed, McapSelection.NONE, worst_n=2) == []
