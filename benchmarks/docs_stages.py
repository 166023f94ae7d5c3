"""Where a stored MVFF campaign's CPU time goes, the stage table of docs/benchmarks.md.

Run: `python -m benchmarks.docs_stages [--count 1000] [--write docs/benchmarks.md]`

One `mvff campaign --count N --navigator mvff --workers 1 --out TMP` (the default `--mcap` and
`--steps`, stored under a temporary directory that is removed afterwards) counted stage by stage
by benchmarks.campaign_stages, with the counterfactual table of its first work unit. The stages
are counted in this process, so the campaign runs with one worker whatever `--workers` says.
"""

from __future__ import annotations

import tempfile

from benchmarks.campaign_stages import counterfactual_table, run_campaign_counted, stage_table
from harness.experiments.readme_block import run_cli

__all__ = ["END", "START", "build", "main"]

START = "<!-- campaign-stages:start (python -m benchmarks.docs_stages --write docs/benchmarks.md) -->"
END = "<!-- campaign-stages:end -->"
FULL_COUNT = 1_000


def build(count: int, workers: int) -> str:
    del workers  # stages in worker processes would not be counted
    with tempfile.TemporaryDirectory(prefix="mvff-stages-") as out:
        argv = ["--count", str(count), "--navigator", "mvff", "--workers", "1", "--out", out]
        total, code, counters, first_unit = run_campaign_counted(argv)
    if code not in (0, 1):
        raise RuntimeError(f"mvff campaign {' '.join(argv)} exited {code}")
    lines = [START, "",
             f"`mvff campaign --count {count:,} --navigator mvff --workers 1 --out TMP` (exit {code}), CPU time "
             "(time.process_time) per stage, inclusive:", "", *stage_table(total, counters)]
    if counters.nested:
        lines += ["", "Stages called inside another stage count in both rows (here "
                  + ", ".join(f"{label} {seconds:.2f} s" for label, seconds in counters.nested.items())
                  + ", inside the witness search or the re-simulated most severe runs); \"other\" counts them once."]
    if first_unit is not None:
        lines += ["", *counterfactual_table(*first_unit)]
    return "\n".join(lines + ["", END])


def main(argv: list[str] | None = None) -> int:
    return run_cli(argv, description=__doc__.splitlines()[0], build=build, start=START, end=END,
                   default_count=FULL_COUNT, count_help=f"encounters (default {FULL_COUNT:,})")


if __name__ == "__main__":
    raise SystemExit(main())
