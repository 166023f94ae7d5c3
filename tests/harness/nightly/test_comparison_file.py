"""comparison.json keeps new and missing scenarios as columns (harness.nightly.compare.
comparison_file) and reads back as the same Comparison; older files (one object per change)
still read."""

from __future__ import annotations

import json

import pytest
from pydantic import ValidationError

from harness.nightly.compare import BaselineStatus, Change, ChangeKind, Comparison, comparison_file


def _comparison() -> Comparison:
    changes = [
        Change(kind=ChangeKind.NEW_SCENARIO, key="generated/gen-head-on-aa", campaign="c", scenario_id="gen-head-on-aa",
               run_id="gen-head-on-aa~0123456789ab", baseline_run_id=None, after=True),
        Change(kind=ChangeKind.NEW_FAILURE, key="generated/gen-head-on-bb", campaign="c", scenario_id="gen-head-on-bb",
               run_id="gen-head-on-bb~1", baseline_run_id="gen-head-on-bb~0", item="no-collision", before=True,
               after=False),
        Change(kind=ChangeKind.NEW_SCENARIO, key="generated/gen-head-on-cc", campaign="c", scenario_id="gen-head-on-cc",
               run_id="other-run-id", baseline_run_id=None, after=False),
        Change(kind=ChangeKind.MISSING_SCENARIO, key="paper/fig23", campaign="suite-paper", scenario_id="fig23",
               run_id=None, baseline_run_id="fig23~ffff", before=False),
    ]
    return Comparison(status=BaselineStatus.COMPARED, baseline_path="b.json", changes=changes, n_compared=1)


def test_the_file_form_reads_back_as_the_same_comparison():
    comparison = _comparison()
    data = comparison_file(comparison)
    assert [c["kind"] for c in data["changes"]] == ["new-failure"]
    new = next(b for b in data["scenario_changes"] if b["kind"] == "new-scenario")
    assert new["run_id_tail"] == ["~0123456789ab", ""] and new["run_id_whole"] == {"1": "other-run-id"}
    back = Comparison.model_validate(json.loads(json.dumps(data)))
    assert back == comparison and back.counts() == comparison.counts()
    # The older form, one object per change, reads as before.
    assert Comparison.model_validate(comparison.model_dump(mode="json")) == comparison


def test_a_malformed_block_is_an_error():
    data = comparison_file(_comparison())
    data["scenario_changes"][0]["passed"] = []
    with pytest.raises(ValidationError, match="columns of one length"):
        Comparison.model_validate(data)
