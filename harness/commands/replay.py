"""`mvff replay DIR --run-id ID | --where SQL [--out DIR2]`: stored runs simulated again and checked."""

from __future__ import annotations

import sys
from pathlib import Path

from harness.commands.common import add_stored_run_options


def register(sub) -> None:
    p = sub.add_parser(
        "replay", help="simulate stored runs again and check them against what was stored",
        description="Simulate stored runs again from their stored scenario, rule base and oracle profile. A run "
                    "whose run identity or trajectory digest the present code does not reproduce is refused "
                    "(exit 2, naming the run: the code has changed since it was stored). Each reproduced run's "
                    "oracle results are compared with the stored ones, exactly: exit 1 when any differs, each "
                    "difference printed. --out stores the replayed runs in another directory with every step "
                    "kept (the steps of runs whose steps were not kept).")
    add_stored_run_options(p)
    p.add_argument("--out", type=Path, metavar="DIR2",
                   help="store the replayed runs here, with their steps (not DIR itself)")
    p.set_defaults(handler=main)


def main(args) -> int:
    from harness.storage.record import stored_runs
    from harness.storage.replay import replay_stored
    from mvff.errors import InputError

    if args.out is not None and args.out.resolve() == args.dir.resolve():
        raise InputError("mvff replay", "--out", "a directory other than DIR (the stored runs stay as they are)",
                         str(args.out))
    rows = stored_runs(args.dir, run_ids=args.run_id, where=args.where, campaign=args.campaign)
    if not len(rows):
        print(f"no stored run matches; nothing replayed from {args.dir}", file=sys.stderr)
        return 0
    replayed = replay_stored(args.dir, rows, args.out)
    for r in replayed:
        state = "reproduced" if r.identical else "DIVERGED"
        print(f"{r.campaign} {r.run_id}: {state}: trajectory digest {r.digest}, {r.n_results} oracle result(s)"
              + ("" if r.identical else f", {len(r.differences)} difference(s)"))
        for line in r.differences:
            print(f"  {line}")
    diverged = sum(not r.identical for r in replayed)
    where = f"; stored with their steps under {args.out}" if args.out is not None else ""
    print(f"{len(replayed)} run(s) replayed, {diverged} diverged{where}", file=sys.stderr)
    return 1 if diverged else 0
