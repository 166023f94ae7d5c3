"""The worker pool a command keeps for its campaign and its witness search
(harness.campaign.pool): the same results as the campaign's and the search's own processes,
and a pool only where the campaign would use worker processes."""

from __future__ import annotations

from pathlib import Path

import pytest

from harness.campaign import CampaignConfig, run_campaign
from harness.campaign.pool import WorkerPool, campaign_pool, pool_workers
from harness.encounters import GenerationConfig
from harness.pipeline import HarnessContext
from harness.witness import search_witnesses
from mvff.scenario_io import load_scenario

EXAMPLES = Path(__file__).resolve().parents[3] / "examples" / "witness"
SHORT = GenerationConfig(min_range_nm=2.0, tcpa_min=(6.0, 8.0), max_tcpa_min=30.0)


@pytest.mark.parametrize("workers, count, batch, scheduler, witness, expected", [
    (2, 10_000, 500, None, True, 2),          # 20 units: both processes
    (4, 1_000, 500, None, False, 2),          # 2 units and no witness search: no more than the units
    (4, 1_000, 500, None, True, 4),           # the witness search's stages use every worker
    (2, 70, 500, None, True, 0),              # one unit: the campaign runs in this process
    (1, 10_000, 500, None, True, 0),          # workers 1: in this process
    (2, 10_000, 500, "tcp://h:1", True, 0),   # Dask decides
])
def test_a_pool_only_where_the_campaign_would_start_processes(workers, count, batch, scheduler, witness, expected):
    assert pool_workers(workers, count, batch, scheduler, witness) == expected


def test_campaign_pool_is_a_pool_of_the_campaigns_processes_or_none():
    """What `mvff campaign` and `mvff nightly` enter (unentered: nothing is spawned)."""
    pool = campaign_pool(CampaignConfig(count=10_000, workers=2), HarnessContext.default, witness=True)
    assert isinstance(pool, WorkerPool) and pool.workers == 2
    with campaign_pool(CampaignConfig(count=70, workers=2), HarnessContext.default, witness=True) as none:
        assert none is None
    with campaign_pool(None, HarnessContext.default, witness=True) as none:
        assert none is None


def test_a_pool_refuses_a_bad_worker_count_and_use_outside_its_block():
    with pytest.raises(ValueError, match="positive number of workers"):
        WorkerPool(0, HarnessContext.default)
    with pytest.raises(ValueError, match="positive number of workers"):
        WorkerPool(True, HarnessContext.default)
    with pytest.raises(RuntimeError, match="not running"):
        WorkerPool(2, HarnessContext.default).submit(print)


def test_the_campaign_and_the_witness_search_in_one_pool_give_the_serial_results(monkeypatch):
    """One pool of two processes runs a campaign's units, then every stage of a witness search
    (thresholds lowered so that each stage is cut in two): both equal the in-process results."""
    import harness.witness.search as search

    config = CampaignConfig(count=7, navigators=("mvff", "track-keeping"), batch_size=4, generation=SHORT,
                            mcap="none", workers=1)
    serial = run_campaign(config)
    ctx = HarnessContext.default()
    scenarios = [load_scenario(EXAMPLES / f) for f in ("head-on-avoidable.toml", "head-on-unavoidable.toml")]
    alone = search_witnesses(scenarios, ctx)
    monkeypatch.setattr(search, "MIN_PARALLEL_JOBS", 1)
    cut: list[int] = []
    slices = search._Judges._slices

    def spy(bases, jobs, parts):
        out = slices(bases, jobs, parts)
        cut.append(len(out))
        return out

    monkeypatch.setattr(search._Judges, "_slices", staticmethod(spy))
    with WorkerPool(2, HarnessContext.default) as pool:
        submitted: list[str] = []
        submit = pool.executor.submit

        def counting(fn, *args, **kwargs):
            submitted.append(fn.__name__)
            return submit(fn, *args, **kwargs)

        pool.executor.submit = counting      # the pool's processes, not this one, do the work
        pooled = run_campaign(config, pool=pool)
        shared = search_witnesses(scenarios, ctx, pool=pool)
    assert submitted.count("run_chunk") == 2 and submitted.count("_judge_candidates") >= 4
    assert pooled.summaries == serial.summaries
    assert cut and all(n == 2 for n in cut)        # every stage, the first included, in two slices
    assert [r.to_dict() for r in shared] == [r.to_dict() for r in alone]
    assert [r.scenario for r in shared] == [r.scenario for r in alone]


def _collector() -> tuple[tuple[int, int, int], int]:
    import gc

    return gc.get_threshold(), gc.get_freeze_count()


def test_spawned_workers_tune_their_garbage_collector_and_this_process_keeps_its_own():
    """Every spawned worker freezes what it imported and collects its oldest generation at
    WORKER_GC_GEN2_THRESHOLD (harness.campaign.pool.tune_gc); the caller's process is left as
    it was."""
    import gc

    from harness.campaign.pool import WORKER_GC_GEN2_THRESHOLD, spawn_executor

    before = gc.get_threshold(), gc.get_freeze_count()
    executor = spawn_executor(1)
    try:
        (young, middle, oldest), frozen = executor.submit(_collector).result(timeout=120)
    finally:
        executor.shutdown(wait=True)
    assert oldest == WORKER_GC_GEN2_THRESHOLD and (young, middle) == before[0][:2]
    assert frozen > 0                 # gc.freeze() ran: without it the count is 0
    assert (gc.get_threshold(), gc.get_freeze_count()) == before


def _gc_after(entry: str) -> tuple[int, tuple[int, int, int], int]:
    """(exit code, gc thresholds, frozen objects) of a fresh process after `harness.cli.<entry>`
    ran `mvff navigators` in it."""
    import json
    import subprocess
    import sys

    code = ("import gc, json, sys, contextlib, io, harness.cli as cli\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            f"    rc = cli.{entry}(['navigators'])\n"
            "print(json.dumps([rc, gc.get_threshold(), gc.get_freeze_count()]))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=True)
    rc, threshold, frozen = json.loads(out.stdout.strip().splitlines()[-1])
    return rc, tuple(threshold), frozen


def test_the_mvff_program_tunes_its_own_collector_and_main_leaves_it():
    """The console script is `harness.cli:program`, which tunes its process's collector as the
    workers' (a campaign's own process holds every run's summary); `main`, which library
    callers and tests run in their processes, does not."""
    import gc
    from importlib.metadata import entry_points

    from harness.campaign.pool import WORKER_GC_GEN2_THRESHOLD

    (script,) = [e for e in entry_points(group="console_scripts") if e.name == "mvff"]
    assert script.value == "harness.cli:program"
    rc, (young, middle, oldest), frozen = _gc_after("program")
    assert rc == 0 and oldest == WORKER_GC_GEN2_THRESHOLD and frozen > 0
    assert (young, middle) == gc.get_threshold()[:2]
    rc, threshold, frozen = _gc_after("main")
    assert rc == 0 and threshold == gc.get_threshold() and frozen == 0
