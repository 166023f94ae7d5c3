"""`mvff witness`: for each encounter, a simple manoeuvre that keeps every oracle (or none), and
witness labels on the failed runs of a stored campaign (harness.witness)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from harness.commands.common import add_oracles_option, add_rule_base_option, context_factory, load_inputs


def register(sub) -> None:
    p = sub.add_parser(
        "witness", help="was it avoidable? search a simple manoeuvre that passes every oracle",
        description="For each scenario FILE, search the manoeuvre family (hold; course alteration to "
                    "starboard or port, started at a time, held, then back to the route; speed "
                    "reduction; stand on, then act) in the same simulator, traffic and environment, "
                    "judged by the same oracle profile. Prints the witness or, when none of the "
                    "candidates passes, the closest and the oracles it fails; exit 1 when any file has "
                    "no witness. With --campaign DIR, label the failed runs stored under DIR instead "
                    "(avoidable / unavoidable, stored beside the runs; a rerun labels only new runs).")
    p.add_argument("files", nargs="*", metavar="FILE", help="scenario .toml / .json or TrafficSituation .json")
    p.add_argument("--campaign", type=Path, metavar="DIR",
                   help="a run directory (mvff campaign/run --out, a night): label its stored failed runs")
    p.add_argument("--sample", type=int, metavar="K",
                   help="with --campaign: label at most K failed runs per navigator (default: all)")
    p.add_argument("--all-runs", action="store_true", help="with --campaign: label passing runs too")
    p.add_argument("--workers", type=int, metavar="N",
                   help="search the encounters in N worker processes (default: as mvff campaign; "
                        "the same labels for any N)")
    p.add_argument("--out", type=Path, metavar="DIR",
                   help="write each FILE's witness (or closest candidate) as DIR/<scenario id>.toml")
    p.add_argument("--json", action="store_true", help="one JSON object per FILE")
    add_rule_base_option(p)
    add_oracles_option(p)
    p.set_defaults(handler=main)


def main(args) -> int:
    from mvff.errors import InputError

    if args.campaign is not None:
        if args.files or args.out is not None or args.json or args.oracles is not None:
            raise InputError("mvff witness", "--campaign", "no FILE, --out, --json or --oracles with --campaign "
                             "(the stored runs' own oracle profile and rule base judge)", "both")
        return _label_campaign(args)
    if not args.files:
        raise InputError("mvff witness", "FILE", "one or more scenario files, or --campaign DIR", "none")
    if args.sample is not None or args.all_runs:
        raise InputError("mvff witness", "--sample", "--sample and --all-runs only with --campaign", "FILE mode")
    return _search_files(args)


def _search_files(args) -> int:
    import dataclasses

    from harness.atomic_files import check_output_dir, write_text_atomic
    from harness.oracles import oracle_profile_option
    from harness.witness import search_witnesses
    from mvff.scenario_io import scenario_to_toml

    oracles = oracle_profile_option(args.oracles)
    scenarios = load_inputs(args.files)
    if args.out is not None:
        check_output_dir(args.out)
    ctx = dataclasses.replace(context_factory(args)(), oracles=oracles)
    results = search_witnesses(scenarios, ctx, workers=_workers(args))
    for name, r in zip(args.files, results):
        where = None
        if args.out is not None:
            where = args.out / f"{r.scenario_id}.toml"
            write_text_atomic(where, scenario_to_toml(r.scenario))
        if args.json:
            print(json.dumps({"file": name, **r.to_dict(), "replay": None if where is None else str(where)},
                             separators=(",", ":")))
            continue
        if r.found:
            print(f"AVOIDABLE   {r.scenario_id}: witness {r.spec} ({r.n_candidates} candidate(s) tried)")
        else:
            print(f"UNAVOIDABLE {r.scenario_id}: none of {r.n_candidates} candidate(s) passes; closest {r.spec} "
                  f"fails {', '.join(r.failed)}")
        worst = {k: v for k, v in r.margins.items() if v == v}
        print("  margins: " + ", ".join(f"{k} {v:+.2f}" for k, v in sorted(worst.items())))
        if where is not None:
            print(f"  replay: mvff run {where}")
    if args.out is not None:
        print(f"wrote {len(results)} witness scenario file(s) under {args.out}", file=sys.stderr)
    return 0 if all(r.found for r in results) else 1


def _workers(args) -> int:
    from harness.campaign.runner import default_workers
    from mvff.errors import InputError

    if args.workers is None:
        return default_workers()
    if args.workers < 1:
        raise InputError("mvff witness", "--workers", "a positive integer", args.workers)
    return args.workers


def _label_campaign(args) -> int:
    from harness.witness.label import WitnessMode, summary_lines
    from harness.witness.store import label_stored, replay_path

    mode = WitnessMode.ALL if args.all_runs else WitnessMode.FAILURES
    labels, skipped = label_stored(args.campaign, mode, args.sample, workers=_workers(args))
    for line in summary_lines(labels, lambda lab: args.campaign / replay_path(lab.campaign, lab.witness.scenario_id)):
        print(line)
    print(f"labelled {len(labels)} run(s) under {args.campaign}"
          + (f"; skipped {skipped} run(s) labelled already" if skipped else ""), file=sys.stderr)
    return 0
