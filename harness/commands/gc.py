"""`mvff gc ROOT --keep-nights N`: retention and compaction of the nights under a nightly root."""

from __future__ import annotations

import sys
from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser(
        "gc", help="keep the newest N nights whole; compact older ones to their runs, failures and regressions",
        description="Leave the newest N nights under ROOT as they are. Every older night keeps its runs table, "
                    "manifest, comparison, junit and report, and the steps and recordings of its failures and "
                    "regressions only; its Parquet files are compacted to one per table and partition. A night "
                    "collected before is skipped (and listed as such).")
    p.add_argument("dir", type=Path, help="the nightly output root (one directory per night)")
    p.add_argument("--keep-nights", type=int, required=True, metavar="N", help="newest nights left whole")
    p.add_argument("--workers", type=int, default=None, metavar="N",
                   help="partitions compacted at once, by threads (default: the CPUs, at most the campaign's "
                        "default worker count)")
    p.set_defaults(handler=main)


def main(args) -> int:
    from harness.campaign.runner import default_workers
    from harness.nightly.gc import collect
    from mvff.errors import InputError

    if args.workers is not None and args.workers < 1:
        raise InputError("mvff gc", "--workers", "an integer >= 1", args.workers)
    done = collect(args.dir, args.keep_nights, args.workers if args.workers is not None else default_workers())
    for n in done:
        if n.skipped:
            print(f"{n.night_id}: collected by an earlier gc (gc.json): skipped", file=sys.stderr)
        else:
            print(f"{n.night_id}: {n.runs} run(s) kept in the runs table, steps and recordings of "
                  f"{n.runs_kept_with_steps} failure(s) and regression(s); {n.parts_before} -> {n.parts_after} "
                  f"Parquet file(s), {n.recordings_removed} recording(s) removed; "
                  f"{n.bytes_before / 2**20:.1f} -> {n.bytes_after / 2**20:.1f} MiB", file=sys.stderr)
    if not done:
        print(f"nothing to collect under {args.dir}: at most {args.keep_nights} night(s)", file=sys.stderr)
    return 0
