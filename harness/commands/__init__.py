"""Subcommands of `mvff`: each module has `register(subparsers)` setting `handler`."""

from harness.commands import (ais, baseline, caga, campaign, examples, gc, import_situation, judge, navigators, nightly,
                               paper, query, record, replay, report, run, schema, search, witness)

COMMANDS = (run, paper, import_situation, query, schema, campaign, nightly, report, baseline, navigators, examples,
            record, replay, gc, witness, judge, ais, caga, search)

__all__ = ["COMMANDS"]
