"""One small night (a suite of one Sim C file and a generated campaign of one encounter per
kind), built once per session for the report tests."""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path

import pytest

from harness.campaign import ALL_KINDS
from harness.nightly import NightlyConfig, NightOutcome, run_night
from harness.report import build_report

REPO = Path(__file__).resolve().parents[3]


@dataclass(frozen=True)
class ReportedNight:
    """A night and its report, as `mvff nightly` writes them (the command builds the report)."""

    outcome: NightOutcome
    report: Path

    def __getattr__(self, name):
        return getattr(self.outcome, name)


@pytest.fixture(scope="session")
def night(tmp_path_factory):
    work = tmp_path_factory.mktemp("report")
    suite = work / "scenarios" / "simc"
    suite.mkdir(parents=True)
    shutil.copy(REPO / "scenarios" / "paper" / "paper-c-fig24.toml", suite)
    config = NightlyConfig(out_root=work / "nights", scenarios_root=work / "scenarios",
                           baseline=None, profile="ci", campaign_count=len(ALL_KINDS), workers=1,
                           progress=False, command_line="mvff nightly --profile ci (test)")
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(work)           # no default baseline here
        outcome = run_night(config)
        return ReportedNight(outcome, build_report(outcome.night_dir, stored=outcome.stored, oracles=config.oracles))
