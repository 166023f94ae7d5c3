"""Wall-clock timing: the best of a few repeats, each long enough to swamp timer resolution.

The minimum over repeats is the usual estimator for a benchmark (the `timeit` convention): noise
from other processes only ever adds time.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass


@dataclass(frozen=True)
class Timing:
    seconds_per_call: float
    calls: int          # calls timed in the best repeat
    repeats: int


def best_time(fn: Callable[[], object], repeat_s: float, repeats: int, warmup: bool = True) -> Timing:
    """Seconds per call of `fn`: the calls of a repeat double until it lasts `repeat_s`, then the
    best of `repeats` such repeats is taken. One untimed warm-up call absorbs first-touch costs."""
    if warmup:
        fn()
    number = 1
    while True:
        elapsed = _run(fn, number)
        if elapsed >= repeat_s or number >= 1 << 24:
            break
        number *= 2 if elapsed <= 0 else max(2, min(10, int(repeat_s / elapsed) + 1))
    best = elapsed
    for _ in range(repeats - 1):
        best = min(best, _run(fn, number))
    return Timing(best / number, number, repeats)


def _run(fn: Callable[[], object], number: int) -> float:
    start = time.perf_counter()
    for _ in range(number):
        fn()
    return time.perf_counter() - start


def time_once(fn: Callable[[], object]) -> tuple[float, object]:
    """(seconds, result) of one call: for the slow libraries, where one call is many evaluations."""
    start = time.perf_counter()
    result = fn()
    return time.perf_counter() - start, result
