"""`python -m benchmarks.process_navigator [--quick]`: what a guidance step costs out of process.

The same observations (the head-on encounters of benchmarks.simulator at their first guidance
step: one target 3.9 nm ahead, so the starboard rule turns) go, side by side in one run, through
- `encode`: mvff's half of a step alone: the observation converted to degrees and knots and
  written as one JSON line (no child);
- `round trip`: a whole step through examples/navigators/starboard_client.py (encode, pipe, the
  client's parse and rule, its reply, validation, conversion back to a Command).
Rates are rows (scenario decisions) per second; `encode share` is the part of a round trip spent
on mvff's side of the message.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from benchmarks.navigators import first_step
from benchmarks.timing import best_time
from mvff.navigators.api import NavigatorParams
from mvff.navigators.process import ProcessNavigator, step_line
from mvff.sim import SimContext

CLIENT = Path(__file__).resolve().parents[1] / "examples" / "navigators" / "starboard_client.py"


class _Params(NavigatorParams):
    turn_deg: float = 30.0


class _Client(ProcessNavigator):
    name = "starboard-rule-client"
    version = "1"
    Params = _Params
    command = (sys.executable, str(CLIENT))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.process_navigator", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes, for a smoke run")
    args = parser.parse_args(argv)
    sizes, repeat_s = ((1, 10), 0.05) if args.quick else ((1, 10, 100, 1000), 0.5)
    print("| rows per step | encode (rows/s) | round trip (rows/s) | encode share | round trip per step (ms) |")
    print("|---:|---:|---:|---:|---:|")
    for n in sizes:
        scenarios, obs = first_step(n)
        enc = best_time(lambda: step_line(0, 0, obs), repeat_s, 3)
        with _Client(scenarios, [_Params()] * n, SimContext.default()) as nav:
            nav.init_state(n)
            trip = best_time(lambda: nav.step(obs, None), repeat_s, 3)
        print(f"| {n} | {n / enc.seconds_per_call:,.0f} | {n / trip.seconds_per_call:,.0f} | "
              f"{enc.seconds_per_call / trip.seconds_per_call:.0%} | {trip.seconds_per_call * 1e3:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
