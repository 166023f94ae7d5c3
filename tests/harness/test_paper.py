"""The paper's experiments as integration tests, and run_paper's outputs.

Checks per scenario (the paper claims every one for its method): no collision (min distance
> 0.1 nm), a passing distance of at least 0.5 nm, a starboard first turn for every moving
obstacle (COLREG; the paper: "it always passes to the right direction"), the final waypoint
reached, and that the obstacle comes inside the 4 nm collision-avoidance circle (otherwise the
case never exercises avoidance, though Fig. 21 shows it doing so).

The checks run on the default rule base (the member identified from the paper's evidence,
docs/rule_base_identification.md). What it still fails is marked xfail(strict=True) with the
numbers measured on a real run, asserted within a stated tolerance (tests/measured_xfail.py), so
a fix makes the test fail loudly and the mark must be removed, and a moved number or another
error is not taken for the known failure. The first reconstruction (`ruspini`) stays
selectable; its known Fig. 30 collision is checked as such below.
"""

from __future__ import annotations

import csv
import shutil
import math
from pathlib import Path

import pytest

from measured_xfail import Measured, quote
from harness.paper import (
    FIGURE_CAPTIONS,
    PaperCase,
    SummaryRow,
    expected_files,
    load_paper_cases,
    run_paper,
    summarise,
)
from mvff.errors import InputError
from mvff.scenario_io import scenario_to_toml
from harness.pipeline import simulate_with_counterfactual
from mvff.sim import SimContext, simulate

ROOT = Path(__file__).resolve().parents[2]
SCENARIO_DIR = ROOT / "scenarios" / "paper"

SIM_A_CASE = "paper-a-s01"
SIM_B = ["paper-b-a", "paper-b-b", "paper-b-c", "paper-b-d"]
SIM_C = [f"paper-c-fig{n}" for n in range(23, 31)]
WITH_OBSTACLE = SIM_B + SIM_C

COLLISION_NM = 0.1
MIN_PASSING_NM = 0.5
CA_RADIUS_NM = 4.0


# Measured with the default rule base (see the module docstring): (check, case) -> the failure.
KNOWN_FAILURES: dict[tuple[str, str], Measured] = {
    ("enters_circle", "paper-b-b"): Measured(
        "Sim B (b): the escape and return pass the obstacle at (22, 16) nm at {min_dist_nm:.3f} nm, so it "
        "never enters the 4 nm circle and avoidance is never exercised (Fig. 21b shows it is); no "
        "evaluated member of the family meets this together with the other cases "
        "(docs/rule_base_identification.md)",
        {"min_dist_nm": quote(5.746, 0.001, "nm")}),
}


def cases_for(check: str, ids: list[str]) -> list:
    return [pytest.param(i, marks=KNOWN_FAILURES[(check, i)].mark()) if (check, i) in KNOWN_FAILURES
            else i for i in ids]


def _holds(check: str, row: SummaryRow, holds: bool, detail: str) -> None:
    """Assert one paper check; a known failure is confirmed at its quoted numbers instead."""
    known = KNOWN_FAILURES.get((check, row.id))
    if known is not None and not holds:
        known.confirm({"min_dist_nm": row.min_dist_nm, "final_time_min": row.final_time_min}, f"{row.id}: {check}")
    assert holds, f"{row.id}: {check}: {detail}"


@pytest.fixture(scope="module")
def rows() -> dict[str, SummaryRow]:
    """Every measured case, simulated once per module: the 480-min runs (Sim A S = 1 and Sim B)
    as one batch, Sim C (150 min) as another."""
    cases = load_paper_cases(SCENARIO_DIR, only=[SIM_A_CASE, *SIM_B, *SIM_C])
    ctx = SimContext.default()
    refs: dict[str, tuple] = {}
    for group in ([c for c in cases if c.id in (SIM_A_CASE, *SIM_B)],
                  [c for c in cases if c.id in SIM_C]):
        traj, counterfactual = simulate_with_counterfactual([c.scenario for c in group], ctx)
        refs.update({c.id: ((traj, i), counterfactual) for i, c in enumerate(group)})
    measured = summarise(cases, [refs[c.id][0] for c in cases], [refs[c.id][1] for c in cases])
    return {r.id: r for r in measured}


