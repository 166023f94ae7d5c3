"""Card lines simplified in display pixels (harness.report.simplify): every dropped point stays
within the stated tolerance of the drawn line, ends and corners are kept."""

from __future__ import annotations

import numpy as np
import pytest

from harness.report.simplify import simplified_indices, svg_points


def _distance_to_polyline(x, y, px, py):
    best = np.inf
    for k in range(len(px) - 1):
        dx, dy = px[k + 1] - px[k], py[k + 1] - py[k]
        length2 = dx * dx + dy * dy
        t = 0.0 if length2 == 0 else np.clip(((x - px[k]) * dx + (y - py[k]) * dy) / length2, 0.0, 1.0)
        best = min(best, np.hypot(x - (px[k] + t * dx), y - (py[k] + t * dy)))
    return best


@pytest.mark.parametrize("tol", [0.25, 0.5, 2.0])
def test_every_dropped_point_lies_within_the_tolerance(tol):
    rng = np.random.default_rng(7)
    t = np.linspace(0.0, 60.0, 600)
    px = 5.0 * t + 3.0 * np.sin(t / 3.0) + rng.normal(0, 0.2, t.size)
    py = 40.0 * np.cos(t / 10.0) + rng.normal(0, 0.2, t.size)
    idx = simplified_indices(px, py, tol)
    assert idx[0] == 0 and idx[-1] == t.size - 1 and np.all(np.diff(idx) > 0)
    assert len(idx) < t.size
    worst = max(_distance_to_polyline(px[i], py[i], px[idx], py[idx]) for i in range(t.size))
    assert worst <= tol + 1e-9


def test_a_straight_leg_is_two_points_and_a_turn_back_is_kept():
    x = np.linspace(0, 100, 101)
    assert list(simplified_indices(x, 2 * x, 0.5)) == [0, 100]
    out_and_back = np.concatenate([x, x[::-1][1:]])
    kept = simplified_indices(out_and_back, np.zeros_like(out_and_back), 0.5)
    assert 100 in kept                     # the turning point, on the line between the ends


def test_points_are_written_to_the_stated_decimals_without_non_finite_ones():
    assert svg_points(np.array([0.0, 1.04, np.nan, 2.0]), np.array([-0.01, 5.0, 1.0, 10.0]), 0.0, 1) == \
        "0,0 1,5 2,10"
