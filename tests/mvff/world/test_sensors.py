"""The sensor model: each effect visible, the true states judged, and runs deterministic in any
batch split."""

from __future__ import annotations

import json

import numpy as np
import pytest

from harness.pipeline import HarnessContext, evaluate_scenarios
from mvff.scenario_io import scenario_from_dict
from mvff.sim import SimContext, simulate
from mvff.world.obstacles import build_obstacles
from mvff.world.sensors import build_sensors

DT_MIN = 0.1


def _scenario(sensors=None, *, sid="s", seed=0, target_east_nm=0.3, duration_min=30.0):
    data = {"id": sid, "seed": seed, "duration_min": duration_min, "dt_min": DT_MIN,
            "own_ship": {"north_nm": 0.0, "east_nm": 0.0, "heading_deg": 0.0, "speed_kn": 15.0,
                         "waypoints": [{"north_nm": 0.0, "east_nm": 0.0}, {"north_nm": 8.0, "east_nm": 0.0}]},
            "obstacles": [{"id": "t", "kind": "moving", "north_nm": 7.0, "east_nm": target_east_nm,
                           "course_deg": 180.0, "speed_kn": 12.0},
                          {"id": "u", "kind": "moving", "north_nm": 3.0, "east_nm": 4.0,
                           "course_deg": 270.0, "speed_kn": 10.0}]}
    if sensors is not None:
        data["sensors"] = sensors
    return scenario_from_dict(data)


def _reports(scenarios, steps=300, own=None):
    """What the navigator of each scenario sees at steps 0..steps-1 with own ship fixed at the
    origin: (reported pos (S, N, M, 2), reported vel, seen (S, N, M), true pos)."""
    sensors, obstacles = build_sensors(scenarios, DT_MIN), build_obstacles(list(scenarios))
    own = np.zeros((len(scenarios), 2)) if own is None else own
    out = [], [], [], []
    for k in range(steps):
        t = k * DT_MIN
        p, v = obstacles.at(t)
        sp, sv, seen = sensors.sense(k, t, own, p, v, obstacles.present)
        for acc, val in zip(out, (sp, sv, seen, p)):
            acc.append(val)
    return tuple(np.array(a) for a in out)


def test_default_sensors_see_the_true_states_and_change_nothing() -> None:
    exact, plain = _scenario({}, sid="exact"), _scenario(sid="plain")
    sp, sv, seen, p = _reports([exact])
    np.testing.assert_array_equal(sp, p)
    assert seen.all()
    tr = simulate([exact, plain], SimContext.default())
    np.testing.assert_array_equal(tr.own_east_nm[0], tr.own_east_nm[1])
    np.testing.assert_array_equal(tr.psi_d_deg[0], tr.psi_d_deg[1])


def test_position_noise_has_the_stated_spread_and_no_bias() -> None:
    sp, _, _, p = _reports([_scenario({"position_sigma_nm": 0.05})], steps=2000)
    err = (sp - p)[:, 0]                      # (T, M, 2)
    assert np.std(err) == pytest.approx(0.05, rel=0.08)
    assert abs(np.mean(err)) < 0.005
    # Independent between targets and axes.
    assert abs(np.corrcoef(err[:, 0, 0], err[:, 1, 0])[0, 1]) < 0.1
    assert abs(np.corrcoef(err[:, 0, 0], err[:, 0, 1])[0, 1]) < 0.1


def test_course_and_speed_noise() -> None:
    _, sv, _, _ = _reports([_scenario({"course_sigma_deg": 4.0, "speed_sigma_kn": 0.5})], steps=2000)
    vel = sv[:, 0, 0] * 60.0                  # target t: 12 kn on 180
    course = np.degrees(np.arctan2(vel[:, 1], vel[:, 0])) % 360.0
    speed = np.hypot(vel[:, 0], vel[:, 1])
    assert np.std(course) == pytest.approx(4.0, rel=0.1) and np.mean(course) == pytest.approx(180.0, abs=0.4)
    assert np.std(speed) == pytest.approx(0.5, rel=0.1) and np.mean(speed) == pytest.approx(12.0, abs=0.05)


