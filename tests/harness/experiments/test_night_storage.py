"""The night-storage block (harness.experiments.night_storage): sizes by part of stored nights,
the year's projection, and `make docs` skipping it with a message (it needs nights)."""

from __future__ import annotations

import json

from harness.experiments import docs_blocks
from harness.experiments.night_storage import night_sizes, render


def _night(root, navigator: str, mb: dict[str, float]):
    night = root / navigator / "20261224T000000Z"
    files = {"dataset/runs/x.parquet": mb["runs"], "report/index.html": mb["page"], "comparison.json": mb["cmp"],
             "mcap/nightly/a.mcap": mb["mcap"], "mcap/suite-paper/b.mcap": 0.5}
    for rel, size in files.items():
        (night / rel).parent.mkdir(parents=True, exist_ok=True)
        (night / rel).write_bytes(b"x" * int(size * 1e6))
    (night / "night.json").write_text(json.dumps({"navigator": navigator, "headline": {"runs": 10},
                                                  "changes": {"new-scenario": 3}}))
    return night


def test_sizes_by_part_and_the_year(tmp_path):
    a = _night(tmp_path, "mvff", {"runs": 2.0, "page": 1.0, "cmp": 0.5, "mcap": 1.5})
    b = _night(tmp_path, "vff", {"runs": 3.0, "page": 1.0, "cmp": 0.5, "mcap": 1.5})
    sizes = night_sizes(a)
    assert sizes["runs"] == 2_000_000 and sizes["page"] == sizes["report"] == 1_000_000
    assert sizes["mcap_generated_n"] == 1 and sizes["mcap_suites"] == 500_000 and sizes["comparison"] == 500_000
    assert sizes["total"] == sum(int(v * 1e6) for v in (2.0, 1.0, 0.5, 1.5, 0.5)) + (a / "night.json").stat().st_size
    table = render([a, b])
    per_night = (night_sizes(a)["total"] + night_sizes(b)["total"]) / 1e6
    assert f"365 x {per_night:.1f} MB" in table
    assert f"four navigators at their mean, {per_night / 2:.1f} MB a night: **{365 * 2 * per_night / 1e3:.1f} GB**" in table


def test_make_docs_skips_the_block_and_says_so(capsys):
    assert docs_blocks.main(["--only", "night-storage"]) == 0
    assert "night-storage skipped: it measures NIGHT_DIR" in capsys.readouterr().err
