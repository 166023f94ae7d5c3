"""One timed task in a fresh process, for `benchmarks.simulation_then_now`:

    python benchmarks/simulation_child.py sim NAVIGATOR COUNT
    python benchmarks/simulation_child.py witness SCENARIOS.jsonl

`sim`: the first COUNT encounters of the ci generator (seed 11) steered by NAVIGATOR, simulated
with their counterfactuals as one campaign unit is (`harness.pipeline.simulate_runs`).
`witness`: the witness search (`harness.witness.search.search_witnesses`, workers 1) of the
scenarios in the file, one JSON object per line.

Prints one JSON line: the CPU seconds of the timed call (time.process_time, after an untimed
small call that loads numba's kernels), the peak RSS, a digest of the results (every array of
the trajectories; every witness result) and the checkout whose harness was imported. It imports
only APIs that every compared commit has, so it times whichever checkout PYTHONPATH names.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import resource
import sys
import time
from pathlib import Path

import numpy as np


def _trajectory_digest(h, traj) -> None:
    # Every array whole, not `harness.storage.digest.trajectory_digests`: that one covers a run's
    # active steps, and the changes this compares rewrite every sample, the held ones after a
    # run's end and the padding slots included.
    for f in dataclasses.fields(traj):
        value = getattr(traj, f.name)
        if isinstance(value, dict):
            for key in sorted(value):
                h.update(key.encode())
                h.update(np.ascontiguousarray(value[key]).tobytes())
        elif isinstance(value, np.ndarray):
            h.update(f.name.encode())
            h.update(str(value.dtype).encode())
            h.update(np.ascontiguousarray(value).tobytes())


def _sim(navigator: str, count: int) -> tuple[float, str]:
    from harness.campaign.generate import generate_encounters, generate_scenarios
    from harness.pipeline import HarnessContext, simulate_runs

    ctx = HarnessContext.default()
    scenarios = generate_scenarios(generate_encounters(count, 11), navigator)
    simulate_runs(scenarios[:10], ctx.sim)
    t0 = time.process_time()
    runs, counterfactuals, _ = simulate_runs(scenarios, ctx.sim)
    cpu = time.process_time() - t0
    h = hashlib.sha256()
    _trajectory_digest(h, runs)
    _trajectory_digest(h, counterfactuals)
    return cpu, h.hexdigest()[:16]


def _witness(path: str) -> tuple[float, str]:
    from harness.pipeline import HarnessContext
    from harness.witness.search import search_witnesses
    from mvff.scenario_io import scenario_from_dict

    scenarios = [scenario_from_dict(json.loads(line)) for line in Path(path).read_text().splitlines() if line]
    ctx = HarnessContext.default()
    search_witnesses(scenarios[:1], ctx, stages=1)
    t0 = time.process_time()
    results = search_witnesses(scenarios, ctx, workers=1)
    cpu = time.process_time() - t0
    text = json.dumps([r.to_dict() for r in results], sort_keys=True)
    return cpu, hashlib.sha256(text.encode()).hexdigest()[:16]


def _peak_rss_mb() -> float:
    """This process's peak RSS since it started: VmHWM, which exec resets. (ru_maxrss keeps the
    peak of the process it was forked from, here the benchmark's own ~1 GB.)"""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def main(argv: list[str]) -> None:
    import harness

    cpu, digest = _sim(argv[1], int(argv[2])) if argv[0] == "sim" else _witness(argv[1])
    print(json.dumps({"cpu_s": cpu, "peak_rss_mb": _peak_rss_mb(),
                      "digest": digest, "tree": str(Path(harness.__file__).resolve().parents[1])}))


if __name__ == "__main__":
    main(sys.argv[1:])
