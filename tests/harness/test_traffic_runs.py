"""The harness over targets that navigate: every navigating ship is a run, judged and stored."""

from pathlib import Path

import numpy as np
import pytest

from harness.api import evaluate, read_runs
from harness.pipeline import HarnessContext, evaluate_batch
from mvff.scenario_io import load_scenario

ROOT = Path(__file__).resolve().parents[2]
HEAD_ON = load_scenario(ROOT / "scenarios" / "traffic" / "head-on-mvff-both.toml")


@pytest.fixture(scope="module")
def result():
    return evaluate_batch([HEAD_ON], HarnessContext.default())


def test_both_ships_are_runs_with_their_own_encounter_and_oracles(result):
    assert result.parent == (-1, 0) and result.n_given == 1 and result.views_of(0) == [1]
    own, other = result.summary(0), result.summary(1)
    assert own["scenario_id"] == HEAD_ON.id and other["scenario_id"] == f"{HEAD_ON.id}.other"
    assert own["run_id"] != other["run_id"]
    assert [t["encounter"] for t in own["targets"]] == ["head-on"]
    assert [(t["id"], t["encounter"], t["first_turn"]) for t in other["targets"]] == [("own-ship", "head-on", "starboard")]
    assert {o["name"] for o in other["oracles"]} >= {"no-collision", "give-way-starboard-first"}
    assert own["min_distance_nm"] == pytest.approx(other["min_distance_nm"])


def test_each_ships_counterfactual_is_that_ship_on_track_keeping(result):
    traj, cf = result.trajectory, result.counterfactual
    assert [s.own_ship.navigator.kind for s in cf.scenarios] == ["track-keeping", "track-keeping"]
    # In its counterfactual the other ship holds its line while own ship (mvff) avoids it.
    assert np.abs(cf.own_east_nm[1][cf.active()[1]]).max() < 0.05
    assert np.abs(traj.own_east_nm[1]).max() > 0.2
    assert cf.scenarios[1].obstacles[0].navigator.kind == "mvff"


def test_both_ships_trajectories_are_stored(tmp_path):
    evaluated = evaluate([HEAD_ON], out=tmp_path)
    assert evaluated.runs_stored == 2
    assert [s["scenario_id"] for s in evaluated.summaries()] == [HEAD_ON.id, f"{HEAD_ON.id}.other"]
    runs = read_runs(tmp_path)
    assert sorted(runs["scenario_id"]) == [HEAD_ON.id, f"{HEAD_ON.id}.other"]
    steps = read_runs(tmp_path, table="steps")
    assert steps.groupby("run_id").size().min() > 100


def test_each_ship_is_judged_in_its_own_role():
    crossing = load_scenario(ROOT / "scenarios" / "traffic" / "crossing-mvff-gives-way-to-sbmpc.toml")
    result = evaluate_batch([crossing], HarnessContext.default())
    own, other = result.summary(0), result.summary(1)
    assert own["targets"][0]["encounter"] == "crossing-give-way"
    assert other["targets"][0]["encounter"] == "crossing-stand-on"
    applied = {name: {o["name"] for o in s["oracles"]} for name, s in (("own", own), ("other", other))}
    assert "give-way-starboard-first" in applied["own"] and "stand-on-course" not in applied["own"]
    assert {"stand-on-course", "stand-on-speed"} <= applied["other"]
    assert "give-way-starboard-first" not in applied["other"]
    # Measured (docs/traffic.md): SB-MPC has no stand-on term, and alters 57.5 deg while standing on.
    course = next(o for o in other["oracles"] if o["name"] == "stand-on-course")
    assert course["passed"] is False and course["margin"] == pytest.approx(-52.51, abs=0.01)
    # ... and turns 34.7 deg to port of its own track-keeping run, own ship on its port side (17(c)).
    port = next(o for o in other["oracles"] if o["name"] == "stand-on-no-port-turn")
    assert port["passed"] is False and port["margin"] == pytest.approx(-29.65, abs=0.01)
