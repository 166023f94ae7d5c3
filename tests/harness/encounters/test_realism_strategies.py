"""The Hypothesis strategies cover ship size, environment and sensors."""

from __future__ import annotations

import json

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from harness.encounters.situation import GENERATED_ID_RE
from harness.encounters.strategies import environments, realistic_scenarios, sensor_specs, ship_sizes
from harness.oracles import default_oracle_config
from harness.pipeline import HarnessContext, evaluate_batch
from mvff.scenario import scenario_from_dict
from mvff.sim import SimContext
from mvff.sim.obstacles import build_obstacles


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


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(["head-on", "crossing-give-way"]).flatmap(realistic_scenarios))
def test_oracles_judge_the_true_tracks_of_realistic_runs(scenario) -> None:
    config = default_oracle_config().with_changes(collision={"rule": "hull-overlap"})
    result = evaluate_batch([scenario], HarnessContext(sim=SimContext.default(), oracles=config))
    traj = result.trajectory
    for k in (0, traj.n_steps // 2, traj.n_steps - 1):
        true_pos, _ = build_obstacles([scenario]).at(traj.t_min[k])
        np.testing.assert_allclose(traj.target_north_nm[:, :, k], true_pos[..., 0], atol=1e-9)
    collision = next(o for o in result.summary(0)["oracles"] if o["name"] == "no-collision")
    assert np.isfinite(collision["margin"])
