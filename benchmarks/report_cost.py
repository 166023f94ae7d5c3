"""`python -m benchmarks.report_cost DIR`: what `mvff report DIR` costs, in CPU seconds of this
process, measured side by side in one run (stamped with commit and date): the whole report, the
witness tracks' re-simulation inside it, and one failed run's lean SVG card track against one
paper-style matplotlib figure of the same run."""

from __future__ import annotations

import argparse
import resource
import sys
import tempfile
from pathlib import Path

from harness.experiments.readme_block import print_or_write, stamp

START = "<!-- report-cost:start (python -m benchmarks.report_cost --write docs/report.md) -->"
END = "<!-- report-cost:end -->"
CAMPAIGN = ("campaign", "--profile", "ci")    # what it measures when no DIR is given


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("dir", type=Path, nargs="?",
                        help="a directory written by --out (default: `mvff campaign --profile ci`, stored in a "
                             "temporary directory)")
    parser.add_argument("--workers", type=int, default=2, help="for the campaign it runs without DIR")
    parser.add_argument("--write", type=Path, metavar="FILE", help="replace the marked block in FILE")
    args = parser.parse_args(argv)
    if args.dir is None:
        with tempfile.TemporaryDirectory(prefix="mvff-report-cost-") as tmp:
            run = Path(tmp) / "ci-campaign"
            from harness.cli import main as mvff
            code = mvff([*CAMPAIGN, "--workers", str(args.workers), "--out", str(run)])
            if code not in (0, 1):                           # 1: the campaign's checks failed, as they do
                print(f"mvff {' '.join(CAMPAIGN)} exited {code}", file=sys.stderr)
                return code
            return main([str(run), *(["--write", str(args.write)] if args.write else [])])
    if not (args.dir / "dataset").is_dir():
        parser.error(f"{args.dir}: expected a directory written by --out (with dataset/), found none")  # exit 2
    import pandas as pd

    from harness.report import build_report, explore, figures
    from harness.report.tracks import Track, track_svg
    from harness.storage import load_stored_runs
    from harness.storage.restore import restore_trajectories

    run_dir = args.dir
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
    command = f"python -m benchmarks.report_cost <{run_dir.name}>" + (f" --write {args.write}" if args.write else "")
    lines = [START, "", stamp(command), "", f"{len(runs)} runs, {len(failed)} failed.", "",
             "| item | CPU s |", "|---|---:|",
             f"| whole report (mvff report) | {full:.2f} |",
             f"| re-simulating {len(drawn)} witness track(s) | {witness:.2f} |",
             f"| one card track, lean SVG (mean of {n}) | {lean:.4f} |",
             f"| one trajectory figure, matplotlib (mean of {n}) | {mpl:.4f} |", "",
             f"Ratio matplotlib / lean SVG per figure: {mpl / lean:.0f}x.", "", END]
    return print_or_write("\n".join(lines), args.write, START, END)


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
