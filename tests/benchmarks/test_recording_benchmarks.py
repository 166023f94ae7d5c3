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


def test_recording_then_now_counts_the_steps_a_recording_shows(tmp_path):
    """The per-step figure of benchmarks.recording_then_now divides by the steps each recording
    shows, counted from its summary: the run's active steps, in the present format and the
    reference's (the format of the code it compares with)."""
    import numpy as np

    from benchmarks import recording_then_now
    from harness.campaign import CampaignConfig
    from harness.campaign.runner import unit_scenarios
    from harness.pipeline import HarnessContext, evaluate_batch
    from harness.storage.mcap_writer import write_run_mcap

    config = CampaignConfig(count=2, seed=21, navigators=("mvff",), batch_size=2)
    res = evaluate_batch(unit_scenarios(config, config.units()[0]), HarnessContext.default())
    for i in range(2):
        active = int(np.count_nonzero(res.trajectory.active_of(i)))
        for reference in (False, True):
            path = write_run_mcap(tmp_path / f"{i}-{reference}.mcap", res.trajectory, i, tcpa_min=res.cpa.tcpa_min[i],
                                  dcpa_nm=res.cpa.dcpa_nm[i], reference=reference)
            assert recording_then_now._steps(path) == active > 0
    same = {"cpu_s": 2.0, "calls": 4, "bytes": 4096, "steps": 1000, "cut": 1}
    then_row = {"cpu_s": 2.5, "calls": 5, "bytes": 5000, "steps": 1300, "same": same, "other": 1}
    m = {"count": 5, "seed": 21, "rounds": 1, "then": "a", "now": "b", "checked": 4, "long_runs": 0, "max_points": 500,
         "differ": ["s3: t=0 ns: latest differs"],
         "runs": {"then": [then_row], "now": [{"cpu_s": 0.5, "calls": 4, "bytes": 4096, "steps": 2000}]}}
    text = "\n".join(recording_then_now.render(m))
    # Then counts its recordings of the present scenarios only (not the one of its own).
    assert "**4.00x**" in text and "then 2000.0, now 250.0 CPU ms, 8.00x" in text
    assert "4 of its 5 encounters are scenarios the present campaign made (1 are not" in text
    assert "Same content (`recording_state`" in text and ": 3 of 4;" in text and "s3: t=0 ns: latest differs" in text
