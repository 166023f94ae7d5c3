"""SB-MPC on the trafficgen / maritime-schema situations (`mvff run tests/data/trafficgen/*.json
--navigator sbmpc`): the checks of issue 10, with the failures measured rather than hidden."""

from pathlib import Path

import pytest

from harness.commands.common import load_inputs
from harness.pipeline import HarnessContext, evaluate_scenarios

DATA = Path(__file__).resolve().parents[1] / "data" / "trafficgen"
GIVE_WAY_TURN = ("head-on", "crossing-give-way")


@pytest.fixture(scope="module")
def summaries():
    files = sorted(str(p) for p in DATA.glob("*.json"))
    scenarios = load_inputs(files, "sbmpc")
    out = {}
    for idx, result in evaluate_scenarios(scenarios, HarnessContext.default()):
        for k, i in enumerate(idx):
            out[scenarios[i].id] = result.summary(k)
    assert len(out) == len(files) == 8
    return out


def test_no_collision(summaries):
    assert all(s["navigator"] == "sbmpc" for s in summaries.values())
    assert [sid for sid, s in summaries.items() if s["collision"]] == []


def test_every_minimum_distance_is_at_least_half_a_mile(summaries):
    # Before the prediction re-evaluated psi_tk at every sample (SBMPCParams.predict_nominal_course)
    # the three stand-on situations passed at 0.420, 0.464 and 0.454 nm.
    short = {sid: s["min_distance_nm"] for sid, s in summaries.items() if s["min_distance_nm"] < 0.5}
    assert short == {}


def test_first_turn_is_to_starboard_in_head_on_and_crossing_give_way(summaries):
    turns = {(sid, t["encounter"]): t["first_turn"] for sid, s in summaries.items() for t in s["targets"]
             if t["encounter"] in GIVE_WAY_TURN}
    assert len(turns) == 6
    assert {k: v for k, v in turns.items() if v != "starboard"} == {}
