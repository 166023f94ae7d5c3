"""An earlier commit of this checkout, checked out beside it for a side-by-side benchmark.

`then_tree(commit)` adds a temporary git worktree at the commit (detached) and removes it after;
a command run with `PYTHONPATH=<tree>` and `cwd=<tree>` imports that tree's mvff and harness on
this environment's Python and packages. A commit missing from the history (a shallow clone) is
exit 2, saying so.
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

__all__ = ["ROOT", "git", "print_or_write_block", "resolve", "then_tree"]

ROOT = Path(__file__).resolve().parents[1]


def git(*args: str) -> str:
    return subprocess.run(["git", "-C", str(ROOT), *args], check=True, capture_output=True, text=True).stdout.strip()


def resolve(commit: str, who: str) -> tuple[str, str]:
    """(commit, HEAD), full hashes; exit 2 when `commit` is not in the history."""
    try:
        return git("rev-parse", "--verify", f"{commit}^{{commit}}"), git("rev-parse", "HEAD")
    except (OSError, subprocess.CalledProcessError) as exc:
        print(f"{who}: commit {commit!r} is not in this checkout's git history ({exc}); a full clone is needed",
              file=sys.stderr)
        raise SystemExit(2) from None


@contextmanager
def then_tree(commit: str) -> Iterator[tuple[Path, Path]]:
    """(the worktree at `commit`, a scratch directory beside it), both removed afterwards."""
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        old = tmp / "then"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(old), commit], check=True,
                       capture_output=True)
        try:
            yield old, tmp
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)], capture_output=True)


def print_or_write_block(lines: list[str], command: str, write: Path | None, start: str, end: str) -> int:
    """A then/now table: printed, or written between the markers of `write` under a stamp of
    `command` (harness.experiments.readme_block)."""
    if write is None:
        print("\n".join(lines))
        return 0
    from harness.experiments.readme_block import print_or_write, stamp

    return print_or_write("\n".join([start, "", stamp(command), "", *lines, "", end]), write, start, end)
