"""benchmarks.campaign_stages: CPU time per stage of one in-process campaign (nothing timed is judged)."""

from __future__ import annotations

import time

import pytest

from benchmarks.campaign_stages import (STAGES, Counters, Stage, _counted, instrument, main, run_campaign_counted,
                                       stage_table)

pytestmark = pytest.mark.slow  # slow tier: a campaign broken down into its stages

INNER_LOOP = "course controller and ship model (compiled inner loop)"


def test_every_stage_names_a_function_that_exists():
    counters = Counters()
    restore = instrument(STAGES, counters)   # raises AttributeError on a stale name
    restore()


def test_the_counters_wrap_and_are_removed_again():
    import harness.pipeline as pipeline

    original = pipeline.judge
    counters = Counters()
    restore = instrument([Stage("judge", "harness.pipeline", "judge")], counters)
    assert pipeline.judge is not original and pipeline.judge.__wrapped__ is original
    restore()
    assert pipeline.judge is original


def test_a_small_campaign_is_broken_down_into_its_stages(capsys):
    args = ["--count", "3", "--types", "head-on", "--navigator", "mvff", "--workers", "1"]
    start = time.process_time()
    total, code, counters, first_unit = run_campaign_counted(args)
    assert code in (0, 1)                       # 1: some oracle failed, still a full campaign
    assert 0 < total <= time.process_time() - start
    for label in ("generation: encounters", "simulation (runs and counterfactuals)", INNER_LOOP,
                  "judging (classify, evaluate, oracles, metrics, run ids)", "summaries"):
        assert counters.seconds[label] > 0 and counters.calls[label] >= 1, label
    assert counters.calls["summaries"] == 3 and "MCAP recordings" not in counters.calls   # no --out
    # Parts never exceed their stage.
    assert counters.seconds[INNER_LOOP] <= counters.seconds["ship motion (integrate)"]
    assert counters.seconds["ship motion (integrate)"] <= counters.seconds["simulation (runs and counterfactuals)"]
    scenarios, ctx = first_unit
    assert len(scenarios) == 3 and ctx.oracles is not None
    table = stage_table(total, counters)
    assert table[-1].startswith("| **campaign command** |") and any(INNER_LOOP in row for row in table)


def test_more_than_one_worker_is_refused():
    assert main(["--count", "3", "--workers", "2"]) == 2
    assert main(["--count", "3"]) == 2


def test_a_top_level_stage_inside_another_counts_once_in_other():
    counters = Counters()

    def inner():
        sum(range(200_000))

    wrapped_inner = _counted(inner, "inner", counters, top=True)
    outer = _counted(lambda: (wrapped_inner(), sum(range(200_000))), "outer", counters, top=True)
    outer()
    stages = [Stage("outer", "m", "f"), Stage("inner", "m", "g")]
    assert counters.nested == {"inner": counters.seconds["inner"]} and counters.open_top == 0
    total = counters.seconds["outer"] + 0.5
    other = next(row for row in stage_table(total, counters, stages) if row.startswith("| other"))
    assert other.split("|")[2].strip() == f"{total - counters.seconds['outer']:.2f}"
