"""The harness's Python API end to end (harness/api.py; guide: docs/api.md).

    python examples/api_quickstart.py [OUT_DIR]

Loads the paper's head-on and crossing cases, judges them under a stricter oracle profile and
stores them, runs a small campaign into the same output directory, then reads everything back.
Without OUT_DIR it works in a temporary directory that it removes. Exit code 0 when every step
worked (whether the navigators passed their checks is reported, not required).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from harness import api

PAPER = Path(__file__).resolve().parents[1] / "scenarios" / "paper"


def main(out: Path) -> int:
    # 1. Scenarios: files and folders, validated before anything runs.
    scenarios = api.load_scenarios(PAPER / "paper-c-fig23.toml", PAPER / "paper-c-fig26.toml")
    print(f"loaded {len(scenarios)} scenario(s): {', '.join(s.id for s in scenarios)}")

    # 2. The oracle configuration: the packaged profile with a stricter passing distance.
    strict = api.oracle_profile(min_passing_dist_nm=1.0, name="strict-1nm")
    print(f"oracle profile {strict.name} (hash {strict.hash}), min passing distance {strict.min_passing_dist_nm} nm")

    # 3. Evaluate: simulate, judge and measure; store the runs under out/.
    evaluation = api.evaluate(scenarios, oracles=strict, out=out)
    for s in evaluation.summaries():
        failed = [o["name"] for o in s["oracles"] if not o["passed"]]
        print(f"  {s['scenario_id']}: {'PASS' if s['passed'] else 'FAIL'}, min distance "
              f"{s['min_distance_nm']:.3f} nm, run id {s['run_id']}" + (f", failed {failed}" if failed else ""))
    print(f"stored {evaluation.runs_stored} run(s), skipped {evaluation.runs_skipped}")

    # 4. A campaign: 7 generated encounters (one of each kind) for MVFF, stored beside them.
    campaign = api.run_campaign(count=7, navigators=["mvff"], workers=1, out=out, oracles=strict)
    print(campaign.matrix().render())
    print(f"campaign {campaign.name}: {len(campaign.summaries)} run(s), "
          f"{sum(not s.passed for s in campaign.summaries)} failed, "
          f"{campaign.units_from_store} of {campaign.units_total} unit(s) read back from {out.name}/")

    # 5. Read the stored runs back: a DataFrame per table, SQL, recordings.
    runs = api.read_runs(out)
    print(f"read {len(runs)} stored run(s) from {out.name}/: "
          f"{runs.groupby('campaign').size().to_dict()}")
    worst = api.query(out, "SELECT run_id, min_dist_nm FROM runs ORDER BY min_dist_nm LIMIT 1")
    print(f"closest approach: {worst.run_id[0]} at {worst.min_dist_nm[0]:.3f} nm")
    files = api.recordings(out)
    if files:
        rec = api.read_recording(files[0])
        print(f"{len(files)} MCAP recording(s); {files[0].name} holds {rec.message_count} messages")
    return 0


if __name__ == "__main__":
    if len(sys.argv) > 1:
        sys.exit(main(Path(sys.argv[1])))
    with tempfile.TemporaryDirectory() as tmp:
        sys.exit(main(Path(tmp) / "out"))
