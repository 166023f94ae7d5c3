"""Fixtures of the property tier: one harness context, a cache of simulated batches, and the
folder failures are promoted into.

Where failures go (MVFF_REGRESSIONS_DIR wins when set):
- ci profile (the default): a pytest temporary folder, so `make test` never dirties the
  checkout even though the known failures (strict xfails) fail and write on every run;
- any other profile (nightly): the repository's `scenarios/regressions/`, where a new failure
  shows up in `git status` to be reviewed and committed.
"""

from __future__ import annotations

import os
from collections import OrderedDict
from collections.abc import Sequence
from pathlib import Path

import pytest

from harness.pipeline import BatchResult, HarnessContext, evaluate_batch
from harness.regressions import REGRESSIONS_ENV, default_regressions_dir, regressions_dir
from mvff.scenario import Scenario

# Batches kept: the parametrised properties of one encounter type run one after another and,
# derandomized, draw the same batches, so they share one simulation per batch. 64 batches of 8
# short runs is a few tens of MB.
CACHE_BATCHES = 64


class BatchCache:
    """evaluate_batch with memory: keyed by the batch's scenarios (content, in order)."""

    def __init__(self, ctx: HarnessContext, max_batches: int = CACHE_BATCHES) -> None:
        self.ctx = ctx
        self.max_batches = max_batches
        self.hits = 0
        self.misses = 0
        self._store: OrderedDict[tuple[str, ...], BatchResult] = OrderedDict()

    def evaluate(self, scenarios: Sequence[Scenario]) -> BatchResult:
        key = tuple(s.canonical_json() for s in scenarios)
        if key in self._store:
            self.hits += 1
            self._store.move_to_end(key)
            return self._store[key]
        self.misses += 1
        result = evaluate_batch(scenarios, self.ctx)
        self._store[key] = result
        if len(self._store) > self.max_batches:
            self._store.popitem(last=False)
        return result


@pytest.fixture(scope="session")
def harness_ctx() -> HarnessContext:
    return HarnessContext.default()


@pytest.fixture(scope="session")
def batch_cache(harness_ctx: HarnessContext) -> BatchCache:
    return BatchCache(harness_ctx)


@pytest.fixture(scope="session")
def ci_profile(pytestconfig: pytest.Config) -> bool:
    """True under the default `ci` Hypothesis profile (tests/conftest.py loads it)."""
    return pytestconfig.getoption("--hypothesis-profile") in (None, "ci")


@pytest.fixture(scope="session")
def promoting(ci_profile: bool) -> bool:
    """True when failures are written to a folder someone keeps (env var or not ci)."""
    return bool(os.environ.get(REGRESSIONS_ENV, "").strip()) or not ci_profile


@pytest.fixture(scope="session")
def regressions_out(promoting: bool, tmp_path_factory: pytest.TempPathFactory) -> Path:
    if os.environ.get(REGRESSIONS_ENV, "").strip():
        return regressions_dir(os.environ)
    return default_regressions_dir() if promoting else tmp_path_factory.mktemp("regressions")
