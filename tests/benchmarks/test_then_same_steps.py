"""benchmarks.then_same_steps, in a small fake earlier tree (the real one is a git worktree of
issue 23's day, minutes to run; `recording_then_now` does that by hand): each work unit's
scenarios become the present campaign's of the same id, a run longer than the present one is
recorded up to its last step, and every writer call is listed with what it recorded."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

from benchmarks.trees import ROOT

FILES = {
    "harness/__init__.py": "",
    "harness/campaign/__init__.py": "",
    "harness/storage/__init__.py": "",
    "benchmarks/__init__.py": "",
    "mvff/__init__.py": "",
    "mvff/scenario.py": """
        from dataclasses import dataclass

        @dataclass(frozen=True)
        class Scenario:
            id: str
            duration_min: float
            origin: str

        def scenario_from_dict(data, source):
            return Scenario(data["id"], data["duration_min"], source)
        """,
    "harness/campaign/runner.py": """
        import dataclasses
        import numpy as np
        from mvff.scenario import Scenario
        import harness.storage.store as store

        @dataclasses.dataclass(frozen=True)
        class Trajectory:
            scenarios: tuple
            t_min: np.ndarray
            goal_time_min: np.ndarray

            def end_time_min(self):
                return np.fmin(np.array([s.duration_min for s in self.scenarios]), self.goal_time_min)

        def unit_scenarios(config, unit, encounters=None):
            # the earlier generator: other durations under the same ids, and one id of its own
            return [Scenario("a", 3.0, "then"), Scenario("b", 1.0, "then"), Scenario("c", 2.0, "then")]

        def campaign(out):
            scenarios = tuple(unit_scenarios(None, None))
            traj = Trajectory(scenarios, np.arange(0.0, 4.0, 0.5), np.full(len(scenarios), np.nan))
            for i, s in enumerate(scenarios):
                store.write_run_mcap(out / f"{s.id}~x.mcap", traj, i, note="kept")
        """,
    "harness/storage/store.py": """
        import json
        import numpy as np

        def write_run_mcap(path, trajectory, index, **kwargs):
            active = trajectory.t_min <= trajectory.end_time_min()[index] + 1e-9
            s = trajectory.scenarios[index]
            path.write_text(json.dumps({"steps": int(active.sum()), "origin": s.origin, **kwargs}))
            return path
        """,
    "benchmarks/campaign_stages.py": """
        from pathlib import Path
        import harness.campaign.runner as runner

        def main(argv):
            out = Path(argv[argv.index("--out") + 1])
            out.mkdir()
            runner.campaign(out)
            return 1
        """,
}


def test_the_earlier_tree_records_the_present_scenarios_up_to_the_present_steps(tmp_path):
    tree = tmp_path / "then"
    for name, text in FILES.items():
        (tree / name).parent.mkdir(parents=True, exist_ok=True)
        (tree / name).write_text(textwrap.dedent(text))
    # The present campaign: scenario a ran 3 steps (the earlier code's run of it goes on longer),
    # b 5 steps of a 2.0 min scenario (the earlier run is 5 steps too), no c; d is the present's own.
    present = {"a": {"steps": 3, "scenario": json.dumps({"id": "a", "duration_min": 3.5})},
               "b": {"steps": 5, "scenario": json.dumps({"id": "b", "duration_min": 2.0})},
               "d": {"steps": 2, "scenario": json.dumps({"id": "d", "duration_min": 0.5})}}
    (tmp_path / "present.json").write_text(json.dumps(present))
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "then_same_steps.py"),
                           str(tmp_path / "present.json"), str(tmp_path / "calls.json"), "--", "--out", str(out)],
                          cwd=tree, env={**os.environ, "PYTHONPATH": str(tree)}, capture_output=True, text=True)
    assert done.returncode == 1, done.stderr       # the campaign's own exit code is passed on
    calls = json.loads((tmp_path / "calls.json").read_text())
    assert [(c["scenario_id"], c["steps"], c["cut"], c["present"]) for c in calls] == [
        ("a", 3, True, True), ("b", 5, False, True), ("c", 5, False, False)]
    assert all(c["cpu_s"] >= 0 and c["bytes"] == (out / c["file"]).stat().st_size for c in calls)
    written = {p.name.split("~")[0]: json.loads(p.read_text()) for p in out.iterdir()}
    # a: the present scenario (3.5 min, 8 steps on its own), recorded up to the present's 3 steps
    assert written["a"] == {"steps": 3, "origin": "present:a", "note": "kept"}
    assert written["b"] == {"steps": 5, "origin": "present:b", "note": "kept"}
    assert written["c"] == {"steps": 5, "origin": "then", "note": "kept"}


def test_a_wrong_call_is_a_usage_error(tmp_path):
    done = subprocess.run([sys.executable, str(ROOT / "benchmarks" / "then_same_steps.py"), "x.json"],
                          cwd=tmp_path, capture_output=True, text=True)
    assert done.returncode == 2 and "usage:" in done.stderr
