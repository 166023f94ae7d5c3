"""Issue 23's time and memory targets, measured the way a user meets them: the commands run as
they are typed, one after the other, each timed from outside (docs/lean_nightly.md's blocks).

Run: `python -m benchmarks.nightly_time [--quick] [--workers 2] [--write docs/lean_nightly.md]`

It runs, in one process tree and in this order:

- the 10,000-encounter campaigns of the issue, `mvff campaign --profile ci --count 10000 --seed
  11 --workers W --navigator NAV --out DIR` for mvff and sbmpc, with the default storage and
  witness labels, then again with `--witness none` (targets: mvff under 60 s, sbmpc under 120 s
  of wall time with 2 workers);
- `mvff nightly --profile nightly --navigator NAV --workers W --out DIR --no-progress` for the four
  built-in navigators (target: under 10 min in all, peak RSS under 2 GB), each night compared
  with the committed reports/baseline.json as a user's first night would be;

and writes three blocks: the timing table (`START`/`END`), the nights' storage by part
(harness.experiments.night_storage's block, from the nights just stored), and the mvff night's
report page by part (benchmarks.report_size's block of docs/report.md, beside FILE).

Wall time is `time.perf_counter` around each command; CPU seconds and peak RSS come from the
kernel's accounting of the command's whole process tree (`os.wait4`: user + system of it and its
waited-for descendants; `ru_maxrss`, the largest single process of the tree). A command that exits
with 1 (its checks failed: the generated encounters hold failures, and the nightly's ci baseline
has none of the nightly's 10,000 scenarios) is a measurement; 2 or more is an error. Wall times
depend on everything else the machine runs: a block is only as good as the machine was idle,
and the stamp says when it was written. `--quick` (`make docs-quick`) runs 1,000 encounters
and the ci nightly instead, and the stamp says so; the targets are then not judged.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from benchmarks import report_size
from harness.experiments import night_storage
from harness.experiments.readme_block import print_or_write, stamp

__all__ = ["ALSO_WRITES", "END", "START", "Timed", "campaign_command", "main", "render", "timed"]

START = "<!-- nightly-time:start (python -m benchmarks.nightly_time --write docs/lean_nightly.md) -->"
END = "<!-- nightly-time:end -->"
# the other generators' blocks it writes from the nights it ran (harness.experiments.docs_blocks)
ALSO_WRITES = ("night-storage", "report-size")
NAVIGATORS = ("mvff", "track-keeping", "vff", "sbmpc")
CAMPAIGN_TARGET_S = {"mvff": 60.0, "sbmpc": 120.0}
NIGHTS_TARGET_S = 600.0
RSS_TARGET_GB = 2.0


@dataclass(frozen=True)
class Timed:
    """One command, timed from outside."""
    label: str
    command: tuple[str, ...]
    wall_s: float
    cpu_s: float
    peak_rss_gb: float
    exit_code: int


def timed(label: str, command: list[str], *, cwd: Path | None = None, env: dict[str, str] | None = None) -> Timed:
    """Run `command` to its end (its output to stderr, so a long run shows it is alive), in `cwd`
    with `env` (None: this process's)."""
    start = time.perf_counter()
    child = subprocess.Popen(command, stdout=sys.stderr, stderr=sys.stderr, cwd=cwd, env=env)
    _, status, usage = os.wait4(child.pid, 0)
    wall = time.perf_counter() - start
    child.returncode = os.waitstatus_to_exitcode(status)
    if child.returncode not in (0, 1):
        raise RuntimeError(f"{' '.join(command)} exited {child.returncode}")
    # ru_maxrss is in KiB on Linux
    return Timed(label, tuple(command), wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss * 1024 / 1e9,
                 child.returncode)


def _mvff() -> list[str]:
    # The `mvff` program's entry point (harness.cli.program); trees before it had only main.
    return [sys.executable, "-c", "import sys, harness.cli as cli; sys.exit(getattr(cli, 'program', cli.main)())"]


def campaign_command(count: int, workers: int, navigator: str, out: Path, *extra: str) -> list[str]:
    """The issue's campaign: `mvff campaign --profile ci --count N --seed 11 --workers W --navigator
    NAV [extra] --out DIR`, as this Python runs it."""
    return [*_mvff(), "campaign", "--profile", "ci", "--count", str(count), "--seed", "11", "--workers", str(workers),
            "--navigator", navigator, *extra, "--out", str(out)]


def _verdict(measured: float, target: float | None) -> str:
    if target is None:
        return "not judged (--quick)"
    return "met" if measured < target else "**not met**"


def render(campaigns: list[Timed], nights: list[Timed], count: int, quick: bool) -> str:
    rows = ["| command | wall | CPU s (user + sys) | peak RSS | exit | target | verdict |",
            "|---|---:|---:|---:|---:|---|---|"]
    for run in campaigns:
        navigator = run.label.split()[0]
        target = None if quick else CAMPAIGN_TARGET_S[navigator]
        rows.append(f"| {count:,}-encounter campaign, {run.label} | {run.wall_s:.1f} s | {run.cpu_s:.1f} | "
                    f"{run.peak_rss_gb:.2f} GB | {run.exit_code} | "
                    f"{'-' if target is None else f'under {target:.0f} s'} | {_verdict(run.wall_s, target)} |")
    for run in nights:
        rows.append(f"| nightly, {run.label} | {run.wall_s / 60:.1f} min | {run.cpu_s:.1f} | "
                    f"{run.peak_rss_gb:.2f} GB | {run.exit_code} | | |")
    wall = sum(n.wall_s for n in nights)
    rss = max(n.peak_rss_gb for n in nights)
    rows.append(f"| **nightly, the four navigators** | **{wall / 60:.1f} min** | {sum(n.cpu_s for n in nights):.1f} | "
                f"**{rss:.2f} GB** | | under {NIGHTS_TARGET_S / 60:.0f} min, under {RSS_TARGET_GB:.0f} GB | "
                f"{_verdict(wall, None if quick else NIGHTS_TARGET_S)}, "
                f"{_verdict(rss, None if quick else RSS_TARGET_GB)} |")
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="1,000 encounters and the ci nightly")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--write", type=Path, metavar="FILE", help="replace the marked blocks in FILE")
    args = parser.parse_args(argv)
    count, profile = (1000, "ci") if args.quick else (10000, "nightly")
    command = f"python -m benchmarks.nightly_time{' --quick' if args.quick else ''} --workers {args.workers}" \
              + (f" --write {args.write}" if args.write else "")
    with tempfile.TemporaryDirectory(prefix="mvff-nightly-time-") as tmp:
        root = Path(tmp)
        campaigns = []
        for witness in ("defaults", "--witness none"):
            for navigator in CAMPAIGN_TARGET_S:
                out = root / f"campaign-{navigator}-{len(campaigns)}"
                extra = [] if witness == "defaults" else witness.split()
                campaigns.append(timed(f"{navigator} ({witness})",
                                       campaign_command(count, args.workers, navigator, out, *extra)))
        nights = [timed(navigator, [*_mvff(), "nightly", "--profile", profile, "--navigator", navigator,
                                    "--workers", str(args.workers), "--out", str(root / "nights" / navigator),
                                    "--no-progress"])
                  for navigator in NAVIGATORS]
        night_dirs = [next(p.parent for p in sorted((root / "nights" / n).rglob("night.json"))) for n in NAVIGATORS]
        timing = "\n".join([START, "", stamp(command), "", render(campaigns, nights, count, args.quick), "", END])
        storage = "\n".join([night_storage.START, "", stamp(command), "", night_storage.render(night_dirs), "",
                             night_storage.END])
        if args.write is None:
            print(timing + "\n\n" + storage)
            return 0
        code = print_or_write(timing, args.write, START, END) or \
            print_or_write(storage, args.write, night_storage.START, night_storage.END)
        if code:
            return code
        # the mvff night's report page, by part (docs/report.md's block), while the night exists
        return report_size.main([str(night_dirs[0]), "--write", str(args.write.parent / "report.md")])


if __name__ == "__main__":
    sys.exit(main())
