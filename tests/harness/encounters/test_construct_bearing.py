"""construct_target's relative bearing in the math module equals the classifier's numpy one, to
the bit (harness.encounters.construct._relative_bearing_deg)."""

from __future__ import annotations

import numpy as np
import pytest

from harness.encounters.classify import relative_bearings
from harness.encounters.construct import _relative_bearing_deg


@pytest.mark.parametrize("seed", range(3))
def test_the_scalar_relative_bearing_is_the_classifiers_to_the_bit(seed):
    rng = np.random.default_rng(seed)
    for _ in range(20_000):
        own_n, own_e, tgt_n, tgt_e = (float(v) for v in rng.uniform(-20.0, 20.0, 4))
        if rng.random() < 0.2:      # dead ahead, or a hair to port (its bearing mod 360 rounds to 360)
            tgt_e = own_e + float(rng.choice([0.0, 1e-17, -1e-17]))
        heading = float(rng.choice([rng.uniform(0.0, 360.0), 0.0, 0.0, 90.0, 180.0, 359.9]))
        want, _ = relative_bearings(own_n, own_e, heading, tgt_n, tgt_e, 0.0)
        got = _relative_bearing_deg(own_n, own_e, heading, tgt_n, tgt_e)
        assert np.float64(got).tobytes() == np.float64(want).tobytes(), (own_n, own_e, heading, tgt_n, tgt_e)
        assert 0.0 <= got < 360.0
