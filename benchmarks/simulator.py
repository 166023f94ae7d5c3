"""Simulator throughput: ship-steps per second over batches of head-on encounters.

A ship-step is one inner integration step of one scenario (controller + rudder + RK4):
scenarios x integrated guidance steps x inner_steps. The guidance (navigator, fuzzy inference,
obstacle motion) runs once per guidance step and is included in the time, so the figure is the
throughput of the whole simulator, not of the integrator alone.

The encounter: own ship northbound at 15 kn, a target on the reciprocal course 3.9 nm ahead
(inside the paper's 4 nm collision-avoidance circle from the first step, so the fuzzy rules fire
from the start), laterally offset by one of a few fixed distances so the batch is not one run
repeated. The waypoint is 100 nm away: no run ends early, every guidance step integrates.
"""

from __future__ import annotations

import cProfile
import pstats
import tracemalloc
from dataclasses import dataclass, fields

import numpy as np

from benchmarks.config import SimCase, SimulatorConfig
from benchmarks.results import Engine, Measure, Row, Section
from benchmarks.timing import best_time, time_once
from mvff.scenario import Scenario
from mvff.scenario_io import scenario_from_dict
from mvff.sim import GuidanceMode, SimContext, Trajectory, build_batch, simulate

OWN_SPEED_KN = 15.0
TARGET_SPEED_KN = 15.0
TARGET_RANGE_NM = 3.9
TARGET_OFFSETS_NM = (-0.6, -0.3, -0.1, 0.0, 0.1, 0.3, 0.6)  # cycled over the batch
WAYPOINT_NORTH_NM = 100.0
# A case whose first call takes longer than this is timed by that call alone (a few seconds of
# work; repeating it would only repeat the machine's noise at many times the cost).
SINGLE_CALL_S = 2.0


def head_on_scenarios(count: int, duration_min: float) -> list[Scenario]:
    """`count` head-on encounters built with scenario_from_dict (a small pool, cycled)."""
    pool = [
        scenario_from_dict({
            "id": f"bench-head-on-{k}",
            "duration_min": duration_min,
            "own_ship": {"north_nm": 0.0, "east_nm": 0.0, "heading_deg": 0.0, "speed_kn": OWN_SPEED_KN,
                         "waypoints": [{"north_nm": WAYPOINT_NORTH_NM, "east_nm": 0.0}]},
            "obstacles": [{"id": "target", "kind": "moving", "north_nm": TARGET_RANGE_NM, "east_nm": offset,
                           "course_deg": 180.0, "speed_kn": TARGET_SPEED_KN}],
        }, source="benchmarks.simulator")
        for k, offset in enumerate(TARGET_OFFSETS_NM)
    ]
    return [pool[i % len(pool)] for i in range(count)]


def trajectory_nbytes(traj: Trajectory) -> int:
    return sum(v.nbytes for f in fields(traj) if isinstance(v := getattr(traj, f.name), np.ndarray))


@dataclass(frozen=True)
class CaseResult:
    scenarios: int
    guidance_steps: int      # integrated guidance steps (the last sample is not integrated)
    inner_steps: int
    build_s: float
    sim_s: float
    calls_timed: int
    trajectory_bytes: int
    collision_avoidance_share: float  # of (scenario, step) samples in collision-avoidance mode

    @property
    def ship_steps(self) -> int:
        return self.scenarios * self.guidance_steps * self.inner_steps

    @property
    def ship_steps_per_s(self) -> float:
        return self.ship_steps / self.sim_s


def measure_case(case: SimCase, ctx: SimContext, cfg: SimulatorConfig) -> tuple[CaseResult, object]:
    """Time one case; returns the result and the built batch (reused for profile and memory)."""
    scenarios = head_on_scenarios(case.scenarios, case.duration_min)
    build_s, batch = time_once(lambda: build_batch(scenarios))
    first_s, traj = time_once(lambda: simulate(batch, ctx))
    if traj.goal_reached.any():
        raise RuntimeError("a benchmark run reached its goal early: the ship-step count would be wrong")
    if first_s >= SINGLE_CALL_S:
        sim_s, calls = first_s, 1
    else:
        timing = best_time(lambda: simulate(batch, ctx), cfg.repeat_s, cfg.repeats, warmup=False)
        sim_s, calls = min(first_s, timing.seconds_per_call), timing.calls
    ca_share = float(np.mean(traj.mode == GuidanceMode.COLLISION_AVOIDANCE))
    result = CaseResult(case.scenarios, batch.n_steps - 1, batch.inner_steps, build_s, sim_s, calls,
                        trajectory_nbytes(traj), ca_share)
    return result, batch


