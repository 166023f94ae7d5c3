"""Generated blocks in a markdown file: the lines between a start and an end marker, replaced in
place by an experiment's `--write FILE` (the measured tables of docs/).

Each block opens with a stamp line: the command that wrote it, the commit, the date and the
machine (`stamp`), so a table says where it comes from. harness.experiments.docs_blocks lists
the generators; `make docs` runs them all."""

from __future__ import annotations

import argparse
import contextlib
import io
import re
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from harness.atomic_files import write_text_atomic
from harness.stamps import STAMP_PATTERN, cpu_s, stamp
from mvff.errors import InputError

__all__ = ["STAMP_PATTERN", "captured", "cpu_s", "marker_command", "print_or_write", "replace_block", "run_cli",
           "run_quick_cli", "stamp", "write_block"]


def marker_command(start: str) -> str:
    """The command a start marker names: `<!-- name:start (COMMAND) -->`."""
    match = re.search(r"\((python -m [^)]+)\)", start)
    if match is None:
        raise ValueError(f"a start marker names its command in parentheses, got {start!r}")
    return match.group(1)


def captured(main: Callable[[list[str]], int], argv: list[str]) -> list[str]:
    """The lines a measuring command's `main(argv)` prints, for a block that quotes them; a
    command that exits non-zero (its comparison failed) is an error, not a block."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(argv)
    if code != 0:
        raise RuntimeError(f"{main.__module__} {' '.join(argv)} exited {code}: {out.getvalue().strip()}")
    return out.getvalue().strip().splitlines()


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


def print_or_write(block: str, write: Path | None, start: str, end: str) -> int:
    """A generator's ending: the stamped `block` printed, or put in place of FILE's marked block
    (exit 2, naming the file, when FILE lacks the markers)."""
    if write is None:
        print(block)
        return 0
    try:
        write_block(write, block, start, end)
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0


def run_cli(argv: Sequence[str] | None, *, description: str, build: Callable[[int, int], str], start: str,
            end: str, default_count: int, count_help: str) -> int:
    """The command line of an experiment that measures a README block: `--count N --workers N
    [--write FILE]`; prints the block, or replaces it in FILE (exit 2 if FILE has no markers)."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--count", type=int, default=default_count, help=count_help)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--write", type=Path, metavar="FILE", help="replace the marked block in FILE")
    args = parser.parse_args(argv)
    command = marker_command(start).replace(" --write ", f" --count {args.count} --workers {args.workers} --write ", 1)
    return _emit(build(args.count, args.workers), command, args.write, start, end)


def run_quick_cli(argv: Sequence[str] | None, *, description: str, build: Callable[[bool, int], str], start: str,
                  end: str, quick_help: str) -> int:
    """The command line of a benchmark block whose sizes are a full and a `--quick` set (not one
    count): `[--quick] --workers N [--write FILE]`; the stamp names `--quick` when it was given."""
    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--quick", action="store_true", help=quick_help)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--write", type=Path, metavar="FILE", help="replace the marked block in FILE")
    args = parser.parse_args(argv)
    size = " --quick" if args.quick else ""
    command = marker_command(start).replace(" --write ", f"{size} --workers {args.workers} --write ", 1)
    return _emit(build(args.quick, args.workers), command, args.write, start, end)


def _emit(built: str, command: str, write: Path | None, start: str, end: str) -> int:
    """The block `built` (its first line the start marker) with the stamp under that line: printed,
    or written into `write`."""
    first, _, rest = built.partition("\n")
    return print_or_write(f"{first}\n\n{stamp(command)}\n{rest}", write, start, end)
