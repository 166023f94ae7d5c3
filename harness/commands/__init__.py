"""Subcommands of `mvff`: each module has `register(subparsers)` setting `handler`."""

from harness.commands import import_situation, paper, query, run, schema

COMMANDS = (run, paper, import_situation, query, schema)

__all__ = ["COMMANDS"]
