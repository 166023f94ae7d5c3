"""Oracle validity as a test: for each oracle, a navigator that passes it (>= 95% of the runs
where it applies) and one that fails it (<= 80%), on the ci campaign (70 encounters) with every
navigator of the package. The pairs are those measured on 10,000 encounters
(docs/oracle_validity.md); an oracle without a passing or failing navigator among today's
navigators is a strict xfail carrying the 10,000-encounter numbers, so a new navigator that
closes the gap turns it into a failure to update (a new navigator is measured without any change
here: the campaign runs every NavigatorKind)."""

from __future__ import annotations

import pytest

from harness.campaign import CampaignConfig, run_campaign
from harness.campaign.summary import OracleVerdict, RunSummary
from harness.campaign.validity import oracle_validity
from harness.oracles import OracleName as ON
from measured_xfail import Measured, quote
from mvff.scenario import NavigatorKind

pytestmark = pytest.mark.slow  # slow tier: every navigator over the validity campaign

# (passes, fails), from the 10,000-encounter table.
DISCRIMINATION: dict[ON, tuple[str, str]] = {
    ON.NO_COLLISION: ("vff", "track-keeping"),
    ON.STARBOARD_FIRST_ACTION: ("mvff", "track-keeping"),
    # Generator version 2 (docs/witness.md): mvff 25/28 on the ci campaign (89 %, below the 95 %
    # bar; 28/28 on version 1), track-keeping 28/28, vff 6/28.
    ON.NO_PORT_TURN: ("track-keeping", "vff"),
    ON.READILY_APPARENT: ("vff", "mvff"),
    ON.STAND_ON_COURSE: ("track-keeping", "mvff"),
    ON.RETURN_TO_TRACK: ("mvff", "vff"),
    ON.GOAL_REACHED: ("mvff", "vff"),
    # Closed by sbmpc on generator version 1 (38/39 on the ci campaign, 97.4 % on 10,000
    # encounters, docs/oracle_validity.md); on version 2 sbmpc has 37/39 (94.9 %), colregs 39/39.
    ON.EARLY_ACTION: ("colregs", "track-keeping"),
    # Rule 17(b): on 10,000 encounters mvff 99.9 %, sbmpc 99.7 %, track-keeping 0.0 %.
    ON.STAND_ON_MUST_ACT: ("mvff", "track-keeping"),
    # Closed on the ci campaign once SB-MPC's prediction kept the route following in its loop
    # (sbmpc 67/70 on generator version 1; 97.4 % on 10,000 encounters); on version 2 sbmpc has
    # 65/70 (92.9 %), colregs 70/70.
    ON.MIN_PASSING_DISTANCE: ("colregs", "track-keeping"),
    # Rule 17(c), likewise (sbmpc 2/14 on the ci campaign; 31.0 % on 10,000, track-keeping 100 %).
    ON.STAND_ON_NO_PORT_TURN: ("track-keeping", "sbmpc"),
}
# Oracles without a discriminating pair on the ci campaign, with the number that makes the gap:
# the best pass rate where no navigator passes (>= 95 %), the worst where none fails (<= 80 %).
GAPS: dict[ON, Measured] = {
    ON.STAND_ON_SPEED: Measured(
        "no navigator fails: the worst on the ci campaign (generator version 2) is colregs at {worst} "
        "(18/20, its half-speed candidate under 17(a)(ii)), then sbmpc 19/20 (it slows in stand-on "
        "crossings); the others never change speed. On 10,000 encounters (version 1) sbmpc passes 87.7 %",
        {"worst": quote(18 / 20, 1e-9, "fraction of runs")}),
    ON.RUDDER_ANGLE_LIMIT: Measured(
        "no navigator fails: the simulator's actuator saturates at the limit (worst pass rate {worst}); "
        "scripted trajectories fail it (tests/harness/oracles)",
        {"worst": quote(1.0, 0.0, "fraction of runs")}),
    ON.RUDDER_RATE_LIMIT: Measured(
        "no navigator fails: the simulator's actuator limits the rate (worst pass rate {worst}); "
        "scripted trajectories fail it (tests/harness/oracles)",
        {"worst": quote(1.0, 0.0, "fraction of runs")}),
}


@pytest.fixture(scope="module")
def table():
    result = run_campaign(CampaignConfig(count=70, workers=1, navigators=tuple(NavigatorKind)))
    return oracle_validity(result.summaries)


def test_every_navigator_of_the_package_is_measured(table):
    assert table.navigators == tuple(k.value for k in NavigatorKind)
    assert set(DISCRIMINATION) | set(GAPS) == set(ON)


@pytest.mark.parametrize("oracle", list(DISCRIMINATION), ids=lambda o: o.value)
def test_oracle_has_a_passing_and_a_failing_navigator(table, oracle):
    row = table.row(oracle.value)
    passes, fails = DISCRIMINATION[oracle]
    assert passes in row.passing, (row.counts, row.passing)
    assert fails in row.failing, (row.counts, row.failing)


@pytest.mark.parametrize("oracle", [pytest.param(o, marks=gap.mark()) for o, gap in GAPS.items()],
                         ids=lambda o: o.value)
def test_oracle_without_a_discriminating_pair_today(table, oracle):
    row = table.row(oracle.value)
    if row.discriminates:
        return  # the gap is closed: the strict mark reports XPASS, and GAPS must be updated
    rates = [r for r in (row.rate(n) for n in table.navigators) if r is not None]
    measured = {}
    if not row.passing:
        measured["best"] = max(rates)
    if not row.failing:
        measured["worst"] = min(rates)
    GAPS[oracle].confirm(measured, oracle.value)


def _summary(navigator: str, passed: bool) -> RunSummary:
    verdict = OracleVerdict("no-collision", passed, 0.1 if passed else -0.1, "nm", 1.0, "t")
    return RunSummary(0, navigator, "r", "s", "head-on", "head-on", passed, not passed, 0.5, 1.0, (verdict,))


def test_pass_and_fail_bars():
    runs = ([_summary("a", True)] * 19 + [_summary("a", False)]          # 95 %: passes
            + [_summary("b", True)] * 4 + [_summary("b", False)]         # 80 %: fails
            + [_summary("c", True)] * 9 + [_summary("c", False)])        # 90 %: neither
    row = oracle_validity(runs).row("no-collision")
    assert row.passing == ("a",) and row.failing == ("b",) and row.discriminates
    assert row.counts == {"a": (19, 20), "b": (4, 5), "c": (9, 10)}
    assert "19/20 (95.0 %)" in oracle_validity(runs).render()


def test_the_command_stores_without_recordings_when_asked(tmp_path, capsys):
    from harness.campaign.validity import main
    code = main(["--count", "7", "--navigator", "track-keeping", "--workers", "1", "--out", str(tmp_path),
                 "--mcap", "none"])
    assert code in (0, 1)                    # 1: with one navigator no oracle has both a pass and a fail
    assert list((tmp_path / "dataset").rglob("*.parquet")) and not list(tmp_path.rglob("*.mcap"))
    assert "7 run(s)" in capsys.readouterr().out


def test_an_unknown_recording_choice_is_a_usage_error(capsys):
    from harness.campaign.validity import main
    with pytest.raises(SystemExit) as exit_:
        main(["--count", "7", "--mcap", "some"])
    assert exit_.value.code == 2 and "invalid choice: 'some'" in capsys.readouterr().err
