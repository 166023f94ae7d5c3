"""One campaign in a fresh process: `python benchmarks/cpu_child.py N WORKERS OUT NAVIGATORS`.

Prints one JSON line: runs made, wall and CPU seconds (user + system of this process and of the
worker processes it waited for) of the `run_campaign` call alone, and the checkout whose harness
was imported. It imports nothing but the harness, so it times whichever checkout PYTHONPATH
names first (benchmarks.evaluation, `--ref-tree`).
"""

from __future__ import annotations

import json
import resource
import sys
import time
from pathlib import Path


def _cpu_s() -> float:
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def main(encounters: int, workers: int, out_dir: str, navigators: str) -> None:
    import harness
    from harness.campaign import CampaignConfig, run_campaign

    config = CampaignConfig(count=encounters, workers=workers, out=Path(out_dir),
                            navigators=tuple(n for n in navigators.split(",") if n))
    cpu0, wall0 = _cpu_s(), time.perf_counter()
    result = run_campaign(config)
    wall, cpu = time.perf_counter() - wall0, _cpu_s() - cpu0
    tree = Path(harness.__file__).resolve().parents[1]
    print(json.dumps({"runs": len(result.summaries), "wall_s": wall, "cpu_s": cpu, "tree": str(tree)}))


if __name__ == "__main__":
    main(int(sys.argv[1]), int(sys.argv[2]), sys.argv[3], sys.argv[4])
