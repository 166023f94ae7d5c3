"""A failed run whose steps were not kept (campaign --steps none) still gets its track plot on
its card: simulated again and drawn only when the present code reproduces its stored trajectory
digest; a run whose digest differs says so instead of being drawn."""

from __future__ import annotations

import re

import pytest

from harness.campaign import CampaignConfig, run_campaign
from harness.report import ReportConfig, build_report
from harness.storage import load_stored_runs
from harness.storage.store import StepsSelection
from harness.report.payload import expanded_html
from mvff.navigators import builtins


def _cards(html: str) -> dict[str, str]:
    return {m["id"]: m["body"] for m in re.finditer(r'<details class="run-card" id="(?P<id>[^"]+)">(?P<body>.*?)</details>',
                                                   expanded_html(html), re.S)}


@pytest.fixture(scope="module")
def campaign(tmp_path_factory):
    out = tmp_path_factory.mktemp("no-steps")
    run_campaign(CampaignConfig(count=4, navigators=("mvff",), workers=1, out=out, steps=StepsSelection.NONE))
    return out


def test_cards_of_runs_without_steps_draw_the_re_simulated_track(campaign, tmp_path):
    runs = load_stored_runs(campaign).runs
    failed = runs[~runs["passed"].astype(bool)]
    assert len(failed) and not runs["steps_kept"].astype(bool).any()
    cards = _cards(build_report(campaign, tmp_path / "r", config=ReportConfig(worst_n=1)).read_text(encoding="utf-8"))
    assert len(cards) == len(failed)
    for body in cards.values():
        assert "<svg" in body and "is not drawn" not in body


def test_a_run_whose_digest_differs_is_not_drawn_and_says_why(campaign, tmp_path, monkeypatch):
    # The code changed since the runs were stored: the collision-avoidance offset one part in
    # 10^9 larger (as tests/harness/storage/test_record.py does), so no re-simulation has the digest.
    original = builtins.collision_avoidance_offset

    def changed(*args, **kwargs):
        psi_ca, avoiding = original(*args, **kwargs)
        return psi_ca * (1.0 + 1e-9), avoiding

    monkeypatch.setattr(builtins, "collision_avoidance_offset", changed)
    html = build_report(campaign, tmp_path / "r", config=ReportConfig(worst_n=1)).read_text(encoding="utf-8")
    bodies = list(_cards(html).values())
    assert bodies and all("is not drawn" in b and "trajectory_digest" in b for b in bodies)
