"""`python -m benchmarks.sbmpc_forms [--count N] [--rounds R]`: SB-MPC's three forms side by side
on one campaign.

The campaign `mvff campaign --profile ci --navigator sbmpc` (70 encounters by default, nothing
stored) runs in this process (workers = 1) with each form in turn, `rounds` times each:
- the numpy form (`SBMPC.compiled = False`), the reference;
- the compiled kernel costing every candidate (`SBMPC.least_only = False`);
- the compiled kernel seeking only the least cost (the navigator's default: branch and bound,
  `mvff.guidance.sbmpc_compiled.worst_hazard`).
It prints the CPU seconds of each (process time: the machine may be shared, and wall time would
measure the neighbours), their ratios, and whether the three forms gave the same summaries:
every run's verdict, COLREG score, minimum distance and oracle results (exit 1 if not).
"""

from __future__ import annotations

import argparse
import sys
import time

# (label, SBMPC.compiled, SBMPC.least_only), in the order run and printed.
FORMS = (("numpy form", False, False), ("compiled, every candidate", True, False),
         ("compiled, least cost only", True, True))


def _campaign(count: int | None, compiled: bool, least_only: bool):
    from harness.campaign import CampaignConfig, run_campaign
    from mvff.navigators.builtins import SBMPC

    before = SBMPC.compiled, SBMPC.least_only
    SBMPC.compiled, SBMPC.least_only = compiled, least_only
    try:
        start = time.process_time()
        result = run_campaign(CampaignConfig(count=count, navigators=("sbmpc",), workers=1))
        return time.process_time() - start, result
    finally:
        SBMPC.compiled, SBMPC.least_only = before


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.sbmpc_forms", description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=None, help="encounters (default: the ci profile's 70)")
    parser.add_argument("--rounds", type=int, default=2, help="campaigns per form, alternating (default 2)")
    args = parser.parse_args(argv)
    if args.rounds < 1 or (args.count is not None and args.count < 1):
        parser.error("--rounds and --count must be at least 1")
    _campaign(2, True, True)      # numba's cache load and the imports, outside the timings
    times: dict[str, list[float]] = {label: [] for label, _, _ in FORMS}
    summaries = {}
    for _ in range(args.rounds):
        for label, compiled, least_only in FORMS:
            seconds, result = _campaign(args.count, compiled, least_only)
            times[label].append(seconds)
            summaries[label] = [repr(s) for s in result.summaries]
    reference = summaries[FORMS[0][0]]
    same = all(s == reference for s in summaries.values())
    n = len(reference)
    best = {k: min(v) for k, v in times.items()}
    print(f"sbmpc campaign, {n} encounters, in-process, CPU s per campaign (all rounds): "
          + "; ".join(f"{label} {', '.join(f'{t:.1f}' for t in times[label])}" for label, _, _ in FORMS))
    numpy_s, every_s, least_s = (best[label] for label, _, _ in FORMS)
    print(f"best of {args.rounds}: numpy {numpy_s:.1f}, compiled every candidate {every_s:.1f}, compiled least "
          f"cost only {least_s:.1f} CPU s; numpy / compiled every candidate {numpy_s / every_s:.2f}x, "
          f"every candidate / least cost only {every_s / least_s:.2f}x, numpy / least cost only "
          f"{numpy_s / least_s:.2f}x")
    failed = sum("passed=False" in s for s in reference)
    print(f"summaries identical: {same} ({n} runs, {failed} failing a check, in all three forms alike)")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
