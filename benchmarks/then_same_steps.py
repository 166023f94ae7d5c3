"""The code of issue 23's day recording the present runs: run by `recording_then_now` in the
earlier tree, as a script (`python <this file> PRESENT OUT -- <campaign_stages options>` with
`PYTHONPATH=<that tree>`), so that it imports that tree's harness and mvff. (A module that tree
lacks would still be found in this checkout's editable install; the script imports none.)

Why: the earlier generator made other scenarios under the same ids (longer routes: for the 461
encounters both trees generated from seed 21, 99 steps more each), so its recordings showed
more than the present ones, and neither a ratio per recording nor one per step compared the
same content. Here the earlier campaign simulates the present scenarios: each work unit's
scenarios (`harness.campaign.runner.unit_scenarios`) are replaced by the present campaign's
scenario of the same id, read from its recording's `scenario.json` attachment by the earlier
code's own `scenario_from_dict`. That code then simulates, judges and records them itself. A
run that still goes on longer than the present one (the simulator changed since) is recorded
up to the present run's last step and counted as cut; `recording_then_now` checks, file by
file, what the two recordings show (`recording_state`).

PRESENT: a JSON object, scenario id -> {"steps": the steps the present recording shows,
"scenario": its scenario JSON}. A scenario id missing from it keeps the earlier scenario and
is counted apart. OUT: a JSON list, one item per call of the writer: scenario id, CPU seconds
of the call (`time.process_time`), steps recorded, whether the scenario was the present one,
whether the run was cut.
"""

from __future__ import annotations

import dataclasses
import json
import sys
import time
from pathlib import Path


def _main(argv: list[str]) -> int:
    # Run as a file, this folder would come first on sys.path, and its modules (config, timing,
    # simulator, ...) would shadow top-level modules of those names for the earlier tree.
    if sys.path and Path(sys.path[0]).resolve() == Path(__file__).resolve().parent:
        sys.path.pop(0)
    if len(argv) < 3 or argv[2] != "--":
        print("usage: then_same_steps.py PRESENT.json OUT.json -- <campaign_stages options>", file=sys.stderr)
        return 2
    present = json.loads(Path(argv[0]).read_text())
    out = Path(argv[1])
    import numpy as np

    import harness.campaign.runner as runner
    import harness.storage.store as store
    from benchmarks import campaign_stages
    from mvff.scenario import scenario_from_dict

    scenarios = {sid: scenario_from_dict(json.loads(p["scenario"]), f"present:{sid}") for sid, p in present.items()}
    steps_of = {sid: p["steps"] for sid, p in present.items()}
    unit_scenarios = runner.unit_scenarios
    original = store.write_run_mcap
    calls: list[dict] = []

    def present_scenarios(config, unit, encounters=None):
        return [scenarios.get(s.id, s) for s in unit_scenarios(config, unit, encounters)]

    def same_steps(path, trajectory, index, **kwargs):
        sid = trajectory.scenarios[index].id
        t_min = trajectory.t_min
        ends = trajectory.end_time_min()
        own = int(np.count_nonzero(t_min <= ends[index] + 1e-9))
        want = steps_of.get(sid)
        cut = want is not None and 0 < want < own
        if cut:
            # The run ends at the present run's last step: active() is the steps up to its end.
            goal = trajectory.goal_time_min.copy()
            goal[index] = t_min[want - 1]
            trajectory = dataclasses.replace(trajectory, goal_time_min=goal)
        start = time.process_time()
        written = original(path, trajectory, index, **kwargs)
        cpu_s = time.process_time() - start
        calls.append({"scenario_id": sid, "cpu_s": cpu_s, "steps": want if cut else own, "cut": cut,
                      "present": sid in scenarios,
                      "file": Path(written).name, "bytes": Path(written).stat().st_size})
        return written

    runner.unit_scenarios = present_scenarios
    store.write_run_mcap = same_steps
    code = campaign_stages.main(argv[3:])
    tmp = out.with_name(out.name + ".tmp")
    tmp.write_text(json.dumps(calls))
    tmp.replace(out)
    return code


if __name__ == "__main__":
    raise SystemExit(_main(sys.argv[1:]))
