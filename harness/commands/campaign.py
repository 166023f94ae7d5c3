"""`mvff campaign`: generated encounters for every navigator, judged into a compliance matrix."""

from __future__ import annotations

import sys
from pathlib import Path

from harness.commands.common import (NAVIGATOR_HELP, navigator_spec, add_oracles_option, add_plugin_options,
                                     add_rule_base_option, context_factory, plugin_policy)
from harness.storage.store import SKIP_REASON, McapSelection, StepsSelection, unrecorded_collisions_line


def register(sub) -> None:
    from harness.campaign.runner import DEFAULT_BATCH_SIZE, PROFILE_COUNTS, Profile

    counts = ", ".join(f"{p.value} {PROFILE_COUNTS[p]}" for p in Profile)
    p = sub.add_parser(
        "campaign", help="run generated COLREG encounters for the navigators and print the compliance matrix",
        description="Generate encounters deterministically from --seed (encounter k is the same for any "
                    "count, worker count or backend), run them for each navigator, print one compliance "
                    "table per navigator and exit 1 if any oracle fails. With --out, runs are stored "
                    "under DIR/dataset (campaign <profile>-s<seed>-n<count>) and a rerun resumes.")
    p.add_argument("--profile", default=Profile.CI.value, metavar="|".join(x.value for x in Profile),
                   help=f"default encounter count ({counts}); default ci")
    p.add_argument("--seed", type=int, default=0, help="campaign seed (default 0)")
    p.add_argument("--count", type=int, metavar="N", help="number of encounters (overrides the profile)")
    p.add_argument("--navigator", action="append", type=navigator_spec, metavar="SPEC",
                   help=f"navigator to run ({NAVIGATOR_HELP}); repeat for several; default mvff, track-keeping and vff")
    add_rule_base_option(p)
    p.add_argument("--out", type=Path, metavar="DIR", help="store runs (Parquet) and MCAP recordings under DIR")
    p.add_argument("--workers", type=int, metavar="N",
                   help="local worker processes (default: the available CPUs, at most 8; 1 = in-process; "
                        "ignored with --scheduler)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run the units on this Dask scheduler")
    p.add_argument("--batch-size", type=int, default=DEFAULT_BATCH_SIZE, metavar="N",
                   help=f"encounters per work unit (default {DEFAULT_BATCH_SIZE})")
    add_mcap_option(p, McapSelection.COLLISIONS_AND_WORST,
                    "which runs get an MCAP recording with --out (default collisions+worst: every collision "
                    "and the 10 most severe runs of the campaign per navigator; most-severe: those 10 alone, "
                    "collisions first; any other stored run can be recorded later with mvff record)")
    p.add_argument("--steps", default=StepsSelection.MOST_SEVERE.value,
                   metavar="|".join(m.value for m in StepsSelection),
                   help="whose steps tables are stored with --out (default most-severe: the 10 most severe runs of "
                        "each work unit, collisions first; failures adds every run that failed a safety check; "
                        "every run keeps its trajectory digest, and mvff record re-simulates a run whose steps "
                        "were not kept)")
    add_oracles_option(p)
    add_plugin_options(p)
    p.add_argument("--generation", type=Path, metavar="FILE",
                   help="a generation profile (TOML): encounter types, parameter ranges and realism factors "
                        "(current, wind drift, sensors, ship size); see harness/campaign/generation_profile.py")
    p.add_argument("--types", metavar="TYPE,...",
                   help="only these encounter kinds, comma-separated (e.g. head-on,crossing-give-way); "
                        "with --generation, a subset of its types")
    add_witness_options(p)
    p.set_defaults(handler=main)


def add_mcap_option(p, default: McapSelection, help: str) -> None:
    """`--mcap SELECTION` (harness.storage.store.McapSelection): campaigns and nights differ in
    their default."""
    p.add_argument("--mcap", default=default.value, metavar="|".join(m.value for m in McapSelection), help=help)


def add_witness_options(p) -> None:
    """`--witness failures|all|none` and `--witness-sample K` (harness.witness.label)."""
    from harness.witness.label import DEFAULT_SAMPLE, WitnessMode

    p.add_argument("--witness", choices=WitnessMode.CHOICES, default=WitnessMode.FAILURES,
                   help="label failed runs (or all, or none) avoidable / unavoidable by a witness manoeuvre "
                        "(default failures; stored beside the runs with --out)")
    p.add_argument("--witness-sample", type=int, default=DEFAULT_SAMPLE, metavar="K",
                   help=f"label at most K runs per navigator (default {DEFAULT_SAMPLE}; 0 = all)")


