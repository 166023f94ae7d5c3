"""Worker processes that one command keeps for all of its parallel stages.

`mvff campaign` and `mvff nightly` run the campaign's work units and then the witness search in
worker processes. Each stage used to start its own (spawn), so every process paid its imports
and the loading of the compiled kernels from numba's cache again, about 1.5 to 2 CPU s a
process, and the witness search's first stage ran in the command's own process, which had
loaded nothing, while its worker started. A `WorkerPool` is started once, before the command
generates its encounters (or runs its suites), and warms each worker with one small judged run
meanwhile; the campaign's units and every stage of the witness search are then submitted to
the same warm processes.

Nothing of a result depends on which process computes it or on what it computed before: a
unit's batch and a witness stage's slices are independent of the process (tests/harness/
campaign/test_pool.py, and the worker-count determinism tests of the campaign and the witness).
"""

from __future__ import annotations

import contextlib
import math
import os
from collections.abc import Callable
from concurrent.futures import Future, ProcessPoolExecutor
from multiprocessing import get_context

__all__ = ["WORKER_GC_GEN2_THRESHOLD", "WorkerPool", "campaign_pool", "exit_with_parent", "pool_workers", "spawn_executor",
           "tune_gc", "warm_up"]


def exit_with_parent(parent_pid: int, poll_s: float = 0.5) -> None:
    """Worker initializer: end this worker when the campaign's process is gone.

    A worker blocked on its task pipe does not notice its parent was killed (SIGKILL runs no
    cleanup) and would stay alive holding its memory. A daemon thread polls the parent pid: an
    orphan is re-parented, so a changed pid means the campaign is gone. (PR_SET_PDEATHSIG is
    not used: it fires when the creating *thread* ends, which need not be the process.)
    """
    import threading
    import time

    def watch() -> None:
        while True:
            if os.getppid() != parent_pid:
                os._exit(1)
            time.sleep(poll_s)

    threading.Thread(target=watch, name="exit-with-parent", daemon=True).start()


# The oldest generation's threshold in worker processes (CPython's default is 10; see `tune_gc`).
WORKER_GC_GEN2_THRESHOLD = 1000


def tune_gc() -> None:
    """A worker's garbage collector: what it has imported frozen out of every collection
    (`gc.freeze`), and the oldest generation collected a hundredth as often.

    Why: a worker allocates many small objects per run (oracle results, summaries, rows), and
    each full collection walks every tracked object, the hundreds of thousands that the imports
    made (numpy, pandas, pyarrow, numba, pydantic) and the unit's results alike. In a 2,000-run
    unit in one process, collections took 0.66 to 0.76 of 18 CPU s, the six full ones 0.46 to
    0.53 s; frozen and with this threshold 0.26 to 0.28 s, one full collection, and the same
    peak RSS (912 to 916 MB either way; a /tmp script timing `gc.callbacks`, 2 rounds). The
    youngest generations keep CPython's thresholds, so short-lived cycles are still collected
    as soon as before. Nothing a worker computes depends on when garbage is collected. Only
    processes mvff starts for itself take this, and the `mvff` program's own process
    (`harness.cli.program`): a caller's own process (`mvff` called as a library, the test
    suite) keeps its collector as it is."""
    import gc

    gc.freeze()
    young, middle, _ = gc.get_threshold()
    gc.set_threshold(young, middle, WORKER_GC_GEN2_THRESHOLD)


def _worker_start(parent_pid: int) -> None:
    """The initializer of every spawned worker: `exit_with_parent`, then `tune_gc` (the worker
    has imported its main module by now, `harness.cli` for the `mvff` command)."""
    exit_with_parent(parent_pid)
    tune_gc()


def spawn_executor(workers: int) -> ProcessPoolExecutor:
    """`workers` processes started by spawn (no inherited threads, open files or DuckDB handles,
    and the same on every OS), each ending itself when this process is gone (`exit_with_parent`)
    and with its garbage collector tuned (`tune_gc`): the executor of every process backend here
    (campaigns, the witness search, the failure search)."""
    return ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn"),
                               initializer=_worker_start, initargs=(os.getpid(),))


def warm_up(ctx_factory: Callable) -> None:
    """A worker's first task: its imports and the first load of the shared compiled kernels
    (fuzzy engine, inner loop, recorder, oracles) by judging one short run steered by the
    baseline navigator. A navigator's own kernels load with its first unit, as before."""
    from harness.campaign.generate import generate_encounters, generate_scenarios
    from harness.pipeline import BASELINE_NAVIGATOR, evaluate_batch

    scenario = generate_scenarios(generate_encounters(1, 0), BASELINE_NAVIGATOR)[0]
    evaluate_batch([scenario], ctx_factory())


def pool_workers(workers: int, count: int, batch_size: int, scheduler: str | None = None,
                 witness: bool = True) -> int:
    """The pool for a campaign of `count` encounters in units of `batch_size`: 0 (none) where
    the campaign runs in this process or on a Dask scheduler; else as many processes as its
    units can use, or all `workers` when a witness search follows (its stages use every one)."""
    if scheduler is not None:
        return 0
    used = min(workers, math.ceil(count / batch_size))
    if used <= 1:
        return 0
    return workers if witness else used


class WorkerPool:
    """`workers` spawned processes (`spawn_executor`), each warmed by `warm_up(ctx_factory)` as
    it starts.

    A context manager; `submit` is `ProcessPoolExecutor.submit`. The pool ends with the block:
    tasks not yet handed to a process are cancelled, the others (a few at most, the warm-ups
    among them when the block ends early) are finished first."""

    def __init__(self, workers: int, ctx_factory: Callable):
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise ValueError(f"a worker pool needs a positive number of workers, got {workers!r}")
        self.workers = workers
        self._ctx_factory = ctx_factory
        self._executor: ProcessPoolExecutor | None = None

    def __enter__(self) -> "WorkerPool":
        self._executor = spawn_executor(self.workers)
        # One warm-up per process (submitted together, so that each starts a process); one that
        # lands on a process already warm costs a short run.
        for _ in range(self.workers):
            self._executor.submit(warm_up, self._ctx_factory)
        return self

    def __exit__(self, *exc) -> None:
        if self._executor is not None:
            self._executor.shutdown(wait=True, cancel_futures=True)
            self._executor = None

    @property
    def executor(self) -> ProcessPoolExecutor:
        if self._executor is None:
            raise RuntimeError("the worker pool is not running (use it as a context manager)")
        return self._executor

    def submit(self, fn: Callable, /, *args, **kwargs) -> Future:
        return self.executor.submit(fn, *args, **kwargs)


def campaign_pool(config, ctx_factory: Callable, witness: bool):
    """The pool of a command that runs the campaign `config` (a CampaignConfig, or None for
    none) and then, if `witness`, its witness search: a `WorkerPool` of `pool_workers`
    processes, or a null context (yielding None) where there is nothing to run in processes."""
    workers = 0 if config is None else pool_workers(config.n_workers, config.n_encounters, config.batch_size,
                                                    config.scheduler, witness=witness)
    return WorkerPool(workers, ctx_factory) if workers else contextlib.nullcontext()
