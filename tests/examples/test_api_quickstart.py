"""examples/api_quickstart.py runs end to end, and a second run into the same directory
skips what is stored instead of storing it twice."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path
import pytest

pytestmark = pytest.mark.slow  # slow tier: the quickstart's campaign, run and resumed

ROOT = Path(__file__).resolve().parents[2]


def _run(out: Path) -> str:
    done = subprocess.run([sys.executable, str(ROOT / "examples" / "api_quickstart.py"), str(out)],
                          capture_output=True, text=True, timeout=900, cwd=out.parent)
    assert done.returncode == 0, done.stderr
    return done.stdout


def test_api_quickstart_runs_and_resumes(tmp_path):
    out = tmp_path / "out"
    first = _run(out)
    assert "loaded 2 scenario(s): paper-c-fig23, paper-c-fig26" in first
    assert "min passing distance 1.0 nm" in first
    # fig23's measured minimum distance (0.627 nm, README) is inside the stricter 1 nm profile.
    assert re.search(r"paper-c-fig23: FAIL, min distance 0\.627 nm, .*min-passing-distance", first), first
    assert "stored 2 run(s), skipped 0" in first
    assert re.search(r"campaign ci-s0-n7-g\w+: 7 run\(s\), \d+ failed, 0 of 1 unit\(s\) read back", first), first
    assert re.search(r"read 9 stored run\(s\) from out/: \{'ci-s0-n7-g\w+': 7, 'run': 2\}", first), first
    assert re.search(r"\d+ MCAP recording\(s\); \S+\.mcap holds \d+ messages", first), first

    second = _run(out)
    assert "stored 0 run(s), skipped 2" in second
    assert re.search(r"1 of 1 unit\(s\) read back", second), second
    assert "read 9 stored run(s)" in second
    summary = lambda text: [l for l in text.splitlines() if l.startswith("  paper-")]  # noqa: E731
    assert summary(first) == summary(second)
