"""The Rule 17 oracles on the stand-on files of scenarios/traffic/ (targets that never give way),
run by the real simulator for every built-in navigator: the measured verdicts and margins quoted
in the oracle docs (docs/oracle_validity.md, "Stand-on against a target that does not give way").
The track-keeping baseline keeps course and speed and never acts (passes 17(a)(i), fails 17(b)
and collides); the avoiding navigators all act (pass 17(b)), in the crossing before the give-way
vessel's action is overdue (fail 17(a)(i)). A navigator or oracle change that moves one of these
fails here, so the page is re-measured rather than left stale.

None of the built-ins stands on and then acts, so the last tests steer the crossing with the
starboard-rule test plugin (tests/mvff/navigators/starboard_reference.py: a fixed starboard turn
held while a target's TCPA is in (0, tcpa_max_min) with DCPA < dcpa_max_nm). With tcpa_max_min
between the may-act point (6 min) and the must-act point (3 min) it keeps course and speed
through the obligation, acts, and passes every Rule 17 oracle; with it after the must-act point
it passes 17(a)(i) and 17(c), fails 17(b), and collides. That is the plugin's rule, not a
navigator of the package: it shows what the oracles tell apart."""

from pathlib import Path

import pytest

from harness.commands.common import load_inputs
from harness.pipeline import HarnessContext, evaluate_scenarios

FOLDER = Path(__file__).resolve().parents[3] / "scenarios" / "traffic"
NAVIGATORS = ("mvff", "track-keeping", "vff", "sbmpc")
STAND_ON_ORACLES = ("stand-on-course", "stand-on-speed", "stand-on-must-act", "stand-on-no-port-turn")

# (scenario id, navigator) -> {oracle: (passed, margin)}; margins in the oracle's units (deg,
# fraction, min, deg). stand-on-no-port-turn applies to the crossing only.
MEASURED = {
    ("stand-on-crossing-port", "mvff"): {
        "stand-on-course": (False, -14.25), "stand-on-speed": (True, 0.10),
        "stand-on-must-act": (True, 5.50), "stand-on-no-port-turn": (True, 23.95)},
    ("stand-on-crossing-port", "track-keeping"): {
        "stand-on-course": (True, 5.00), "stand-on-speed": (True, 0.10),
        "stand-on-must-act": (False, -3.00), "stand-on-no-port-turn": (True, 5.00)},
    ("stand-on-crossing-port", "vff"): {
        "stand-on-course": (False, -80.83), "stand-on-speed": (True, 0.09),
        "stand-on-must-act": (True, 4.70), "stand-on-no-port-turn": (True, 76.72)},
    ("stand-on-crossing-port", "sbmpc"): {
        "stand-on-course": (False, -48.26), "stand-on-speed": (True, 0.10),
        "stand-on-must-act": (True, 15.80), "stand-on-no-port-turn": (False, -6.49)},
    ("stand-on-overtaken", "mvff"): {
        "stand-on-course": (True, 3.60), "stand-on-speed": (True, 0.10), "stand-on-must-act": (True, 23.30)},
    ("stand-on-overtaken", "track-keeping"): {
        "stand-on-course": (True, 5.00), "stand-on-speed": (True, 0.10), "stand-on-must-act": (False, -3.60)},
    ("stand-on-overtaken", "vff"): {
        "stand-on-course": (False, -5.25), "stand-on-speed": (True, 0.10), "stand-on-must-act": (True, 15.00)},
    ("stand-on-overtaken", "sbmpc"): {
        "stand-on-course": (True, 2.76), "stand-on-speed": (True, 0.10), "stand-on-must-act": (True, 19.30)},
}
# Margins are quoted to two decimals; the must-act margins are whole time steps (0.1 min).
MARGIN_TOL = 0.006
# The must-act point of each file (min), the same instant for every navigator: read on the
# track own ship would have had standing on. vff passes the overtaking vessel at 26.4 min, before
# it: its CPA stands for the point.
MUST_ACT_T_MIN = {"stand-on-crossing-port": 17.1, "stand-on-overtaken": 26.5}
CPA_FIRST = {("stand-on-overtaken", "vff"): 26.4}


@pytest.fixture(scope="module")
def summaries():
    files = sorted(str(p) for p in FOLDER.glob("stand-on-*.toml"))
    if not files:
        raise FileNotFoundError(f"no stand-on-*.toml scenario files in {FOLDER}")
    base = load_inputs(files, None)
    scenarios = [s.with_navigator(n) for s in base for n in NAVIGATORS]
    out = {}
    for idx, result in evaluate_scenarios(scenarios, HarnessContext.default()):
        for k, i in enumerate(idx):
            out[(scenarios[i].id, NAVIGATORS[i % len(NAVIGATORS)])] = result.summary(k)
    return out


