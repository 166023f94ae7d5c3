"""Generated blocks in a markdown file: the lines between a start and an end marker, replaced in
place by an experiment's `--write FILE` (the README's measured tables)."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from harness.atomic_files import write_text_atomic
from mvff.errors import InputError

__all__ = ["replace_block", "run_cli", "write_block"]


def replace_block(text: str, block: str, start: str, end: str, source: str) -> str:
    """`text` with everything from its `start` line to its `end` line replaced by `block` (which
    carries both markers). Each marker must occur exactly once."""
    if text.count(start) != 1 or text.count(end) != 1:
        raise InputError(source, "<markers>", f"one line each of {start!r} and {end!r}",
                         f"{text.count(start)} and {text.count(end)}")
    head, rest = text.split(start)
    _, tail = rest.split(end)
    return head + block + tail


def write_block(path: Path, block: str, start: str, end: str) -> None:
    """Replace the marked block of the file at `path` (atomically: a reader never sees half)."""
    text = replace_block(path.read_text(encoding="utf-8"), block, start, end, str(path))
    write_text_atomic(path, text)
    print(f"updated {path}", file=sys.stderr)


def run_cli(argv: Sequence[str] | None, *, description: str, build: Callable[[int, int], str], start: str,
            end: str, default_count: int, count_help: str) -> int:
    """The command line of an experiment that measures a README block: `--count N --workers N
    [--write FILE]`; prints the block, or replaces it in FILE (exit 2 if FILE has no markers)."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--count", type=int, default=default_count, help=count_help)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--write", type=Path, metavar="FILE", help="replace the marked block in FILE")
    args = parser.parse_args(argv)
    block = build(args.count, args.workers)
    if args.write is None:
        print(block)
        return 0
    try:
        write_block(args.write, block, start, end)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0
