"""Test tiers: Hypothesis profiles `ci` (default: small, deterministic) and `nightly` (long runs).

Select with `pytest --hypothesis-profile nightly`. The nightly profile keeps its example database
in `.hypothesis/nightly` at the repository root (failures found there are promoted into explicit
scenario files under scenarios/regressions/, because the database is keyed by test source).
"""

from __future__ import annotations

from pathlib import Path

from hypothesis import HealthCheck, settings
from hypothesis.database import DirectoryBasedExampleDatabase

ROOT = Path(__file__).resolve().parents[1]

settings.register_profile(
    "ci",
    max_examples=25,
    derandomize=True,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.register_profile(
    "nightly",
    max_examples=1000,
    deadline=None,
    database=DirectoryBasedExampleDatabase(str(ROOT / ".hypothesis" / "nightly")),
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
)
settings.load_profile("ci")


# Test tiers by marker. The default tier is what `make test` runs in a few minutes on 2 cores;
# tests marked `slow` (whole campaigns, every navigator over a generated set, long subprocess
# runs) form the slow tier, which `make test-slow` and CI run. Deselected, not skipped, so the
# summary line counts them and the header says how to run them.
TIERS = ("default", "slow", "all")


def pytest_addoption(parser):
    parser.addoption("--tier", choices=TIERS, default="default",
                     help="default: every test not marked slow; slow: only the slow ones; all: both")


def pytest_collection_modifyitems(config, items):
    tier = config.getoption("--tier")
    if tier == "all":
        return
    keep, drop = [], []
    for item in items:
        is_slow = item.get_closest_marker("slow") is not None
        (keep if is_slow == (tier == "slow") else drop).append(item)
    if drop:
        config.hook.pytest_deselected(items=drop)
        items[:] = keep


def pytest_report_header(config):
    tier = config.getoption("--tier")
    other = {"default": "the slow tier: --tier slow (make test-slow)",
             "slow": "the default tier: --tier default (make test)", "all": "nothing"}[tier]
    return f"mvff test tier: {tier}; not run here: {other}"
