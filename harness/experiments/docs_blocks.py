"""The generators of the measured blocks in docs/, and `make docs`, which runs them all.

Run: `python -m harness.experiments.docs_blocks [--only NAME]... [--workers N] [--list]`

Each generator is an experiment module with START and END markers and a `main(argv)` taking
`--write FILE` (harness.experiments.readme_block). A page's block names its generator in its
start marker, and tests/harness/experiments/test_docs_blocks.py checks that every block does so
and that the generator exists. Cost (the whole was not timed): the compliance matrix is one ci
campaign of four navigators (its CPU seconds are in its block); the realism matrices run several
ci campaigns per navigator; the rule-base tables a 10,000-encounter campaign per rule base, by
far the most; the night-storage block measures nights it is given, so `make docs` skips it and
says so. `--only` picks some.
"""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from harness.experiments.readme_block import marker_command

__all__ = ["GENERATORS", "generator", "main", "target_of"]

# block name (the marker's) -> the module that generates it, cheapest first
GENERATORS = {
    "compliance-matrix": "harness.experiments.compliance_matrix",
    "recording-cost": "benchmarks.recording_cost",
    "recording-budget": "benchmarks.recording_budget",
    "colregs-realism": "harness.experiments.colregs_realism",
    "realism-matrix": "harness.experiments.realism_matrix",
    "rule-base-tables": "harness.experiments.rule_base_tables",
    # Measures stored nights given as arguments (NEEDS): skipped by `make docs`, which says so.
    "night-storage": "harness.experiments.night_storage",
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
        code = module.main(["--workers", str(args.workers), "--write", target_of(module)])
        if code != 0:
            return code
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
