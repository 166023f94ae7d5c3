"""The realism benchmark at a tiny size: every variant measured, ratios printed (no timing checks)."""

from benchmarks.config import RealismBenchConfig
from benchmarks.realism import run_realism
import pytest

pytestmark = pytest.mark.slow  # slow tier: every realism factor against plain


def test_every_factor_and_rule_is_measured_against_plain():
    section = run_realism(RealismBenchConfig(scenarios=3, duration_min=0.5, repeats=1))
    assert section.facts["sim.plain.ratio"] == 1.0
    for name in ("constant current", "varying current + wind drift", "sensors", "all factors",
                 "reactive (target runs mvff)"):
        assert section.facts[f"sim.{name}.ratio"] > 0
    for rule in ("hull-overlap", "ship-domain"):
        assert section.facts[f"judge, {rule}.ratio"] > 0
    text = "\n".join(section.details)
    assert "time / plain" in text and "| sensors |" in text and "| judge, hull-overlap |" in text
