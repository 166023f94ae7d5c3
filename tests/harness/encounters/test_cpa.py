import numpy as np
import pytest

from harness.encounters import cpa, cpa_from_courses


def test_head_on_known_values():
    # Own ship north at 10 kn from the origin, target 10 nm ahead heading south at 10 kn:
    # closing at 20 kn = 1/3 nm/min, they meet after 30 min.
    tcpa, dcpa = cpa_from_courses(0.0, 0.0, 0.0, 10.0, 10.0, 0.0, 180.0, 10.0)
    assert tcpa == pytest.approx(30.0) and dcpa == pytest.approx(0.0, abs=1e-12)
    # The same with the target 1 nm to starboard: same TCPA, DCPA is the offset.
    tcpa, dcpa = cpa_from_courses(0.0, 0.0, 0.0, 10.0, 10.0, 1.0, 180.0, 10.0)
    assert tcpa == pytest.approx(30.0) and dcpa == pytest.approx(1.0)


def test_perpendicular_crossing_known_values():
    # r = (0, 6) nm, v = (-0.2, -0.2) nm/min: TCPA = 1.2 / 0.08 = 15 min, CPA at (-3, 3).
    tcpa, dcpa = cpa(0.0, 6.0, -0.2, -0.2)
    assert tcpa == pytest.approx(15.0) and dcpa == pytest.approx(np.hypot(3.0, 3.0))


def test_parallel_same_speed_and_zero_relative_velocity():
    tcpa, dcpa = cpa_from_courses(0.0, 0.0, 45.0, 12.0, 3.0, -4.0, 45.0, 12.0)
    assert tcpa == 0.0 and dcpa == pytest.approx(5.0)
    tcpa, dcpa = cpa(3.0, 4.0, 0.0, 0.0)
    assert tcpa == 0.0 and dcpa == 5.0
    # Relative speed just above the threshold is still motion.
    tcpa, _ = cpa(-1.0, 0.0, 1e-5, 0.0)
    assert tcpa == pytest.approx(1e5)


def test_opening_range_has_negative_tcpa():
    tcpa, dcpa = cpa_from_courses(0.0, 0.0, 0.0, 10.0, -2.0, 0.0, 180.0, 5.0)
    assert tcpa < 0 and dcpa == pytest.approx(0.0, abs=1e-12)


def test_broadcasting_matches_elementwise():
    rng = np.random.default_rng(1)
    own_n, own_e = rng.normal(size=(4, 1)), rng.normal(size=(4, 1))
    own_c, own_u = rng.uniform(0, 360, (4, 1)), rng.uniform(5, 20, (4, 1))
    tgt_n, tgt_e = rng.normal(scale=8, size=(4, 3)), rng.normal(scale=8, size=(4, 3))
    tgt_c, tgt_u = rng.uniform(0, 360, (4, 3)), rng.uniform(0, 20, (4, 3))
    tcpa, dcpa = cpa_from_courses(own_n, own_e, own_c, own_u, tgt_n, tgt_e, tgt_c, tgt_u)
    assert tcpa.shape == dcpa.shape == (4, 3)
    for i in range(4):
        for j in range(3):
            t1, d1 = cpa_from_courses(own_n[i, 0], own_e[i, 0], own_c[i, 0], own_u[i, 0],
                                      tgt_n[i, j], tgt_e[i, j], tgt_c[i, j], tgt_u[i, j])
            assert tcpa[i, j] == pytest.approx(t1) and dcpa[i, j] == pytest.approx(d1)
    # The CPA is a minimum of the range over time.
    t = np.linspace(-200, 200, 4001)[:, None, None]
    vo = np.stack([own_u * np.cos(np.radians(own_c)), own_u * np.sin(np.radians(own_c))]) / 60
    vt = np.stack([tgt_u * np.cos(np.radians(tgt_c)), tgt_u * np.sin(np.radians(tgt_c))]) / 60
    rng_nm = np.hypot(tgt_n - own_n + t * (vt[0] - vo[0]), tgt_e - own_e + t * (vt[1] - vo[1]))
    assert np.all(rng_nm.min(axis=0) >= dcpa - 1e-9)
