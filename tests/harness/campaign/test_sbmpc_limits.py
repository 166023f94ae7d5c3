"""The SB-MPC limitations documented in docs/oracle_validity.md ("Where SB-MPC fails"), one
scenario file each in scenarios/validity/: every failing oracle and its margin as the page
quotes it. A change to the navigator or to an oracle that moves one of them fails here, so the
page is re-measured rather than left stale."""

from pathlib import Path

import pytest

from harness.commands.common import load_inputs
from harness.pipeline import HarnessContext, evaluate_scenarios

FOLDER = Path(__file__).resolve().parents[3] / "scenarios" / "validity"

# scenario id -> {failing oracle: margin as quoted}; every other oracle passes.
DOCUMENTED = {
    "sbmpc-crossing-give-way-port-offset": {
        "give-way-no-port-turn": -19.39, "action-readily-apparent": -3.08, "goal-reached": -0.24},
    "sbmpc-crossing-give-way-detour": {
        "give-way-starboard-first": -10.10, "give-way-no-port-turn": -10.16, "action-readily-apparent": -14.84,
        "goal-reached": -0.06},
    "sbmpc-head-on-small-alteration": {"give-way-no-port-turn": -11.94, "action-readily-apparent": -6.79},
    "sbmpc-crossing-stand-on-acts-early": {"stand-on-speed": -0.40},
    "sbmpc-overtaking-offset-cancelled-by-track-keeping": {"action-readily-apparent": -16.71, "goal-reached": -0.92},
    # Failed goal-reached (-4.71 nm) until the prediction re-evaluated psi_tk (docs/oracle_validity.md).
    "sbmpc-static-stops-short": {},
}
# The page quotes margins to two decimals.
MARGIN_TOL = 0.006


@pytest.fixture(scope="module")
def summaries():
    files = sorted(str(p) for p in FOLDER.glob("*.toml"))
    if not files:
        raise FileNotFoundError(f"no scenario files in {FOLDER}")
    scenarios = load_inputs(files, None)
    out = {}
    for idx, result in evaluate_scenarios(scenarios, HarnessContext.default()):
        for k, i in enumerate(idx):
            out[scenarios[i].id] = result.summary(k)
    return out


def test_every_documented_case_has_its_file(summaries):
    assert set(summaries) == set(DOCUMENTED)
    assert {s["navigator"] for s in summaries.values()} == {"sbmpc"}


@pytest.mark.parametrize("scenario_id", sorted(DOCUMENTED))
def test_failures_as_documented(summaries, scenario_id):
    summary = summaries[scenario_id]
    assert not summary["collision"]
    failed = {o["name"]: o["margin"] for o in summary["oracles"] if o["applicable"] and not o["passed"]}
    assert set(failed) == set(DOCUMENTED[scenario_id])
    for name, quoted in DOCUMENTED[scenario_id].items():
        assert failed[name] == pytest.approx(quoted, abs=MARGIN_TOL), name