def test_reports_come_at_the_update_interval() -> None:
    sp, _, seen, p = _reports([_scenario({"update_interval_s": 30.0})], steps=600)
    north = sp[:, 0, 0, 0]
    changes = np.flatnonzero(np.diff(north) != 0.0)
    gaps = np.diff(changes) * DT_MIN * 60.0
    assert set(np.round(gaps).astype(int)) == {30}
    # Between reports the position is stale by at most one interval (12 kn: 0.1 nm in 30 s).
    lag_nm = north[seen[:, 0, 0]] - p[seen[:, 0, 0], 0, 0, 0]
    assert 0.0 <= lag_nm.min() and lag_nm.max() <= 0.1 + 1e-9
    assert lag_nm.mean() == pytest.approx(0.05, abs=0.01)


def test_latency_shows_where_the_target_was() -> None:
    sp, _, seen, p = _reports([_scenario({"latency_s": 60.0})], steps=300)
    assert not seen[:10, 0].any() and seen[10:, 0].all()     # nothing arrives in the first minute
    # Target t at 12 kn southward: a report 1 min old shows it 0.2 nm further north.
    np.testing.assert_allclose(sp[10:, 0, 0, 0] - p[10:, 0, 0, 0], 0.2, atol=1e-9)


def test_dropouts_lose_reports_at_the_stated_rate() -> None:
    sp, _, _, p = _reports([_scenario({"dropout_probability": 0.3})], steps=3000)
    stale = np.any(sp[1:, 0] != p[1:, 0], axis=-1)   # the latest report was lost
    assert stale.mean() == pytest.approx(0.3, abs=0.03)


def test_targets_beyond_the_detection_range_are_not_seen() -> None:
    _, _, seen, p = _reports([_scenario({"detection_range_nm": 5.0})], steps=300)
    rng = np.hypot(p[:, 0, :, 0], p[:, 0, :, 1])
    np.testing.assert_array_equal(seen[:, 0], rng <= 5.0)
    assert seen[:, 0].any() and (~seen[:, 0]).any()


def test_noise_follows_the_seed_and_id_not_the_batch() -> None:
    noisy = {"position_sigma_nm": 0.05, "course_sigma_deg": 2.0, "update_interval_s": 10.0, "dropout_probability": 0.2}
    a, b = _scenario(noisy, sid="a"), _scenario(noisy, sid="b")
    alone = _reports([a])[0][:, 0]
    in_batch = _reports([b, _scenario(sid="plain"), a])[0][:, 2]
    np.testing.assert_array_equal(alone, in_batch)
    assert not np.array_equal(alone, _reports([b])[0][:, 0])
    assert not np.array_equal(alone, _reports([_scenario(noisy, sid="a", seed=1)])[0][:, 0])


def test_the_navigator_sees_noise_while_the_oracles_judge_the_true_tracks() -> None:
    noisy = _scenario({"position_sigma_nm": 0.1, "course_sigma_deg": 5.0, "speed_sigma_kn": 1.0,
                       "update_interval_s": 10.0, "latency_s": 5.0}, sid="noisy")
    plain = _scenario(sid="plain")
    tr = simulate([noisy, plain], SimContext.default())
    # Recorded targets are the true ones in both runs; own ship's commands differ.
    np.testing.assert_array_equal(tr.target_north_nm[0], tr.target_north_nm[1])
    assert not np.array_equal(tr.psi_d_deg[0], tr.psi_d_deg[1])


@pytest.mark.slow
def test_results_are_the_same_in_any_batch_split() -> None:
    sensors = {"position_sigma_nm": 0.08, "course_sigma_deg": 3.0, "speed_sigma_kn": 0.5,
               "update_interval_s": 10.0, "latency_s": 3.0, "dropout_probability": 0.1, "detection_range_nm": 6.0}
    scenarios = [_scenario(sensors, sid=f"r{i}", seed=i, target_east_nm=0.1 * i) for i in range(4)]
    ctx = HarnessContext.default()
    whole = {scenarios[i].id: _comparable(r.summary(k))
             for idx, r in evaluate_scenarios(scenarios, ctx) for k, i in enumerate(idx)}
    one_by_one = {s.id: _comparable(evaluate_scenarios([s], ctx)[0][1].summary(0)) for s in reversed(scenarios)}
    assert whole == one_by_one
    assert len({json.loads(v)["min_distance_nm"] for v in whole.values()}) == 4


def _comparable(summary: dict) -> str:
    """The summary as JSON (NaN-safe equality) without the row index of the batch it ran in."""
    oracles = [{k: v for k, v in o.items() if k != "run"} for o in summary["oracles"]]
    return json.dumps({**summary, "oracles": oracles}, sort_keys=True)
