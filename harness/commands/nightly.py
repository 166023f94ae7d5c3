"""`mvff nightly`: frozen suites and a generated campaign, stored, compared, reported."""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from harness.commands.common import NAVIGATOR_HELP, navigator_spec, add_oracles_option, add_rule_base_option, context_factory
from harness.storage.store import McapSelection

# Changes printed in the end summary; the report and comparison.json hold all of them.
MAX_PRINTED_CHANGES = 20


def register(sub) -> None:
    from harness.campaign import PROFILE_COUNTS, Profile
    from harness.nightly import DEFAULT_BASELINE_PATH, DEFAULT_OUT_ROOT, DEFAULT_SEED

    counts = ", ".join(f"{p.value} {PROFILE_COUNTS[p]}" for p in Profile)
    p = sub.add_parser(
        "nightly", help="run the frozen suites and a generated campaign, compare with the baseline, report",
        description="Run every suite folder of scenario files (campaign suite-<folder>) and a generated "
                    "campaign, store runs and recordings under OUT/<night id>/, compare with the baseline, "
                    "write report/index.html, junit.xml and night.json, and exit 1 on any new failure or "
                    "metric beyond its tolerance (with no baseline: on any failure), 2 on bad input.")
    p.add_argument("--out", type=Path, default=DEFAULT_OUT_ROOT, metavar="DIR",
                   help=f"root of the nights, one subdirectory per night (default {DEFAULT_OUT_ROOT})")
    p.add_argument("--baseline", type=Path, metavar="PATH",
                   help=f"baseline JSON (default {DEFAULT_BASELINE_PATH} if it exists; a path given here must exist)")
    p.add_argument("--profile", choices=[x.value for x in Profile], default=Profile.NIGHTLY.value,
                   help=f"generated campaign size ({counts}); default nightly")
    p.add_argument("--seed", type=int, default=DEFAULT_SEED,
                   help=f"generated campaign seed (default {DEFAULT_SEED}: the same encounters every night)")
    p.add_argument("--campaign-count", type=int, metavar="N",
                   help="generated encounters instead of the profile's count; 0 = suites only")
    p.add_argument("--scenarios", type=Path, metavar="DIR",
                   help="root of the suite folders (default: the suites installed with mvff, the "
                        "repository's scenarios/: paper and regressions)")
    p.add_argument("--navigator", type=navigator_spec, metavar="SPEC",
                   help="run every scenario with this navigator (default: the scenarios' own; mvff for generated): "
                        + NAVIGATOR_HELP)
    add_rule_base_option(p)
    p.add_argument("--workers", type=int, metavar="N", help="generated campaign worker processes (default: CPUs, at most 8)")
    p.add_argument("--progress", action=argparse.BooleanOptionalAction, default=None,
                   help="progress bars with ETA on stderr (default: when stderr is a terminal)")
    from harness.commands.campaign import add_mcap_option, add_witness_options

    add_mcap_option(p, McapSelection.MOST_SEVERE,
                    "which runs of the generated campaign get an MCAP recording (default most-severe: its 10 "
                    "most severe runs, collisions first, for a night of at most 20 MB; collisions+worst adds "
                    "every collision, as mvff campaign does; the night prints the mvff record command for "
                    "the collisions it left unrecorded)")
    add_oracles_option(p)

    add_witness_options(p)
    p.set_defaults(handler=main)


def _summary(outcome, report: Path) -> list[str]:
    m, c = outcome.manifest, outcome.comparison
    h = m.headline
    rate = "n/a" if h.pass_rate is None else f"{100 * h.pass_rate:.1f} %"
    worst = "n/a" if h.worst_margin is None else f"{h.worst_margin:.3g} ({h.worst_oracle}, {h.worst_run_id})"
    lines = [f"night {m.night_id}: {h.runs} run(s) in {len(m.campaigns)} campaign(s), {h.passed} passed ({rate}), "
             f"{h.collisions} collision(s), worst margin {worst}, {m.wall_time_s:.1f} s"]
    for rec in m.campaigns:
        ch = rec.headline
        lines.append(f"  {rec.campaign:<24} {ch.runs:>6} run(s) {ch.failed:>5} failed {ch.collisions:>4} collision(s)")
    if c.status.value == "no-baseline":
        lines.append(f"no baseline ({c.baseline_path} does not exist): judged by failures alone; "
                     "accept results with `mvff baseline update`")
    else:
        n = c.counts()
        lines.append(f"baseline {c.baseline_path}: {n['new-failure']} new failure(s), {n['drift']} drift(s), "
                     f"{n['fixed']} fixed, {n['new-scenario']} new, {n['missing-scenario']} missing scenario(s)")
        for change in c.failing[:MAX_PRINTED_CHANGES]:
            lines.append(f"  {change.kind.value}: {change.key} {change.describe()}")
        if len(c.failing) > MAX_PRINTED_CHANGES:
            lines.append(f"  ... {len(c.failing) - MAX_PRINTED_CHANGES} more in {outcome.night_dir / 'comparison.json'}")
    lines.append(f"report: {report}")
    lines.append(f"junit:  {outcome.junit}")
    lines.append(f"{'FAIL' if outcome.exit_code else 'PASS'} (exit {outcome.exit_code})")
    return lines


def command_line(args, scenarios: Path) -> str:
    """The night's effective command, every option spelled out (sys.argv is not the command when
    mvff is called as a function), so the provenance says exactly what ran."""
    parts = ["mvff", "nightly", "--out", str(args.out), "--profile", args.profile, "--seed", str(args.seed),
             "--scenarios", str(scenarios), "--mcap", args.mcap]
    for flag, value in (("--baseline", args.baseline), ("--campaign-count", args.campaign_count),
                        ("--navigator", args.navigator), ("--workers", args.workers),
                        ("--oracles", args.oracles), ("--rule-base", getattr(args, "rule_base", None))):
        if value is not None:
            parts += [flag, str(value)]
    return shlex.join(parts)


def main(args) -> int:
    from harness.atomic_files import check_output_dir
    from harness.nightly import NightlyConfig, run_night
    from harness.resources import scenarios_root

    check_output_dir(args.out)
    scenarios = args.scenarios if args.scenarios is not None else scenarios_root()
    config = NightlyConfig(
        out_root=args.out, scenarios_root=scenarios, baseline=args.baseline, profile=args.profile,
        seed=args.seed, campaign_count=args.campaign_count, navigator=args.navigator, workers=args.workers,
        progress=sys.stderr.isatty() if args.progress is None else args.progress,
        command_line=command_line(args, scenarios), oracles_file=args.oracles, mcap=args.mcap, witness=args.witness,
        witness_sample=None if args.witness_sample == 0 else args.witness_sample if args.witness_sample > 0
        else -1)
    from harness.report import build_report

    # The report is built from the stored runs while the night's tables are being compacted.
    outcome = run_night(config, context_factory(args),
                        report=lambda night: build_report(night.night_dir, stored=night.stored, oracles=config.oracles))
    print("\n".join(_summary(outcome, outcome.report_path)))
    return outcome.exit_code
