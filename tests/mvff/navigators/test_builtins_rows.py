"""The built-in navigators read their per-row parameters at a group's live rows
(mvff.navigators.builtins.SharedParams.take, rows_of): the arrays themselves while every row is
live, the live rows' values once some have ended."""

from __future__ import annotations

import numpy as np

from mvff.navigators.builtins import SharedParams, rows_of


def _shared(n: int) -> SharedParams:
    rng = np.random.default_rng(n)
    return SharedParams(**{name: rng.random(n) for name in SharedParams.__dataclass_fields__})


def test_every_row_live_reads_the_arrays_themselves_and_some_rows_read_their_values():
    shared = _shared(6)
    assert shared.take(np.arange(6)) is shared
    values = np.arange(6) * 10
    assert rows_of(values, np.arange(6)) is values
    live = np.array([0, 2, 5])
    part = shared.take(live)
    for name in SharedParams.__dataclass_fields__:
        assert np.array_equal(getattr(part, name), getattr(shared, name)[live])
    assert rows_of(values, live).tolist() == [0, 20, 50]
    assert shared.take(np.array([], dtype=np.intp)).mode_number.size == 0
