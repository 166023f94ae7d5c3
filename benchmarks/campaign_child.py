"""One campaign run in a fresh process: `python -m benchmarks.campaign_child RUNNER N WORKERS OUT NAVS`.

Prints one JSON line: runs made, wall seconds of the runner call, peak RSS in bytes (the larger of
this process's and that of the largest child process it waited for, e.g. a worker).
"""

from __future__ import annotations

import json
import resource
import sys
import time
from pathlib import Path

from benchmarks.campaign import ADAPTER, resolve_runner

KIB = 1024


def main(spec: str, encounters: int, workers: int, out_dir: str, navigators: str) -> None:
    func, reason = resolve_runner(None if spec == ADAPTER else spec)
    if func is None:
        raise SystemExit(reason)
    start = time.perf_counter()
    runs = func(encounters=encounters, workers=workers, out_dir=Path(out_dir),
                navigators=tuple(n for n in navigators.split(",") if n))
    seconds = time.perf_counter() - start
    # ru_maxrss is in KiB on Linux (bytes on macOS, where this suite is not run).
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * KIB
    workers_peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * KIB
    print(json.dumps({"runs": int(runs), "seconds": seconds, "peak_rss_bytes": max(own, workers_peak)}))


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4], sys.argv[5])
