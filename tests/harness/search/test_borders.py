"""The border mode: encounters lie on the intended side of each classification border, close to
it, reproducibly; the verdict table has both sides of every border for every navigator."""

from __future__ import annotations

import pytest

from harness.encounters import classify_encounter
from harness.search.borders import BORDERS, border_encounters, run_borders


@pytest.mark.parametrize("b", range(len(BORDERS)), ids=[x.name for x in BORDERS])
def test_border_encounters_lie_close_on_the_intended_side(b):
    border = BORDERS[b]
    draws = border_encounters(b, 12, seed=5)
    assert [side for _, side, _ in draws] == [0, 1] * 6
    for enc, side, coord in draws:
        # the classifier, rerun on the stored encounter, puts it on that side
        assert classify_encounter(enc)[0] is border.sides[side]
        assert (coord < 0) if side == 0 else (coord > 0)
        assert abs(coord) <= border.band
    assert border_encounters(b, 12, seed=5) == draws
    assert border_encounters(b, 12, seed=6) != draws


def test_verdict_table_has_both_sides_of_every_border_per_navigator(tmp_path):
    table = run_borders(("mvff", "track-keeping"), per_side=2, seed=0, out=tmp_path)
    keys = {(r.border, r.navigator, r.side) for r in table.rows}
    assert len(keys) == len(table.rows) == 2 * 2 * len(BORDERS)
    assert all(r.runs == 2 for r in table.rows)
    # Track keeping never manoeuvres: wherever an oracle asks for action it fails, on either side.
    tk = [r for r in table.rows if r.navigator == "track-keeping" and r.side == "crossing-give-way"]
    assert tk and all(r.passed < r.runs for r in tk)
    assert (tmp_path / "borders.md").read_text().count("\n") == len(table.rows) + 2
