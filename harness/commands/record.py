"""`mvff record DIR --run-id ID | --where SQL`: an MCAP recording of any stored run, written later."""

from __future__ import annotations

import sys

from harness.commands.common import add_stored_run_options


def register(sub) -> None:
    p = sub.add_parser(
        "record", help="write MCAP recordings of stored runs (re-simulated, checked against the stored digest)",
        description="Write the MCAP recording of stored runs under DIR/mcap/<campaign>/<run id>.mcap. Each run is "
                    "simulated again from its stored scenario, rule base and oracle profile; the recording is "
                    "written only if the new trajectory has the run's stored trajectory digest (exit 2 naming the "
                    "run otherwise: the code has changed since the run was stored). Recordings on disk are kept.")
    add_stored_run_options(p)
    p.set_defaults(handler=main)


def main(args) -> int:
    from harness.storage.record import record_stored, stored_runs

    rows = stored_runs(args.dir, run_ids=args.run_id, where=args.where, campaign=args.campaign)
    if not len(rows):
        print(f"no stored run matches; nothing written under {args.dir}", file=sys.stderr)
        return 0
    done = record_stored(args.dir, rows)
    for rec in done:
        print(f"{rec.path}" + ("" if rec.written else "  (on disk already: kept, not rewritten)"))
    written = sum(r.written for r in done)
    print(f"{written} recording(s) written, {len(done) - written} already on disk (kept)", file=sys.stderr)
    return 0
