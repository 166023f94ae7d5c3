"""harness.oracles.window_change: the largest change over a window, against a tolerance."""

import numpy as np

from harness.oracles.window_change import largest_change


def test_passed_points_at_the_largest_and_failed_at_the_first_step_beyond():
    change = np.array([[[0.0, 3.0, 1.0, 9.0, 4.0]], [[0.0, 1.0, 2.0, 1.0, 0.5]]])
    window = np.array([[[False, True, True, True, True]], [[True, True, True, True, False]]])
    checked = largest_change(change, window, 2.5)
    np.testing.assert_array_equal(checked.largest, [[9.0], [2.0]])
    np.testing.assert_array_equal(checked.passed, [[False], [True]])
    np.testing.assert_array_equal(checked.t_index, [[1], [2]])   # first beyond 2.5; where the 2.0 is


def test_outside_the_window_nothing_counts_and_an_empty_window_is_nan():
    change = np.array([[[50.0, 1.0, 50.0]], [[7.0, 7.0, 7.0]]])
    window = np.array([[[False, True, False]], [[False, False, False]]])
    checked = largest_change(change, window, 2.0)
    assert checked.largest[0, 0] == 1.0 and checked.passed[0, 0]
    assert np.isnan(checked.largest[1, 0]) and not checked.passed[1, 0]
