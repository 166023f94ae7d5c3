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
