import numpy as np
import pytest

from mvff.scenario import ShipModelSpec
from mvff.ships.lee2004 import PSI, SURGE, SWAY, YAW_RATE, Lee2004Params, rk4_step, steady_turn


def paper_params(speed_nm_per_min=0.25):
    m = ShipModelSpec()
    return Lee2004Params(m.a_per_min, m.b_min, m.c_per_min, m.f_per_min, m.w_nm_per_rad2,
                         m.f_per_min * speed_nm_per_min, m.g1_nm_per_min, m.g2, m.f_per_min)


def run(x, delta, p, minutes, dt=0.01):
    for _ in range(int(round(minutes / dt))):
        x = rk4_step(x, delta, p, dt)
    return x


def test_paper_thrust_gives_steady_speed_S_over_f():
    p = paper_params(0.215 / 0.86)
    assert float(p.thrust_nm_per_min2) == pytest.approx(0.215)
    x = np.zeros((6, 1))
    x = run(x, np.zeros(1), p, 20.0)
    assert x[SURGE, 0] == pytest.approx(0.25, rel=1e-6)
    assert x[YAW_RATE, 0] == 0.0 and x[SWAY, 0] == 0.0


def test_straight_run_keeps_heading_and_covers_distance():
    p = paper_params()
    x = np.zeros((6, 1))
    x[SURGE] = 0.25
    x = run(x, np.zeros(1), p, 60.0)
    assert x[0, 0] == pytest.approx(15.0, rel=1e-9)  # 60 min at 15 kn is 15 nm north
    assert x[1, 0] == pytest.approx(0.0, abs=1e-12)


@pytest.mark.parametrize("rudder_deg", [5.0, 15.0, 35.0, -35.0])
def test_steady_turn_matches_analytic_balance(rudder_deg):
    p = paper_params()
    delta = np.radians(rudder_deg)
    r_ss, u_ss, v_ss = steady_turn(delta, p)
    x = np.zeros((6, 1))
    x[SURGE] = 0.25
    x = run(x, np.full(1, delta), p, 40.0)
    assert x[YAW_RATE, 0] == pytest.approx(r_ss, rel=1e-6)
    assert x[SURGE, 0] == pytest.approx(u_ss, rel=1e-5)
    assert x[SWAY, 0] == pytest.approx(v_ss, rel=1e-5)
    assert np.sign(x[YAW_RATE, 0]) == np.sign(rudder_deg)  # positive rudder turns to starboard


def test_hard_over_turn_keeps_sway_and_speed_bounded():
    p = paper_params()
    x = np.zeros((6, 1))
    x[SURGE] = 0.25
    history = []
    for _ in range(12):  # two hours hard over, sampled every 10 min
        x = run(x, np.full(1, np.radians(35.0)), p, 10.0)
        history.append(x[:, 0].copy())
    history = np.array(history)
    sway, surge = history[:, SWAY], history[:, SURGE]
    assert np.all(np.abs(sway) < 0.1) and np.all((surge > 0.05) & (surge < 0.26))
    # Settled: the last hour does not drift.
    assert np.ptp(sway[6:]) < 1e-9 and np.ptp(surge[6:]) < 1e-9
    assert np.isfinite(history).all() and history[-1, PSI] > 10 * np.pi


def test_steady_hard_over_yaw_rate_value():
    # a r + b r^3 = c delta at 35 deg: r ~ 1.14 rad/min, i.e. ~65 deg/min.
    r, u, v = steady_turn(np.radians(35.0), paper_params())
    assert 1.084 * r + 0.62 * r ** 3 == pytest.approx(3.553 * np.radians(35.0))
    assert 1.10 < r < 1.18