def main(args) -> int:
    from harness.atomic_files import check_output_dir
    from harness.campaign import CampaignConfig, run_campaign
    from harness.campaign.pool import campaign_pool
    from harness.campaign.runner import DEFAULT_NAVIGATORS
    from harness.oracles import oracle_profile_option
    from harness.witness.label import WitnessMode

    from harness.campaign.generation_profile import GenerationProfile, load_generation_profile, narrow_kinds

    if args.out is not None:
        check_output_dir(args.out)  # before simulating, not after
    from mvff.errors import InputError, read_all

    if args.witness_sample < 0:    # before the campaign, not after it
        raise InputError("mvff campaign", "--witness-sample", "an integer >= 0 (0 = all)", args.witness_sample)

    source = str(args.generation) if args.generation is not None else "--generation"
    # Both option files are read before any error is shown, so one pass reports both.
    generation, oracles = read_all(
        lambda: _allowed(load_generation_profile(args.generation), source, args)
        if args.generation is not None else GenerationProfile(),
        lambda: oracle_profile_option(args.oracles))
    config = CampaignConfig(oracles=oracles,
        kinds=narrow_kinds(generation.kinds(), args.types), generation=generation.generation_config(source),
        realism=None if generation.realism.is_empty() else generation.realism,
        profile=args.profile, seed=args.seed, count=args.count,
        navigators=tuple(args.navigator) if args.navigator else DEFAULT_NAVIGATORS,
        batch_size=args.batch_size, workers=args.workers, scheduler=args.scheduler, out=args.out,
        mcap=args.mcap, steps=args.steps)
    # One set of worker processes for the units and the witness search, warming up while this
    # process generates the encounters (harness.campaign.pool).
    with campaign_pool(config, context_factory(args), witness=args.witness != WitnessMode.NONE) as pool:
        result = run_campaign(config, context_factory(args), progress=sys.stderr.isatty(), pool=pool)
        _report(args, config, result)
        _witness(args, config, result, context_factory(args), pool)
    return 0 if result.passed else 1


def _report(args, config, result) -> None:
    """The compliance matrix on stdout; the counts, the most severe run and what was stored on
    stderr."""
    matrix = result.matrix()
    print(matrix.render())
    n = len(result.summaries)
    failed = sum(not s.passed for s in result.summaries)
    # The encounters are own ship's: targets that navigate are stored and reported, not counted here.
    print(f"campaign {result.name}: {n} own-ship run(s) in {result.units_total} unit(s) "
          f"({result.units_from_store} read back from --out), {failed} failed, "
          f"{matrix.total_collisions} collision(s)", file=sys.stderr)
    from harness.severity import most_severe

    worst = most_severe((s, s.severity) for s in result.summaries if s.severity is not None)
    if worst is not None and worst[0].severity.oracle is not None:
        print(f"most severe run: {worst[0].run_id} ({worst[1].describe()})", file=sys.stderr)
    if args.out is not None:
        print(f"stored {result.runs_written} new run(s) (navigating targets' runs included) and "
              f"{result.mcap_files} MCAP recording(s) under {args.out}"
              + (f"; {result.units_from_store} unit(s) were complete already (runs and recordings), "
                 "nothing rewritten" if result.units_from_store else ""), file=sys.stderr)
        if result.runs_skipped:
            print(f"skipped {result.runs_skipped} run(s) already stored under {args.out}: {SKIP_REASON}",
                  file=sys.stderr)
        unrecorded = unrecorded_collisions_line(config, matrix.total_collisions, args.out)
        if unrecorded:
            print(unrecorded, file=sys.stderr)


def _witness(args, config, result, ctx_factory, pool=None) -> None:
    """Label the campaign's failed runs (all runs with --witness all), print the labels and store
    them with --out (harness.witness), in the campaign's `pool` when it has one."""
    from harness.witness.label import WitnessMode, campaign_runs_to_label, summary_lines

    if args.witness == WitnessMode.NONE:
        return
    sample = None if args.witness_sample == 0 else args.witness_sample
    if args.out is not None:
        from harness.witness.store import label_stored, replay_path

        labels, skipped = label_stored(args.out, args.witness, sample, campaign=result.name,
                                       workers=config.n_workers, pool=pool)
        replay = lambda lab: args.out / replay_path(lab.campaign, lab.witness.scenario_id)  # noqa: E731
    else:
        from harness.witness.label import label_failures, sample_failures

        runs = sample_failures(campaign_runs_to_label(config, result, args.witness), sample)
        import dataclasses

        ctx = dataclasses.replace(ctx_factory(), oracles=config.oracles)
        labels = label_failures(runs, ctx, not_applicable=config.not_applicable, workers=config.n_workers,
                                pool=pool)
        skipped, replay = 0, None
    for line in summary_lines(labels, replay):
        print(line, file=sys.stderr)
    if skipped:
        print(f"witness: skipped {skipped} run(s) labelled already under {args.out}", file=sys.stderr)


def _allowed(profile, source: str, args):
    """The profile, if the navigator it gives targets that navigate is registered or allowed
    (a profile file, like a scenario file, does not choose code to run: harness.inputs)."""
    from mvff.errors import InputError
    from mvff.navigators.registry import is_registered

    reactive = profile.realism.reactive
    spec = None if reactive is None or reactive.navigator is None else reactive.navigator.kind
    policy = plugin_policy(args)
    for own in args.navigator or ():
        policy = policy.allowing(own)
    if spec is not None and not is_registered(spec) and not policy.allows(spec):
        raise InputError(source, "realism.reactive.navigator.kind",
                         "a registered navigator (`mvff navigators` lists them): a profile file does not choose "
                         "code to run; to run this one, allow it with --allow-plugin SPEC (or --trust-files)", spec)
    return profile