@pytest.mark.parametrize("case_id", cases_for("no_collision", [SIM_A_CASE, *WITH_OBSTACLE]))
def test_no_collision(rows, case_id):
    row = rows[case_id]
    # Sim A has no obstacle: no distance to measure
    _holds("no_collision", row, not row.collision and (case_id == SIM_A_CASE or row.min_dist_nm > COLLISION_NM),
           f"collision {row.collision}, minimum distance {row.min_dist_nm} nm")


@pytest.mark.parametrize("case_id", cases_for("min_passing_distance", WITH_OBSTACLE))
def test_min_passing_distance(rows, case_id):
    row = rows[case_id]
    _holds("min_passing_distance", row, row.min_dist_nm >= MIN_PASSING_NM, f"{row.min_dist_nm} nm")


@pytest.mark.parametrize("case_id", cases_for("starboard_first", SIM_C))
def test_first_turn_starboard_for_moving_obstacles(rows, case_id):
    row = rows[case_id]
    _holds("starboard_first", row, row.first_turn == "starboard", f"first turn {row.first_turn}")


@pytest.mark.parametrize("case_id", cases_for("goal_reached", [SIM_A_CASE, *WITH_OBSTACLE]))
def test_final_waypoint_reached(rows, case_id):
    row = rows[case_id]
    _holds("goal_reached", row, row.goal_reached and math.isfinite(row.final_time_min),
           f"goal reached {row.goal_reached}, final time {row.final_time_min} min")


@pytest.mark.parametrize("case_id", cases_for("enters_circle", WITH_OBSTACLE))
def test_obstacle_enters_collision_avoidance_circle(rows, case_id):
    row = rows[case_id]
    _holds("enters_circle", row, row.entered_ca and row.min_dist_nm <= CA_RADIUS_NM,
           f"entered {row.entered_ca}, minimum distance {row.min_dist_nm} nm")


def test_first_reconstruction_stays_selectable_and_still_collides_in_fig30():
    # The rule base `ruspini` (Ruspini partitions): theta = F with phi = LB/RB has consequent 0,
    # so the ship runs into the slower vessel ahead (measured 0.000 nm). Selecting it by name must
    # reproduce that, so old results stay reproducible.
    from harness.metrics import target_metrics
    from mvff.scenario_io import load_scenario

    scenario = load_scenario(SCENARIO_DIR / "paper-c-fig30.toml").with_rule_base("ruspini")
    scenario = scenario.model_copy(update={"duration_min": 45.0})
    metrics = target_metrics(simulate([scenario], SimContext.default()))
    assert metrics["min_dist_nm"][0, 0] < COLLISION_NM


def test_sim_a_escapes_from_the_danger_region(rows):
    # Starts 15 nm off the track (outer edge of the danger region) and ends on it.
    row = rows[SIM_A_CASE]
    assert row.max_cross_track_nm == pytest.approx(15.0, abs=1e-6)
    assert row.first_turn == "none" and row.encounter == ""


# --- run_paper's files, on shortened copies of one case per simulation ---------------------

SHORT_CASES = ("paper-a-s01", "paper-b-a", "paper-c-fig23")


@pytest.fixture()
def short_scenario_dir(tmp_path) -> Path:
    src = load_paper_cases(SCENARIO_DIR, only=SHORT_CASES)
    out = tmp_path / "scenarios"
    out.mkdir()
    for case in src:
        short = case.scenario.model_copy(update={"duration_min": 12.0})
        (out / f"{case.id}.toml").write_text(scenario_to_toml(short), encoding="utf-8")
    return out


