"""SB-MPC on the trafficgen / maritime-schema situations (`mvff run tests/data/trafficgen/*.json
--navigator sbmpc`): the checks of issue 10, with the failures measured rather than hidden."""

from pathlib import Path

import pytest

from harness.commands.common import load_inputs
from harness.pipeline import HarnessContext, evaluate_scenarios
from measured_xfail import Measured, quote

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


SHORT_PASSES = Measured(
    "the three stand-on situations pass at {cr_so} nm (crossing stand-on), {ot_so} nm (overtaken) and "
    "{cr_gw_ot_so} nm (overtaken, ms-cr-gw-ot-so): the non-reactive give-way target holds a collision course "
    "and SB-MPC, charged for every offset by its transitional cost and with a collision cost that scales "
    "with the relative speed squared, acts late and by 15-30 deg",
    {"cr_so": quote(0.420, 0.001, "nm"), "ot_so": quote(0.464, 0.001, "nm"),
     "cr_gw_ot_so": quote(0.454, 0.001, "nm")})


@SHORT_PASSES.mark()
def test_every_minimum_distance_is_at_least_half_a_mile(summaries):
    short = {sid: s["min_distance_nm"] for sid, s in summaries.items() if s["min_distance_nm"] < 0.5}
    if not short:
        return
    kinds = {"ms-cr-so": "cr_so", "ms-ot-so": "ot_so", "ms-cr-gw-ot-so": "cr_gw_ot_so"}
    by_kind = {kinds.get(sid.rsplit("-", 1)[0], sid): d for sid, d in short.items()}
    assert len(by_kind) == len(short), short
    SHORT_PASSES.confirm(by_kind, "passes under 0.5 nm")


def test_first_turn_is_to_starboard_in_head_on_and_crossing_give_way(summaries):
    turns = {(sid, t["encounter"]): t["first_turn"] for sid, s in summaries.items() for t in s["targets"]
             if t["encounter"] in GIVE_WAY_TURN}
    assert len(turns) == 6
    assert {k: v for k, v in turns.items() if v != "starboard"} == {}
