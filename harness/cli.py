"""The `mvff` command line.

Exit codes: 0 success, 1 checks failed, 2 bad input or usage (including output that cannot be
written: a destination of the wrong kind, a read-only directory, a full disk), 3 internal error
(an unexpected exception: a bug in mvff, reported with its traceback), 130 interrupted.
"""

from __future__ import annotations

import argparse
import sys
import traceback
from collections.abc import Sequence

from harness.commands import COMMANDS
from harness.commands.common import add_max_errors_option
from mvff.errors import MAX_LISTED_ERRORS, InputError, error_listing

EXIT_OK, EXIT_CHECKS_FAILED, EXIT_BAD_INPUT, EXIT_INTERNAL_ERROR = 0, 1, 2, 3


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="mvff",
        description="Run the MVFF navigator of Lee, Kwon & Joh (2004) and test collision-avoidance "
                    "navigators against the COLREGs on generated and stored scenarios.",
    )
    add_max_errors_option(parser, MAX_LISTED_ERRORS)
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    for command in COMMANDS:
        command.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args))
    except InputError as exc:
        print(f"mvff: error: {error_listing(exc, getattr(args, 'max_errors', MAX_LISTED_ERRORS))}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print("mvff: interrupted; completed parts are kept and a rerun resumes", file=sys.stderr)
        return 130
    except Exception:  # anything else is a bug of mvff, never "checks failed"
        traceback.print_exc(file=sys.stderr)
        print(f"mvff: internal error (exit {EXIT_INTERNAL_ERROR}): this is a bug in mvff, not in "
              "the input; please report it with the traceback above", file=sys.stderr)
        return EXIT_INTERNAL_ERROR


def program(argv: Sequence[str] | None = None) -> int:
    """The `mvff` program (pyproject's console script): `main` in a process of its own, with its
    garbage collector tuned as the workers' are (`harness.campaign.pool.tune_gc`, after the
    imports above). A campaign's or night's own process unpickles and keeps every run's summary
    (10,000 runs: about 100,000 verdict objects), and each full collection walks all of them:
    in `mvff campaign --profile ci --count 10000 --seed 11 --workers 2` this process's
    collections took 0.85 CPU s (8 full ones) untuned and 0.22 s tuned (1 full one), a /tmp
    script timing `gc.callbacks`. `main` itself, which tests and library callers run in their
    own processes, leaves the collector as it is."""
    from harness.campaign.pool import tune_gc

    tune_gc()
    return main(argv)


if __name__ == "__main__":
    sys.exit(program())
