"""`mvff search`: an adaptive search for failures (harness.search), and `mvff borders`, the
encounters at the role borders (harness.search.borders)."""

from __future__ import annotations

import sys
from pathlib import Path

from harness.commands.common import (NAVIGATOR_HELP, add_oracles_option, add_rule_base_option, context_factory,
                                     navigator_spec)


def register(sub) -> None:
    from harness.search.runner import DEFAULT_POPULATION, SAMPLERS

    p = sub.add_parser(
        "search", help="search the encounter parameters adaptively for the navigator's worst failures",
        description="Search the generator's encounter parameters (kind, own speed and heading, number of "
                    "targets, each target's relative course, speed ratio, TCPA and DCPA, and a generation "
                    "profile's current and wind drift) with optuna's TPE sampler, one simulator batch per "
                    "generation, toward the most severe runs (or the smallest margin of one oracle). Seeded: "
                    "the same search, seed and budget give the same runs for any worker count. Exit 1 when "
                    "a run failed.")
    p.add_argument("--navigator", action="append", type=navigator_spec, required=True, metavar="SPEC",
                   help=f"navigator to search ({NAVIGATOR_HELP}); repeat for several (one study each)")
    p.add_argument("--budget", type=int, required=True, metavar="N", help="runs per navigator")
    p.add_argument("--objective", default="severity", metavar="severity|ORACLE",
                   help="what to drive down: severity (harness/severity.py, default) or an oracle's margin")
    p.add_argument("--types", metavar="TYPE,...", help="only these encounter kinds, comma-separated")
    p.add_argument("--seed", type=int, default=0, help="search seed (default 0)")
    p.add_argument("--population", type=int, default=DEFAULT_POPULATION, metavar="N",
                   help=f"candidates per generation, one batch (default {DEFAULT_POPULATION})")
    p.add_argument("--sampler", choices=SAMPLERS, default="tpe", help="tpe (default) or random (a control)")
    p.add_argument("--generation", type=Path, metavar="FILE",
                   help="a generation profile (TOML): parameter ranges and realism factors")
    p.add_argument("--workers", type=int, default=1, metavar="N", help="local worker processes (default 1)")
    p.add_argument("--scheduler", metavar="tcp://HOST:PORT", help="run the batches on this Dask scheduler")
    p.add_argument("--out", type=Path, metavar="DIR",
                   help="store the runs like a campaign (DIR/dataset), the trials (DIR/trials.parquet) and "
                        "the failure map (DIR/failure_map.svg)")
    p.add_argument("--promote", type=Path, metavar="DIR",
                   help="shrink each navigator's most severe failure per failed oracle kind to round numbers "
                        "and write it as a regression into DIR (e.g. scenarios/regressions)")
    add_oracles_option(p)
    add_rule_base_option(p)
    p.set_defaults(handler=main)

    b = sub.add_parser(
        "borders", help="run encounters on both sides of the COLREG role borders and tabulate the verdicts",
        description="Generate encounters just either side of each classification border (head-on against "
                    "crossing, crossing against overtaking at 112.5 deg, the 2 nm DCPA risk gate), run them for "
                    "each navigator and print the verdicts on both sides of each border.")
    b.add_argument("--navigator", action="append", type=navigator_spec, metavar="SPEC",
                   help=f"navigator ({NAVIGATOR_HELP}); repeat for several; default every built-in navigator")
    b.add_argument("--per-side", type=int, default=50, metavar="N", help="encounters per side of each border")
    b.add_argument("--seed", type=int, default=0, help="seed (default 0)")
    b.add_argument("--out", type=Path, metavar="DIR", help="store the runs and borders.json under DIR")
    add_oracles_option(b)
    add_rule_base_option(b)
    b.set_defaults(handler=borders_main)


def _config(args, **extra):
    from harness.campaign.generation_profile import GenerationProfile, load_generation_profile, narrow_kinds
    from harness.oracles import oracle_profile_option
    from harness.search.runner import SearchConfig
    from mvff.errors import read_all

    source = str(args.generation) if args.generation is not None else "--generation"
    generation, oracles = read_all(
        lambda: load_generation_profile(args.generation) if args.generation is not None else GenerationProfile(),
        lambda: oracle_profile_option(args.oracles))
    return SearchConfig(
        navigators=tuple(args.navigator), budget=args.budget, objective=args.objective,
        kinds=narrow_kinds(generation.kinds(), args.types), seed=args.seed, population=args.population,
        sampler=args.sampler, generation=generation.generation_config(source),
        realism=None if generation.realism.is_empty() else generation.realism, oracles=oracles,
        workers=args.workers, scheduler=args.scheduler, out=args.out, **extra)


def main(args) -> int:
    from harness.atomic_files import check_output_dir
    from harness.search.report import summary_lines

    if args.out is not None:
        check_output_dir(args.out)
    if args.promote is not None:
        check_output_dir(args.promote)
    config = _config(args)
    from harness.search.runner import run_search

    say = (lambda line: print(line, file=sys.stderr)) if sys.stderr.isatty() else None
    result = run_search(config, context_factory(args), progress=say)
    for line in summary_lines(result):
        print(line)
    if args.out is not None:
        from harness.search.failure_map import write_search_map

        path = write_search_map(result)
        print(f"stored {result.runs_written} new run(s) under {args.out} (campaign {config.name}), "
              f"trials in {args.out / 'trials.parquet'}, failure map {path}", file=sys.stderr)
        if result.runs_skipped:
            print(f"skipped {result.runs_skipped} run(s) already stored under {args.out} (same run id)",
                  file=sys.stderr)
    if args.promote is not None:
        from harness.search.shrink import promote_search_failures

        for line in promote_search_failures(result, args.promote, context_factory(args)()):
            print(line)
    return 0 if all(t.summary.passed for t in result.trials) else 1


def borders_main(args) -> int:
    from harness.atomic_files import check_output_dir
    from harness.oracles import oracle_profile_option
    from harness.search.borders import run_borders

    if args.out is not None:
        check_output_dir(args.out)
    from mvff.navigators.registry import builtin_names

    navs = tuple(args.navigator) if args.navigator else builtin_names()
    table = run_borders(navs, per_side=args.per_side, seed=args.seed, oracles=oracle_profile_option(args.oracles),
                        ctx_factory=context_factory(args), out=args.out)
    print(table.render())
    return 0
