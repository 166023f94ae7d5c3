"""The generators of the measured blocks in docs/, and `make docs`, which runs them all.

Run: `python -m harness.experiments.docs_blocks [--only NAME]... [--quick] [--workers N] [--list]`

Each generator is a module (in harness/experiments/ or benchmarks/) with START and END markers
and a `main(argv)` taking `--write FILE` (harness.experiments.readme_block); it measures its
table and writes it between the markers under a stamp line (harness.stamps: command, commit,
date, machine). A page's block names its generator in its start marker, and
tests/harness/experiments/test_docs_blocks.py checks that every block does so, that the
generator exists and that the block is stamped; it also fails on a measured-looking table
outside any block. `STORED` names the blocks written from stored measurements and `REPORTS`
the pages a report command writes whole; the test covers their stamps too.

`--quick` (`make docs-quick`) passes each generator of `QUICK` its smaller size, which its stamp
then names; each generator's CPU seconds are printed on stderr as it ends. `--only` picks some.
Cost: the Makefile's comment on `docs` gives the measured CPU seconds; at full size the
10,000-encounter campaigns (oracle validity, performance targets, benchmark table, rule-base
tables) are nearly all of it. The night-storage block measures nights it is given (`NEEDS`),
so `make docs` skips it and says so.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from harness.experiments.readme_block import cpu_s, marker_command

__all__ = ["GENERATORS", "QUICK", "REPORTS", "STORED", "generator", "main", "target_of"]

# block name (the marker's) -> the module that generates it, cheapest first
GENERATORS = {
    "compliance-matrix": "harness.experiments.compliance_matrix",
    "sbmpc-forms": "benchmarks.docs_sbmpc",
    "recording-cost": "benchmarks.recording_cost",
    # Checks out the commit issue 23 measured in a temporary git worktree (needs the history).
    "recording-then-now": "benchmarks.recording_then_now",
    "recording-budget": "benchmarks.recording_budget",
    "colregs-realism": "harness.experiments.colregs_realism",
    "realism-matrix": "harness.experiments.realism_matrix",
    "campaign-stages": "benchmarks.docs_stages",
    "storage-cost": "benchmarks.docs_storage",
    "oracle-validity": "harness.experiments.oracle_validity_table",
    "performance-targets": "benchmarks.docs_targets",
    "benchmarks": "benchmarks.docs_page",
    "rule-base-tables": "harness.experiments.rule_base_tables",
    "rule-base-summary": "harness.experiments.rule_base_summary",
    # Measures stored nights given as arguments (NEEDS): skipped by `make docs`, which says so.
    "night-storage": "harness.experiments.night_storage",
    # Measures a stored night's report page (NEEDS): skipped by `make docs`, which says so.
    "report-size": "benchmarks.report_size",
    "report-cost": "benchmarks.report_cost",
    # Runs the 10,000-encounter campaigns and the four nights (about 13 min on 2 idle cores) and
    # writes the night-storage and report-size blocks too, from the nights it ran.
    "nightly-time": "benchmarks.nightly_time",
    # Checks out an earlier commit in a temporary git worktree (needs the history) and runs the
    # two 10,000-encounter campaigns in both trees, in turn (about 8 min on 2 idle cores).
    "campaign-then-now": "benchmarks.campaign_then_now",
    # The same, for one campaign unit's simulation and the witness search, in CPU seconds of a
    # fresh process each (about 4 min).
    "simulation-then-now": "benchmarks.simulation_then_now",
}
# `make docs-quick` (--quick): the arguments that give a generator its smaller size, which its
# stamp then names. A generator not listed runs at its own size in both.
QUICK = {
    "sbmpc-forms": ("--quick",),
    "campaign-stages": ("--count", "200"),
    "oracle-validity": ("--count", "300"),
    "performance-targets": ("--quick",),
    "benchmarks": ("--quick",),
    "rule-base-tables": ("--count", "300"),
    "rule-base-summary": ("--count", "300"),
    "recording-cost": ("--count", "10", "--rounds", "1"),
    "recording-then-now": ("--count", "60", "--rounds", "1"),
    "recording-budget": ("--count", "1000", "--sample", "5"),
    "nightly-time": ("--quick",),
    "campaign-then-now": ("--count", "1000"),
    "simulation-then-now": ("--rounds", "1", "--count", "100", "--witness-from", "200", "--witness-count", "20"),
}

# Blocks written from stored measurements (a long measurement stores its results, then the module
# writes the block from them): their start marker names the module, their stamp the command that
# wrote them; `make docs` cannot rerun them from nothing, so it does not list them.
STORED = {
    "witness-rates-ci": "harness.experiments.witness_rates",
    "witness-rates-nightly": "harness.experiments.witness_rates",
}
# Pages a report command writes whole, from stored output: page -> the module whose stamp line
# (harness.stamps) the page carries.
REPORTS = {
    "docs/search.md": "harness.search.docs",
    "docs/rule_base_learning.md": "harness.experiments.learn_rule_base",
    "docs/rule_base_streamlining.md": "harness.experiments.streamline_rule_base",
}


def generator(name: str):
    return importlib.import_module(GENERATORS[name])


def target_of(module) -> str:
    """The page a generator writes: the --write FILE of its start marker."""
    return marker_command(module.START).rpartition("--write ")[2].strip()


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", action="append", choices=sorted(GENERATORS), metavar="NAME",
                        help=f"run only this generator (repeatable): {', '.join(GENERATORS)}")
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--quick", action="store_true",
                        help="the smaller sizes of QUICK (each stamp names its size), for a run of minutes")
    parser.add_argument("--list", action="store_true", help="list the generators and their pages, run nothing")
    args = parser.parse_args(argv)
    names = args.only or list(GENERATORS)
    for name in names:
        module = generator(name)
        needs = getattr(module, "NEEDS", None)
        if args.list:
            print(f"{name}: python -m {GENERATORS[name]} {needs + ' ' if needs else ''}--write {target_of(module)}")
            continue
        if needs:
            print(f"docs: {name} skipped: it measures {needs}, given to "
                  f"`python -m {GENERATORS[name]} {needs} --write {target_of(module)}`", file=sys.stderr)
            continue
        print(f"docs: {name} -> {target_of(module)}", file=sys.stderr)
        size = list(QUICK.get(name, ())) if args.quick else []
        start = cpu_s()
        code = module.main([*size, "--workers", str(args.workers), "--write", target_of(module)])
        print(f"docs: {name} took {cpu_s() - start:,.1f} CPU s (exit {code})", file=sys.stderr)
        if code != 0:
            return code
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
