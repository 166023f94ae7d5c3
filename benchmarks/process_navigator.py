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

import numpy as np

from benchmarks.simulator import head_on_scenarios
from benchmarks.timing import best_time
from mvff.guidance.route import leg_geometry
from mvff.navigators.api import NavigatorParams, Observation
from mvff.navigators.process import ProcessNavigator, step_line
from mvff.ships.lee2004 import EAST, NORTH, PSI, SURGE
from mvff.sim import SimContext, build_batch

CLIENT = Path(__file__).resolve().parents[1] / "examples" / "navigators" / "starboard_client.py"


class _Params(NavigatorParams):
    turn_deg: float = 30.0


class _Client(ProcessNavigator):
    name = "starboard-rule-client"
    version = "1"
    Params = _Params
    command = (sys.executable, str(CLIENT))


def first_step_observation(n: int):
    scenarios = head_on_scenarios(n, 10.0)
    batch = build_batch(scenarios)
    x = batch.x0
    pos = np.stack([x[NORTH], x[EAST]], axis=1)
    vel = np.stack([x[SURGE] * np.cos(x[PSI]), x[SURGE] * np.sin(x[PSI])], axis=1)
    tgt_pos, tgt_vel = batch.obstacles.at(0.0)
    geom = leg_geometry(pos, batch.waypoints, np.zeros(n, dtype=np.intp))
    obs = Observation(
        rows=np.arange(n, dtype=np.intp), t_min=np.zeros(n), scenario_ids=tuple(s.id for s in scenarios),
        own_pos_nm=pos, own_heading_rad=x[PSI].copy(), own_vel_nm_per_min=vel,
        service_speed_nm_per_min=x[SURGE].copy(), leg=geom,
        target_ids=tuple(tuple(o.id for o in s.obstacles) for s in scenarios),
        target_pos_nm=tgt_pos, target_vel_nm_per_min=tgt_vel, target_present=batch.obstacles.present)
    return scenarios, obs


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.process_navigator", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small sizes, for a smoke run")
    args = parser.parse_args(argv)
    sizes, repeat_s = ((1, 10), 0.05) if args.quick else ((1, 10, 100, 1000), 0.5)
    print("| rows per step | encode (rows/s) | round trip (rows/s) | encode share | round trip per step (ms) |")
    print("|---:|---:|---:|---:|---:|")
    for n in sizes:
        scenarios, obs = first_step_observation(n)
        enc = best_time(lambda: step_line(0, 0, obs), repeat_s, 3)
        with _Client(scenarios, [_Params()] * n, SimContext.default()) as nav:
            nav.init_state(n)
            trip = best_time(lambda: nav.step(obs, None), repeat_s, 3)
        print(f"| {n} | {n / enc.seconds_per_call:,.0f} | {n / trip.seconds_per_call:,.0f} | "
              f"{enc.seconds_per_call / trip.seconds_per_call:.0%} | {trip.seconds_per_call * 1e3:.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
