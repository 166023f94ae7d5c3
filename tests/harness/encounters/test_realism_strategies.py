"""The Hypothesis strategies cover ship size, environment, sensors and targets that navigate."""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, find, given, settings
from hypothesis import strategies as st

from harness.encounters.situation import GENERATED_ID_RE
from harness.encounters.realism import with_realism
from harness.encounters.strategies import (encounters, environments, navigating_fields, realistic_scenarios,
                                           sensor_specs, ship_sizes)
from harness.encounters.situation import encounter_to_scenario
from harness.oracles import default_oracle_config
from harness.pipeline import HarnessContext, evaluate_batch
from mvff.errors import InputError
from mvff.scenario import OWN_SHIP_ID, Scenario
from mvff.scenario_io import load_scenario, scenario_from_dict, scenario_to_toml
from mvff.sim import SimContext
from mvff.world.obstacles import build_obstacles


@settings(max_examples=60, deadline=None)
@given(realistic_scenarios())
def test_realistic_scenarios_are_valid_and_carry_their_fields(scenario) -> None:
    again = scenario_from_dict(json.loads(scenario.canonical_json()), "round trip")
    assert again == scenario
    assert GENERATED_ID_RE.match(scenario.id)
    sized = [scenario.own_ship.length_m] + [o.length_m for o in scenario.obstacles]
    assert all(x is None for x in sized) or all(x is not None for x in sized)


@settings(max_examples=40, deadline=None)
@given(ship_sizes(), environments(), sensor_specs())
def test_each_drawn_table_validates(size, env, sensors) -> None:
    length, beam = size
    assert 0 < beam <= length
    data = {"id": "x", "duration_min": 10.0, "environment": env or None, "sensors": sensors,
            "own_ship": {"north_nm": 0.0, "east_nm": 0.0, "heading_deg": 0.0, "speed_kn": 10.0,
                         "length_m": length, "beam_m": beam, "waypoints": [{"north_nm": 1.0, "east_nm": 0.0}]}}
    scenario_from_dict({k: v for k, v in data.items() if v is not None})


@pytest.mark.slow
@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(["head-on", "crossing-give-way"]).flatmap(lambda t: realistic_scenarios(t, reactive=False)))
def test_oracles_judge_the_true_tracks_of_realistic_runs(scenario) -> None:
    config = default_oracle_config().with_changes(collision={"rule": "hull-overlap"})
    result = evaluate_batch([scenario], HarnessContext(sim=SimContext.default(), oracles=config))
    traj = result.trajectory
    for k in (0, traj.n_steps // 2, traj.n_steps - 1):
        true_pos, _ = build_obstacles([scenario]).at(traj.t_min[k])
        np.testing.assert_allclose(traj.target_north_nm[:, :, k], true_pos[..., 0], atol=1e-9)
    collision = next(o for o in result.summary(0)["oracles"] if o["name"] == "no-collision")
    assert np.isfinite(collision["margin"])


def _navigating(scenario: Scenario) -> list:
    return [o for o in scenario.obstacles if o.navigator is not None]


@pytest.mark.slow
@settings(max_examples=60, deadline=None)
@given(realistic_scenarios(multi=True))
def test_scenarios_with_navigating_targets_validate_and_round_trip_through_toml(scenario) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "s.toml"
        path.write_text(scenario_to_toml(scenario))
        assert load_scenario(path) == scenario
    assert scenario_from_dict(json.loads(scenario.canonical_json()), "json round trip") == scenario
    inner = scenario.own_ship.controller.inner_steps
    for o in _navigating(scenario):
        assert o.kind.value == "moving" and o.speed_kn > 0 and o.id != OWN_SHIP_ID
        assert o.controller is None or o.controller.inner_steps == inner
    for o in scenario.obstacles:
        if o.navigator is None:
            assert o.model is None and o.controller is None


def test_the_strategies_reach_every_new_field() -> None:
    # Each field is drawn by some example (not only the shrunk, scripted one); no shrinking, so
    # the first example found is returned.
    first = settings(max_examples=1000, deadline=None, phases=[Phase.generate], database=None)
    found = find(realistic_scenarios(multi=True),
                 lambda s: any(o.model is not None and o.controller is not None and o.navigator.kind != "mvff"
                               for o in _navigating(s)) and len(_navigating(s)) >= 2, settings=first)
    assert len(_navigating(found)) >= 2
    own = find(realistic_scenarios(), lambda s: any(o.navigator == s.own_ship.navigator for o in _navigating(s)),
               settings=first)
    assert _navigating(own)[0].navigator.kind == own.own_ship.navigator.kind


def test_navigating_fields_shrink_to_own_ships_navigator_with_the_defaults() -> None:
    assert find(navigating_fields(), lambda f: True, settings=settings(database=None)) == {"navigator": "own-ship"}


@settings(max_examples=20, deadline=None)
@given(encounters("static"), navigating_fields())
def test_navigating_fields_leave_static_targets_scripted(encounter, fields) -> None:
    scenario = encounter_to_scenario(encounter)
    assert with_realism(scenario, {"navigating": [fields]}) == scenario


def test_navigating_fields_need_one_entry_per_target() -> None:
    scenario = encounter_to_scenario(find(encounters("head-on"), lambda e: True))
    with pytest.raises(InputError) as info:
        with_realism(scenario, {"navigating": [None, None]})
    assert info.value.field == "navigating"


@settings(max_examples=3, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(realistic_scenarios("head-on", navigator="track-keeping"))
def test_every_navigating_target_is_judged_and_sees_own_ships_true_track(scenario) -> None:
    result = evaluate_batch([scenario], HarnessContext(sim=SimContext.default(), oracles=default_oracle_config()))
    traj = result.trajectory
    ships = _navigating(scenario)
    assert result.n_given == 1 and len(result.views_of(0)) == len(ships)
    for r in result.views_of(0):
        view = traj.scenarios[r]
        assert view.view_of.scenario_id == scenario.id and view.view_of.ship_id in [o.id for o in ships]
        # The view's own ship is the target's track in the scenario's run, and its target
        # "own-ship" is own ship's track, step for step while the view runs: the view ends when
        # the target reaches the end of its route (its goal), while in the scenario's run the
        # target sails on along its course; after that end a view's samples are padding.
        running = traj.t_min <= traj.end_time_min()[r] + 1e-9
        assert running.sum() > 1
        slot = traj.target_ids(0).index(view.view_of.ship_id)
        np.testing.assert_array_equal(traj.own_north_nm[r][running], traj.target_north_nm[0, slot][running])
        mine = traj.target_ids(r).index(OWN_SHIP_ID)
        np.testing.assert_array_equal(traj.target_east_nm[r, mine][running], traj.own_east_nm[0][running])
        names = [o["name"] for o in result.summary(r)["oracles"]]
        assert "no-collision" in names
