"""CPA from recorded own-ship states (heading, surge, sway) and target course/speed."""

from __future__ import annotations

import numpy as np
import pytest

from harness.encounters.cpa import cpa, cpa_from_states


def test_head_on_meets_in_the_middle():
    # Target 10 nm ahead on 180 at 15 kn, own ship 000 at 15 kn: closing at 0.5 nm/min.
    tcpa, dcpa = cpa_from_states(0.0, 0.0, 0.0, 15.0, 0.0, 10.0, 0.0, 180.0, 15.0)
    assert tcpa == pytest.approx(20.0) and dcpa == pytest.approx(0.0, abs=1e-12)


def test_lateral_offset_is_the_dcpa_and_past_cpa_is_negative():
    tcpa, dcpa = cpa_from_states(0.0, 0.0, 0.0, 15.0, 0.0, 10.0, 1.0, 180.0, 15.0)
    assert dcpa == pytest.approx(1.0) and tcpa == pytest.approx(20.0)
    tcpa, dcpa = cpa_from_states(0.0, 0.0, 0.0, 15.0, 0.0, -5.0, 0.0, 180.0, 15.0)
    assert tcpa == pytest.approx(-10.0) and dcpa == pytest.approx(0.0, abs=1e-12)


def test_sway_enters_the_own_velocity():
    # Heading north with 6 kn sway to starboard moves own ship east at 0.1 nm/min.
    tcpa, dcpa = cpa_from_states(0.0, 0.0, 0.0, 0.0, 6.0, 0.0, 3.0, 0.0, 0.0)
    assert tcpa == pytest.approx(30.0) and dcpa == pytest.approx(0.0, abs=1e-12)


def test_no_relative_motion_gives_range_and_zero_tcpa():
    tcpa, dcpa = cpa(np.array([3.0, 0.0]), np.array([4.0, 0.0]), np.zeros(2), np.zeros(2))
    assert list(tcpa) == [0.0, 0.0] and list(dcpa) == [5.0, 0.0]
