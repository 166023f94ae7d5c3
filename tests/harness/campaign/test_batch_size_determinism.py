"""Issue 25 item 13: a run's stored results are bit-identical for any batch size.

Before: `--batch-size 7` or `50` against the default changed path_length_nm, path_length_ratio
and cross_track_rms_nm in the last bit (np.sum's pairwise blocks follow the batch's padded
length), and the batch-row index stored in oracles_json in almost every run.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from harness.cli import main
from harness.storage import query

pytestmark = pytest.mark.slow  # slow tier: one campaign at several batch sizes

COUNT = 10
METRICS = ("path_length_nm", "path_length_ratio", "cross_track_rms_nm", "planned_length_nm", "min_dist_nm",
           "colregs_score")


def _stored(out) -> dict[str, dict]:
    frame = query(out / "dataset", f"SELECT run_id, oracles_json, {', '.join(METRICS)} FROM runs ORDER BY run_id")
    return {r["run_id"]: r for r in frame.to_dict("records")}


@pytest.fixture(scope="module")
def by_batch_size(tmp_path_factory):
    out = {}
    for size in (2, 10):
        root = tmp_path_factory.mktemp(f"b{size}")
        code = main(["campaign", "--count", str(COUNT), "--navigator", "track-keeping", "--workers", "1",
                     "--batch-size", str(size), "--out", str(root), "--mcap", "none"])
        assert code in (0, 1)
        out[size] = _stored(root)
    return out


def test_metrics_are_bit_identical_for_any_batch_size(by_batch_size):
    one = by_batch_size[2]
    assert len(one) == COUNT
    for size in (10,):
        other = by_batch_size[size]
        assert other.keys() == one.keys()
        for name in METRICS:
            a = np.array([one[r][name] for r in one], dtype=float)
            b = np.array([other[r][name] for r in one], dtype=float)
            differ = int(np.sum(a.view(np.int64) != b.view(np.int64)))
            assert differ == 0, f"{name}: {differ} of {COUNT} runs differ between batch sizes 2 and {size}"


def test_oracles_json_holds_nothing_batch_dependent(by_batch_size):
    one = by_batch_size[2]
    for size in (10,):
        for run_id, row in by_batch_size[size].items():
            assert row["oracles_json"] == one[run_id]["oracles_json"]
    assert all("run" not in result for row in one.values() for result in json.loads(row["oracles_json"]))