def test_run_paper_writes_every_expected_file(tmp_path, short_scenario_dir):
    out = tmp_path / "out"
    result = run_paper(out, scenario_dir=short_scenario_dir)
    names = {"fig20_simulation_a.png", "fig21_simulation_b.png", "fig23.png", "summary.csv", "summary.md"}
    assert {p.name for p in result.files} == names
    assert set(expected_files(load_paper_cases(short_scenario_dir))) == names
    assert {p.name for p in out.iterdir()} == names            # no temporaries left behind
    for name in names:
        if name.endswith(".png"):
            assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with open(out / "summary.csv", newline="") as fh:
        table = list(csv.DictReader(fh))
    assert [r["id"] for r in table] == list(SHORT_CASES)
    assert [r["simulation"] for r in table] == ["A", "B", "C"]
    assert table[0]["min_dist_nm"] == ""                        # no obstacle in Sim A
    assert float(table[2]["min_dist_nm"]) == pytest.approx(result.rows[2].min_dist_nm, abs=1e-4)
    md = (out / "summary.md").read_text()
    assert all(f"| {i} |" in md for i in SHORT_CASES)


def test_run_paper_only_writes_the_selected_figures(tmp_path, short_scenario_dir):
    result = run_paper(tmp_path / "out", scenario_dir=short_scenario_dir, only=["paper-c-fig23"])
    assert [p.name for p in result.files] == ["fig23.png", "summary.csv", "summary.md"]
    assert [r.id for r in result.rows] == ["paper-c-fig23"]


def test_unknown_only_id_is_an_input_error(short_scenario_dir, tmp_path):
    with pytest.raises(InputError) as err:
        run_paper(tmp_path / "out", scenario_dir=short_scenario_dir, only=["paper-c-fig99"])
    assert "paper-c-fig99" in str(err.value)


def test_scenario_id_outside_the_paper_is_an_input_error(tmp_path, short_scenario_dir):
    case = load_paper_cases(short_scenario_dir, only=["paper-c-fig23"])[0]
    (short_scenario_dir / "x.toml").write_text(
        scenario_to_toml(case.scenario.model_copy(update={"id": "my-own-case"})), encoding="utf-8")
    with pytest.raises(InputError) as err:
        load_paper_cases(short_scenario_dir)
    assert err.value.field == "id" and "x.toml" in err.value.source


def test_captions_and_panel_titles_follow_the_paper():
    cases = {c.id: c for c in load_paper_cases(SCENARIO_DIR)}
    assert isinstance(cases["paper-b-a"], PaperCase)
    # Paper coordinates (X = east, Y = north) of the obstacle, as in Fig. 21's captions.
    assert [cases[i].panel_title() for i in SIM_B] == [
        "(a) At (20, 22) nm.", "(b) At (22, 16) nm.", "(c) At (20, 11) nm.", "(d) At (35, 10) nm."]
    assert {cases[i].figure for i in SIM_C} == {f"fig{n}" for n in range(23, 31)}
    assert all(cases[i].figure in FIGURE_CAPTIONS for i in SIM_C)
    assert len(cases) == 23


def test_mvff_paper_out_stores_the_runs_behind_the_figures(tmp_path, capsys):
    from harness.cli import main
    from harness.storage import query

    shutil.copy(SCENARIO_DIR / "paper-c-fig23.toml", tmp_path / "paper-c-fig23.toml")
    out = tmp_path / "out"
    assert main(["paper", "--out", str(out), "--scenarios", str(tmp_path)]) == 0
    capsys.readouterr()
    runs = query(out / "dataset", "select scenario_id, campaign from runs")
    assert list(runs["scenario_id"]) == ["paper-c-fig23"] and list(runs["campaign"]) == ["paper"]
    assert (out / "fig23.png").is_file() and len(list((out / "mcap" / "paper").glob("*.mcap"))) == 1