def peak_traced_bytes(batch, ctx: SimContext) -> int:
    """Peak bytes allocated (numpy buffers included) while one simulate() call runs."""
    tracemalloc.start()
    try:
        simulate(batch, ctx)
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def _short(path: str) -> str:
    """A path without this machine's prefix: from the package directory on."""
    for marker in ("site-packages/", "mvff/", "harness/"):
        if marker in path:
            cut = path.index(marker)
            return path[cut + (len(marker) if marker == "site-packages/" else 0):]
    return path


def profile_lines(batch, ctx: SimContext, top: int) -> list[str]:
    """cProfile one simulate() call: the `top` functions by own time, and the share of the
    integrator, the navigators and the fuzzy engine in the cumulative time."""
    profiler = cProfile.Profile()
    profiler.enable()
    simulate(batch, ctx)
    profiler.disable()
    stats = pstats.Stats(profiler)
    total = max(stats.total_tt, 1e-12)
    entries = sorted(stats.stats.items(), key=lambda kv: kv[1][2], reverse=True)
    lines = [f"cProfile of one simulate() call, {batch.x0.shape[1]:,} scenarios x {batch.n_steps - 1} guidance "
             f"steps, {total:.2f} s profiled; top {top} by own time:"]
    for (path, line, name), (_, ncalls, tottime, cumtime, _) in entries[:top]:
        where = name if path == "~" else f"{name} ({_short(path)}:{line})"
        lines.append(f"  {tottime:7.2f} s own  {100 * tottime / total:5.1f} %  {ncalls:>9,} calls  {where}")
    groups = {"RK4 ship model (rk4_step)": ("lee2004.py", "rk4_step"),
              "course controller (step)": ("course.py", "step"),
              "navigators (guide)": ("navigators.py", "guide"),
              "fuzzy engine (evaluate)": ("sugeno.py", "evaluate"),
              "obstacle motion (at)": ("obstacles.py", "at")}
    shares = []
    for label, (file, func) in groups.items():
        cum = sum(v[3] for (path, _, name), v in stats.stats.items() if path.endswith(file) and name == func)
        shares.append(f"{label} {100 * cum / total:.0f} %")
    lines.append("  cumulative shares: " + ", ".join(shares))
    return lines


def run_simulator(cfg: SimulatorConfig, ctx: SimContext | None = None) -> Section:
    ctx = ctx or SimContext.default()
    rows, details = [], []
    facts: dict[str, float] = {}
    batches = {}
    for case in cfg.cases:
        result, batch = measure_case(case, ctx, cfg)
        batches[case.scenarios] = batch
        per_step = result.trajectory_bytes / (result.scenarios * (result.guidance_steps + 1))
        note = (f"{result.guidance_steps} guidance steps x {result.inner_steps} inner; timed "
                f"{result.calls_timed} call(s), {result.sim_s:.3g} s each; build_batch {result.build_s:.2g} s; "
                f"trajectory {result.trajectory_bytes / 2**20:,.1f} MiB ({per_step:.0f} B per scenario-step); "
                f"collision avoidance in {100 * result.collision_avoidance_share:.0f} % of samples")
        rows.append(Row("simulator: head-on encounter", result.scenarios, "ship-steps/s",
                        {Engine.MVFF: Measure(result.ship_steps_per_s, result.ship_steps * result.calls_timed)}, note))
        facts |= {f"sim.{result.scenarios}.ship_steps_per_s": result.ship_steps_per_s,
                  f"sim.{result.scenarios}.ship_steps": float(result.ship_steps),
                  f"sim.{result.scenarios}.trajectory_bytes": float(result.trajectory_bytes),
                  f"sim.{result.scenarios}.build_s": result.build_s}
    if cfg.memory_scenarios in batches:
        peak = peak_traced_bytes(batches[cfg.memory_scenarios], ctx)
        facts[f"sim.{cfg.memory_scenarios}.peak_traced_bytes"] = float(peak)
        details.append(f"simulator, {cfg.memory_scenarios:,} scenarios: peak traced memory of simulate() "
                       f"{peak / 2**20:,.0f} MiB (tracemalloc, numpy buffers included; the batch arrays built "
                       f"before the call are not counted).")
    if cfg.profile_scenarios in batches:
        details.extend(profile_lines(batches[cfg.profile_scenarios], ctx, cfg.profile_top))
    return Section("simulator", tuple(rows), tuple(details), facts)
