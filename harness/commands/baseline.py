"""`mvff baseline update`: accept a night's results as the baseline, on purpose."""

from __future__ import annotations

from pathlib import Path

from mvff.errors import InputError


def register(sub) -> None:
    from harness.nightly import DEFAULT_BASELINE_PATH, DEFAULT_OUT_ROOT

    p = sub.add_parser("baseline", help="accept a night's results as the baseline the nightly compares with",
                       description="Manage the baseline file the nightly compares with.")
    actions = p.add_subparsers(dest="action", required=True, metavar="ACTION")
    u = actions.add_parser(
        "update", help="write the baseline from a night's stored runs",
        description="Summarise the runs stored in a night directory (pass/fail per scenario and oracle, "
                    "key metrics with their tolerances) into the baseline JSON file, replacing it. Prints "
                    "what changes against the previous baseline, which is what you are accepting.")
    u.add_argument("--from", dest="source", type=Path, metavar="NIGHT_DIR",
                   help=f"the night (or mvff run --out directory) to accept (default: the newest night under "
                        f"{DEFAULT_OUT_ROOT})")
    u.add_argument("--baseline", type=Path, default=DEFAULT_BASELINE_PATH, metavar="PATH",
                   help=f"baseline file to write (default {DEFAULT_BASELINE_PATH})")
    u.set_defaults(handler=update)


def _newest_night(root: Path) -> Path:
    from harness.nightly import list_nights

    nights = [h for h in list_nights(root) if h.manifest is not None]
    if not nights:
        raise InputError(str(root), "--from", "a night directory (none under the default root)", "no nights")
    return Path(nights[-1].path)


def update(args) -> int:
    from harness.nightly import (
        DEFAULT_OUT_ROOT, MANIFEST_NAME, MetricTolerances, baseline_entries, baseline_from_runs, compare_entries,
        load_baseline, load_manifest, load_stored_runs, write_baseline,
    )

    source = args.source if args.source is not None else _newest_night(DEFAULT_OUT_ROOT)
    manifest_path = source / MANIFEST_NAME
    groups = load_manifest(manifest_path).groups() if manifest_path.exists() else {}
    stored = load_stored_runs(source)
    if stored.n_runs == 0:
        raise InputError(str(source), "dataset", "at least one stored run", 0)
    old = load_baseline(args.baseline) if args.baseline.exists() else None
    tolerances = old.tolerances if old is not None else MetricTolerances()
    baseline = baseline_from_runs(stored, source=source.name, groups=groups, tolerances=tolerances)
    if old is not None:
        n = compare_entries(old, baseline_entries(stored, groups), baseline_path=str(args.baseline)).counts()
        print(f"accepting against the previous baseline: {n['new-failure']} new failure(s), {n['drift']} drift(s), "
              f"{n['fixed']} fixed, {n['new-scenario']} new, {n['missing-scenario']} dropped scenario(s)")
    write_baseline(args.baseline, baseline)
    passed = sum(e.passed for e in baseline.entries.values())
    print(f"wrote baseline {args.baseline}: {len(baseline.entries)} scenario(s) from {source} "
          f"({passed} passed, {len(baseline.entries) - passed} failed)")
    return 0
