"""Every committed regression replays against its sidecar, alone and through `mvff run`: the
same verdicts, the same numbers within `REPLAY_TOLERANCE`.

A failure here means the navigator, simulator, oracles or rule base changed what a known
scenario produces. If the change is intended, re-record: `python -m harness.regressions
rerecord scenarios/regressions/` (and review the diff of the sidecars).
"""

from __future__ import annotations

import contextlib
import io
import json
import sys

import pytest

from harness.cli import main as mvff_main
from harness.regressions import default_regressions_dir, load_regression, replay, replay_summary


def _regression_files() -> list:
    """The committed regressions; none found is an error, not a run of zero tests (a moved or
    renamed folder would otherwise replay nothing and pass)."""
    folder = default_regressions_dir()
    files = sorted(folder.glob("*.toml")) if folder.is_dir() else []
    if not files:
        raise pytest.UsageError(f"{folder}: expected the committed regression scenarios (*.toml with "
                                f"their .expected.json sidecars), found {'no such folder' if not folder.is_dir() else 'none'}")
    return files


FILES = _regression_files()


def _explain(res) -> str:
    return "; ".join(res.differences + res.notes)


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_replays_exactly(path, harness_ctx):
    res = replay(path, harness_ctx)
    assert res.matches, f"{path.name} diverged: {_explain(res)}"
    # The same verdicts in the same order; their numbers agree within REPLAY_TOLERANCE (checked
    # by `matches`), not to the bit: a sidecar recorded under one numpy build replays under
    # another with the last bits moved (3e-14 deg in an action-readily-apparent angle between
    # two numpy 2.x releases), which is not a divergence.
    assert [f.key for f in res.actual.failing_oracles] == [f.key for f in res.expected.failing_oracles]


@pytest.fixture(scope="module")
def mvff_run_summaries() -> tuple[int, dict[str, dict]]:
    """`mvff run --json` over the whole folder at once (one batch): exit code, summaries by id."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = mvff_main(["run", "--json", *map(str, FILES)])
    summaries = [json.loads(line) for line in out.getvalue().splitlines() if line.strip()]
    return code, {s["scenario_id"]: s for s in summaries}


@pytest.mark.parametrize("path", FILES, ids=[p.stem for p in FILES])
def test_mvff_run_replays_exactly(path, mvff_run_summaries, harness_ctx):
    code, summaries = mvff_run_summaries
    regression = load_regression(path)
    assert code == 1  # every kept regression is a failure
    res = replay_summary(regression, summaries[regression.scenario.id],
                         rule_base_hash=harness_ctx.sim.rules.hash, mvff_version=harness_ctx.code_version)
    assert res.matches, f"mvff run {path.name} diverged: {_explain(res)}"


def test_folder_is_complete():
    """Each failing property of the property tests has its regression, and nothing else is kept
    without a sidecar."""
    from test_colreg_properties import KNOWN_FAILURES, regression_id

    ids = {p.stem for p in FILES}
    missing = sorted(regression_id(t, o) for t, o in KNOWN_FAILURES if regression_id(t, o) not in ids)
    assert not missing, f"known failures without a kept regression: {missing}"
    for path in FILES:
        assert load_regression(path).expected.passed is False


def test_a_missing_or_empty_folder_is_an_error(tmp_path, monkeypatch):
    module = sys.modules[__name__]
    monkeypatch.setattr(module, "default_regressions_dir", lambda: tmp_path / "moved")
    with pytest.raises(pytest.UsageError, match="no such folder"):
        module._regression_files()
    (tmp_path / "moved").mkdir()
    with pytest.raises(pytest.UsageError, match="found none"):
        module._regression_files()