def test_every_measured_case_has_its_file(summaries):
    assert set(summaries) == set(MEASURED)
    for (_, navigator), summary in summaries.items():
        assert summary["navigator"] == navigator
        (target,) = summary["targets"]
        assert target["encounter"] in ("crossing-stand-on", "overtaking-stand-on")


@pytest.mark.parametrize("case", sorted(MEASURED), ids=lambda c: f"{c[0]}/{c[1]}")
def test_stand_on_verdicts_as_measured(summaries, case):
    results = {o["name"]: o for o in summaries[case]["oracles"] if o["name"] in STAND_ON_ORACLES}
    applicable = {name for name, o in results.items() if o["applicable"]}
    assert applicable == set(MEASURED[case]), {n: results[n]["note"] for n in results}
    for name, (passed, margin) in MEASURED[case].items():
        assert results[name]["passed"] is passed, (name, results[name])
        assert results[name]["margin"] == pytest.approx(margin, abs=MARGIN_TOL), name
        assert results[name]["target"] == "gw"


@pytest.mark.parametrize("scenario_id", sorted(MUST_ACT_T_MIN))
def test_the_must_act_point_is_the_encounters_and_the_baseline_fails_there(summaries, scenario_id):
    points = set()
    for navigator in NAVIGATORS:
        (must,) = [o for o in summaries[(scenario_id, navigator)]["oracles"] if o["name"] == "stand-on-must-act"]
        if (scenario_id, navigator) in CPA_FIRST:
            assert must["note"] == (f"the CPA at t {CPA_FIRST[(scenario_id, navigator)]:.1f} min came before "
                                    "the must-act point and stands for it")
            continue
        points.add(must["note"].split(";")[0])
        if not must["passed"]:
            assert must["t_min"] == pytest.approx(MUST_ACT_T_MIN[scenario_id])
    assert len(points) == 1 and f"t {MUST_ACT_T_MIN[scenario_id]:.1f} min" in points.pop()
    baseline = summaries[(scenario_id, "track-keeping")]
    assert baseline["collision"] and "no action before the CPA" in [
        o for o in baseline["oracles"] if o["name"] == "stand-on-must-act"][0]["note"]


REFERENCE = Path(__file__).resolve().parents[2] / "mvff" / "navigators" / "starboard_reference.py"
# (turn_deg, tcpa_max_min) -> {oracle: (passed, margin)}, min distance nm, collision
STAND_ON_THEN_ACT = {
    (90.0, 4.5): ({"stand-on-course": (True, 5.00), "stand-on-speed": (True, 0.10),
                   "stand-on-must-act": (True, 0.70), "stand-on-no-port-turn": (True, 5.00)}, 0.461, False),
    (60.0, 2.5): ({"stand-on-course": (True, 5.00), "stand-on-speed": (True, 0.10),
                   "stand-on-must-act": (False, -1.50), "stand-on-no-port-turn": (True, 5.00)}, 0.075, True),
}


@pytest.fixture(scope="module")
def reference_summaries():
    (crossing,) = load_inputs([str(FOLDER / "stand-on-crossing-port.toml")], None)
    scenarios = []
    for turn, tcpa_max in STAND_ON_THEN_ACT:
        nav = crossing.own_ship.navigator.model_copy(update={
            "kind": f"{REFERENCE}:StarboardReference",
            "params": {"turn_deg": turn, "tcpa_max_min": tcpa_max, "dcpa_max_nm": 1.0}})
        scenarios.append(crossing.model_copy(update={"own_ship": crossing.own_ship.model_copy(update={"navigator": nav})}))
    out = {}
    for idx, result in evaluate_scenarios(scenarios, HarnessContext.default()):
        for k, i in enumerate(idx):
            out[list(STAND_ON_THEN_ACT)[i]] = result.summary(k)
    return out


@pytest.mark.parametrize("case", sorted(STAND_ON_THEN_ACT), ids=lambda c: f"turn{c[0]:g}-tcpa{c[1]:g}")
def test_standing_on_then_acting_before_or_after_the_must_act_point(reference_summaries, case):
    expected, min_dist_nm, collision = STAND_ON_THEN_ACT[case]
    summary = reference_summaries[case]
    assert summary["min_distance_nm"] == pytest.approx(min_dist_nm, abs=0.001)
    assert summary["collision"] is collision
    results = {o["name"]: o for o in summary["oracles"] if o["name"] in STAND_ON_ORACLES}
    for name, (passed, margin) in expected.items():
        assert results[name]["applicable"] and results[name]["passed"] is passed, (name, results[name])
        assert results[name]["margin"] == pytest.approx(margin, abs=MARGIN_TOL), name
