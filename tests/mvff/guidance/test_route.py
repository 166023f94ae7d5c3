"""mvff.guidance.route: leg geometry (signed cross-track distance) and waypoint switching."""

import numpy as np
import pytest

from mvff.guidance.route import advance_legs, leg_geometry

# One route for three ships: north 10 nm, then east 10 nm.
WPS = np.tile(np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]]), (3, 1, 1))


def test_along_and_signed_cross_track_distance_starboard_positive():
    pos = np.array([[4.0, 3.0], [4.0, -3.0], [-2.0, 0.0]])        # east of, west of, behind leg 0
    g = leg_geometry(pos, WPS, np.zeros(3, int))
    np.testing.assert_allclose(g.along_nm, [4.0, 4.0, -2.0])
    # Heading north, starboard is east.
    np.testing.assert_allclose(g.cross_nm, [3.0, -3.0, 0.0])
    np.testing.assert_allclose(g.to_end_nm, [np.hypot(6, 3), np.hypot(6, 3), 12.0])
    np.testing.assert_allclose(g.length_nm, 10.0)
    np.testing.assert_allclose(g.direction, [[1.0, 0.0]] * 3)


def test_on_the_eastward_leg_starboard_is_south():
    g = leg_geometry(np.array([[8.0, 5.0]]), WPS[:1], np.array([1]))
    assert g.cross_nm[0] == pytest.approx(2.0) and g.along_nm[0] == pytest.approx(5.0)


def test_waypoint_is_passed_inside_acceptance_or_past_the_leg_end_final_only_inside():
    acc = np.full(3, 0.5)
    n = np.full(3, 3)
    # Inside the circle; abeam but past the end (10.2 nm along, 3 nm off); short of it, outside.
    pos = np.array([[9.7, 0.1], [10.2, 3.0], [9.0, 0.0]])
    leg, reached = advance_legs(pos, WPS, n, np.zeros(3, int), acc)
    assert leg.tolist() == [1, 1, 0] and not reached.any()
    # The final waypoint: past the end of the last leg does not count, only its acceptance circle.
    pos = np.array([[10.0, 9.6], [12.0, 10.5], [10.0, 11.0]])
    leg, reached = advance_legs(pos, WPS, n, np.ones(3, int), acc)
    assert leg.tolist() == [1, 1, 1] and reached.tolist() == [True, False, False]


def test_advance_legs_with_the_callers_geometry_is_the_same_as_without():
    """The simulator hands advance_legs the geometry it computed for the same legs."""
    acc = np.full(3, 0.5)
    n = np.full(3, 3)
    pos = np.array([[9.7, 0.1], [10.2, 3.0], [9.0, 0.0]])
    legs = np.zeros(3, int)
    given = advance_legs(pos, WPS, n, legs, acc, leg_geometry(pos, WPS, legs))
    own = advance_legs(pos, WPS, n, legs, acc)
    assert all(np.array_equal(a, b) for a, b in zip(given, own))
