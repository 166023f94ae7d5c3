"""Campaigns through out-of-process navigators (closed loop, worker processes): the example client
gives the verdicts of the in-process reference, and a crashing or hanging child fails its own
work unit with a clear error while the other units' runs are stored and no child is left.

These need the navigator registry and the simulator on mvff.navigators.api (`--navigator
path/file.py:Class`); on a tree without them they are skipped, saying so.
"""

from __future__ import annotations

import math
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

pytest.importorskip("mvff.navigators.registry", reason="needs the navigator registry (mvff.navigators.registry)")

from harness import api  # noqa: E402

pytestmark = pytest.mark.slow  # slow tier: campaigns through navigator child processes

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[2]
CLIENT_SPEC = f"{ROOT / 'examples' / 'navigators' / 'starboard_process.py'}:StarboardProcess"
REFERENCE_SPEC = f"{HERE / 'starboard_reference.py'}:StarboardReference"
PLUGIN_FILE = ROOT / "examples" / "navigators" / "starboard_rule.py"
COUNT = 7  # one encounter of each kind, one work unit per navigator


def _by_index(result, navigator: str) -> dict:
    return {s.index: s for s in result.summaries if s.navigator == navigator}


@pytest.mark.parametrize("in_process, name", [
    (REFERENCE_SPEC, "starboard-reference"),
    (f"{PLUGIN_FILE}:StarboardRule", "starboard-rule"),
], ids=["test-reference", "example-plugin"])
def test_campaign_through_the_client_gives_the_in_process_verdicts(tmp_path, in_process, name):
    if not Path(in_process.rsplit(":", 1)[0]).is_file():
        pytest.skip(f"{in_process} is not in this tree")
    result = api.run_campaign(count=COUNT, navigators=[in_process, CLIENT_SPEC], workers=2, out=tmp_path / "out")
    ref, out = _by_index(result, name), _by_index(result, "starboard-rule-client")
    assert sorted(ref) == sorted(out) == list(range(COUNT))
    for k in range(COUNT):
        a, b = ref[k], out[k]
        assert a.run_id != b.run_id
        assert (a.passed, a.collision) == (b.passed, b.collision), k
        assert [(v.name, v.passed) for v in a.oracles] == [(v.name, v.passed) for v in b.oracles], k
        assert math.isclose(a.min_dist_nm, b.min_dist_nm, rel_tol=0, abs_tol=1e-9), k
    # Both outcomes occur, so agreement is not the trivial all-pass or all-fail.
    assert any(s.passed for s in ref.values()) and not all(s.passed for s in ref.values())


@pytest.mark.parametrize("behaviour, words", [
    ("crash", ["crashed", "exited with code 3", "segmentation fault (pretend)"]),
    ("hang", ["timed-out", "within 1 s"]),
])
def test_a_failing_child_fails_its_unit_and_loses_no_other_run(tmp_path, behaviour, words):
    plugin = tmp_path / "failing.py"
    plugin.write_text(textwrap.dedent(f"""
        import sys
        from mvff.navigators.process import ProcessNavigator

        class Failing(ProcessNavigator):
            name = "fake"
            version = "0"
            timeout_s = 1.0
            command = (sys.executable, {str(HERE / 'fake_navigator.py')!r}, {behaviour!r}, "30")
    """))
    out = tmp_path / "out"
    done = subprocess.run(
        [sys.executable, "-m", "harness.cli", "campaign", "--count", str(COUNT), "--navigator", "vff",
         "--navigator", f"{plugin}:Failing", "--workers", "2", "--out", str(out)],
        capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    for w in words + ["navigator process 'fake'", "step 30 reply", "gen-head-on-"]:
        assert w in done.stderr, done.stderr
    runs = api.read_runs(out)
    assert runs.groupby("navigator").size().to_dict() == {"vff": COUNT}
    left = subprocess.run(["pgrep", "-f", str(HERE / "fake_navigator.py")], capture_output=True, text=True)
    assert left.stdout.strip() == "", f"children left behind: {left.stdout}"
