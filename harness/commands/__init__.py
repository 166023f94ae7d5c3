"""Subcommands of `mvff`: each module has `register(subparsers)` setting `handler`."""

from harness.commands import baseline, campaign, import_situation, nightly, paper, query, report, run, schema

COMMANDS = (run, paper, import_situation, query, schema, campaign, nightly, report, baseline)

__all__ = ["COMMANDS"]
