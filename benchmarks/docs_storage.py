"""The storage cost block of docs/storage.md: one campaign without storage, with Parquet and with
the default MCAP selection, side by side (`python -m benchmarks.storage_cost`).

Run: `python -m benchmarks.docs_storage [--count 1000] [--write docs/storage.md]`

The campaign runs in this process (one worker, whatever `--workers` says), so its CPU seconds
are this process's.
"""

from __future__ import annotations

import sys

from benchmarks import storage_cost
from harness.experiments.readme_block import captured, run_cli

__all__ = ["END", "START", "build", "main"]

START = "<!-- storage-cost:start (python -m benchmarks.docs_storage --write docs/storage.md) -->"
END = "<!-- storage-cost:end -->"
FULL_COUNT = 1_000


def build(count: int, workers: int) -> str:
    del workers  # one in-process worker: the CPU seconds are this process's
    first, *rest = captured(storage_cost.main, ["--count", str(count)])
    return "\n".join([START, "", first, "", *rest, "", END])


def main(argv: list[str] | None = None) -> int:
    try:
        return run_cli(argv, description=__doc__.splitlines()[0], build=build, start=START, end=END,
                       default_count=FULL_COUNT, count_help=f"encounters (default {FULL_COUNT:,})")
    except RuntimeError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    raise SystemExit(main())
