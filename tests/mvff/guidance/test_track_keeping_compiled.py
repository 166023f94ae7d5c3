"""The compiled track keeping (mvff.guidance.track_keeping.track_keeping_heading_compiled) against
the numpy form, bit for bit, on rows that reach every branch: on the track (a cross-track
distance of exactly +0 and -0), off it on both sides, beyond the safe region (escape), at the
waypoint itself, a zero weighted sum (S = 0 where beta is 0), NaN, and every packaged rule base.

hypot and arctan2 are numpy's in both forms (the loop does arithmetic only), so the bits are the
same on every CPU, AVX-512 dispatch or not."""

from __future__ import annotations

import zlib

import numpy as np
import pytest

from mvff.fuzzy.rulebase import load_rule_base, rule_base_names
from mvff.fuzzy.stack import RuleBaseStack
from mvff.guidance.route import leg_geometry
from mvff.guidance.track_keeping import compiles, track_keeping_heading, track_keeping_heading_compiled
from mvff.navigators.api import LegGeometry


def assert_same(actual: np.ndarray, desired: np.ndarray, what: str) -> None:
    np.testing.assert_array_equal(np.ascontiguousarray(actual).view(np.int64),
                                  np.ascontiguousarray(desired).view(np.int64), err_msg=what)


def rows(seed: int, n: int = 400):
    """Positions about legs in every direction (a quarter of them along an axis), the special
    rows first."""
    rng = np.random.default_rng(seed)
    course = rng.uniform(-np.pi, np.pi, n)
    course[: n // 4] = rng.choice([0.0, 0.5 * np.pi, np.pi, -0.5 * np.pi], n // 4)
    length = rng.uniform(5.0, 60.0, n)
    start = rng.uniform(-20.0, 20.0, (n, 2))
    end = start + length[:, None] * np.stack([np.cos(course), np.sin(course)], axis=1)
    along = rng.uniform(-5.0, 1.1, n) * length
    off = rng.choice([0.0, 1.0], n) * rng.uniform(-16.0, 16.0, n)
    direction = (end - start) / length[:, None]
    pos = start + along[:, None] * direction + off[:, None] * np.stack([-direction[:, 1], direction[:, 0]], axis=1)
    pos[0] = end[0]                                   # at the waypoint: e_a of a zero vector
    pos[1] = [np.nan, 0.0]
    waypoints = np.stack([start, end], axis=1)
    geom = leg_geometry(pos, waypoints, np.zeros(n, dtype=np.intp))
    cross = geom.cross_nm.copy()
    cross[2], cross[3] = 0.0, -0.0                     # exactly on the track, both zeros
    geom = LegGeometry(geom.start, geom.end, geom.direction, geom.length_nm, geom.along_nm, cross, geom.to_end_nm)
    mode_max = np.full(n, 10.0)
    mode_number = rng.choice([0.0, 1.0, 5.0, 10.0], n)
    mode_number[2:6] = 0.0
    safe = rng.choice([10.0, 4.0, 12.5], n)
    return pos, geom, mode_number, mode_max, safe


@pytest.mark.parametrize("rule_base", rule_base_names())
def test_the_compiled_track_keeping_equals_the_numpy_form_to_the_bit(rule_base):
    rules = load_rule_base(rule_base)
    assert compiles(rules)
    pos, geom, s, s_max, safe = rows(zlib.crc32(rule_base.encode()))
    want_psi, want_escape = track_keeping_heading(pos, geom, s, s_max, safe, rules)
    psi, escape = track_keeping_heading_compiled(pos, geom, s, s_max, safe, rules)
    np.testing.assert_array_equal(escape, want_escape)
    assert_same(psi, want_psi, rule_base)
    # The rows reach every branch: escape and not, NaN, the zero vector replaced by e_a.
    assert want_escape.any() and not want_escape.all() and np.isnan(want_psi).any()
    zero_sum = (s == 0.0) & ~want_escape & (np.abs(geom.cross_nm) < 1e-9)
    assert zero_sum.any()


def test_a_stack_of_rule_bases_takes_the_numpy_form():
    stack = RuleBaseStack.of([load_rule_base(name) for name in rule_base_names()])
    assert not compiles(stack)
    pos, geom, s, s_max, safe = rows(3, n=40)
    rule_rows = np.arange(40) % len(rule_base_names())
    want = track_keeping_heading(pos, geom, s, s_max, safe, stack, rule_rows)
    got = track_keeping_heading_compiled(pos, geom, s, s_max, safe, stack, rule_rows)
    np.testing.assert_array_equal(got[0], want[0])
    np.testing.assert_array_equal(got[1], want[1])
