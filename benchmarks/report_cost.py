"""`python -m benchmarks.report_cost DIR`: what `mvff report DIR` costs, in CPU seconds of this
process, measured side by side in one run (stamped with commit and date): the whole report, the
witness tracks' re-simulation inside it, and one failed run's lean SVG card track against one
paper-style matplotlib figure of the same run."""

from __future__ import annotations

import datetime
import resource
import subprocess
import sys
import tempfile
from pathlib import Path


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def main(argv: list[str]) -> int:
    if len(argv) != 1 or not Path(argv[0], "dataset").is_dir():
        print("usage: python -m benchmarks.report_cost DIR (a directory written by --out)", file=sys.stderr)
        return 2
    import pandas as pd

    from harness.report import build_report, explore, figures
    from harness.report.tracks import Track, track_svg
    from harness.storage import load_stored_runs
    from harness.storage.restore import restore_trajectories

    run_dir = Path(argv[0])
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True).stdout.strip()
    with tempfile.TemporaryDirectory() as tmp:
        build_report(run_dir, Path(tmp) / "warm")         # imports and first calls out of the figures
        t = _cpu()
        build_report(run_dir, Path(tmp) / "report")
        full = _cpu() - t
    runs = load_stored_runs(run_dir).runs
    failed = [r for r in runs.to_dict("records") if not r["passed"]]
    t = _cpu()
    drawn, _ = explore._witness_tracks(run_dir, failed)
    witness = _cpu() - t
    kept = [r for r in failed if r.get("steps_kept", True)][:10]
    batch = next(restore_trajectories(run_dir / "dataset", pd.DataFrame(kept)))
    n = batch.trajectory.n_scenarios
    t = _cpu()
    for k in range(n):
        track_svg(Track.of(batch.trajectory, k))
    lean = (_cpu() - t) / n
    t = _cpu()
    for k in range(n):
        figures.trajectory_svg(batch.trajectory, k, f"b{k}", title="bench")
    mpl = (_cpu() - t) / n
    print(f"report cost of {run_dir.name}: {len(runs)} runs, {len(failed)} failed; commit {commit}, "
          f"{datetime.datetime.now(datetime.timezone.utc):%Y-%m-%d %H:%M} UTC")
    print("| item | CPU s |\n|---|---:|")
    print(f"| whole report (mvff report) | {full:.2f} |")
    print(f"| re-simulating {len(drawn)} witness track(s) | {witness:.2f} |")
    print(f"| one card track, lean SVG (mean of {n}) | {lean:.4f} |")
    print(f"| one trajectory figure, matplotlib (mean of {n}) | {mpl:.4f} |")
    print(f"ratio matplotlib / lean SVG per figure: {mpl / lean:.0f}x")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
