"""benchmarks.recording_cost and benchmarks.recording_budget at tiny sizes: they run, check the
content they compare, and write their stamped docs blocks (nothing timed is judged)."""

from __future__ import annotations

from benchmarks import recording_budget, recording_cost
from harness.experiments.readme_block import STAMP_PATTERN


def test_recording_cost_compares_the_same_content_and_writes_its_block(tmp_path):
    m = recording_cost.measure(count=3, rounds=1, seed=21)
    assert m["same_content"] + m["long_runs"] == m["runs"] == 3
    # The 10-a-call writer is timed beside the others (its files were checked identical to present's).
    assert set(m["cpu_ms"]) == {*recording_cost.WRITERS, recording_cost.BATCHED}
    assert all(v > 0 for v in m["cpu_ms"].values())
    ref, new = m["topics"]["reference"], m["topics"]["present"]
    assert sum(v[1] for v in new.values()) < sum(v[1] for v in ref.values())   # fewer raw bytes sent
    page = tmp_path / "p.md"
    page.write_text(f"before\n{recording_cost.START}\nold\n{recording_cost.END}\nafter\n")
    text = recording_cost.block(m, "python -m benchmarks.recording_cost --count 3 --write p.md")
    assert STAMP_PATTERN.search(text) and "today / present" in text and "10 a call" in text


def test_recording_budget_counts_collisions_and_records_a_sample(tmp_path):
    m = recording_budget.measure(count=14, sample=2, workers=1, navigators=("track-keeping",))
    e = m["navigators"]["track-keeping"]
    assert e["runs"] == 14 and e["collisions"] >= 1          # track-keeping alone collides in these encounters
    assert e["recorded"] == min(2, e["collisions"]) and e["kib"] > 10
    page = tmp_path / "p.md"
    page.write_text(f"{recording_budget.START}\n{recording_budget.END}\n")
    assert recording_budget.main(["--count", "14", "--sample", "1", "--workers", "1", "--navigator", "track-keeping",
                                  "--write", str(page)]) == 0
    text = page.read_text()
    assert STAMP_PATTERN.search(text) and "| track-keeping | 14 |" in text
