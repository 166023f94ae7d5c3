"""Generated blocks in a markdown file: the lines between a start and an end marker, replaced in
place by an experiment's `--write FILE` (the README's measured tables)."""

from __future__ import annotations

import sys
from pathlib import Path

from harness.atomic_files import write_text_atomic
from mvff.errors import InputError

__all__ = ["replace_block", "write_block"]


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
