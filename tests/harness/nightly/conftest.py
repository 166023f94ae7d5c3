"""Nights of a tiny suite (two of the paper's Simulation C files, no generated campaign), run
once per session through the `mvff` command line and shared by the nightly tests:

A: MVFF, no baseline  ->  `mvff baseline update --from A`  ->  B: MVFF against that baseline
(unchanged)  ->  C: the no-avoidance track-keeping navigator against it (a regression).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pytest
from nightly_helpers import Cli, make_suite_root, newest_night, run_cli


@dataclass(frozen=True)
class Nights:
    work: Path
    scenarios: Path
    out_root: Path
    baseline: Path
    a: Path
    b: Path
    c: Path
    cli_a: Cli
    cli_update: Cli
    cli_b: Cli
    cli_c: Cli


@pytest.fixture(scope="session")
def nights(tmp_path_factory) -> Nights:
    work = tmp_path_factory.mktemp("nightly")
    scenarios = make_suite_root(work)
    out_root = work / "nights"
    baseline = work / "baseline.json"
    common = ["--out", str(out_root), "--scenarios", str(scenarios), "--campaign-count", "0", "--no-progress"]
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(work)                             # the default baseline path (reports/...) does not exist here
        cli_a = run_cli("nightly", *common)
        a = newest_night(out_root)
        cli_update = run_cli("baseline", "update", "--from", str(a), "--baseline", str(baseline))
        cli_b = run_cli("nightly", *common, "--baseline", str(baseline))
        b = newest_night(out_root)
        cli_c = run_cli("nightly", *common, "--baseline", str(baseline), "--navigator", "track-keeping")
        c = newest_night(out_root)
    return Nights(work, scenarios, out_root, baseline, a, b, c, cli_a, cli_update, cli_b, cli_c)
