"""The batch simulator: many independent scenarios advance at once as arrays.

One scenario is a batch of one. The rows of a batch are grouped by navigator spec (the
scenario's `own_ship.navigator.kind`, resolved by `mvff.navigators.registry`), and each group
gets one navigator object, `cls(scenarios, params, ctx)`, on the public interface
`mvff.navigators.api`: nothing here knows which navigators exist. Per guidance step (dt_min,
the outer loop) each group is stepped with an `Observation` of its rows still running and
returns a `Command` per row; then the course controller, the rudder actuator and the ship model
advance `inner_steps` times (10 in the paper) at dt_min / inner_steps. There is no per-scenario
Python loop in the stepping: only loops over time and over the navigator groups. A navigator's
per-row state (`init_state`) lives here for the run, and a speed command sets the thrust of the
ship model: S = f u_cmd, the thrust whose steady straight-line surge is u_cmd, so the surge
follows with the model's own first-order response (time constant 1 / f); see docs/sbmpc.md.
Navigators that command no speed leave the thrust at its service value and the arithmetic
exactly as before.

What a navigator returns is recorded every step: the heading command, the speed command, the
mode, and its diagnostics by name (`Trajectory.diagnostics`; `psi_tk_rad` and `psi_ca_rad`, which
the built-ins report, fill the trajectory's psi_tk_deg / psi_ca_deg). A run that has ended keeps
its last commands and diagnostics.

A run ends when its final waypoint is reached or its duration has elapsed; from then on its state
is frozen and its steps are marked `finished`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np

from mvff.guidance.route import advance_legs, leg_geometry
from mvff.scenario import Scenario
from mvff.ships.lee2004 import EAST, NORTH, PSI, Lee2004Params
from mvff.sim.batch import ScenarioBatch, build_batch, group_for_batching
from mvff.sim.context import SimContext
from mvff.sim.errors import NavigatorStepError, NonFiniteStateError, check_finite
from mvff.sim.groups import Commands, NavigatorGroup, guide, navigator_groups, velocity_over_ground
from mvff.sim.inner_loop import advance_in_place
from mvff.sim.recorder import Recorder
from mvff.sim.rows import put, take
from mvff.sim.traffic import TargetMotion
from mvff.sim.trajectory import GuidanceMode, Trajectory
from mvff.world import build_world

# The batch, the context, the errors, the groups and the recorder live in their own modules; their
# names stay importable from here, where callers have always found them.
__all__ = ["Commands", "NavigatorGroup", "NavigatorStepError", "NonFiniteStateError", "Recorder", "ScenarioBatch",
           "SimContext", "build_batch", "group_for_batching", "guide", "integrate", "navigator_groups", "put",
           "simulate", "take"]


def _thrust_for_commands(ship: Lee2004Params, speed_cmd: np.ndarray) -> Lee2004Params | None:
    """The ship parameters with the thrust of each commanded speed, or None when no scenario
    commands one (the service thrust stays, bit for bit)."""
    given = np.isfinite(speed_cmd)
    if not given.any():
        return None
    thrust = np.where(given, Lee2004Params.thrust_for_speed(np.where(given, speed_cmd, 0.0), ship.f_per_min),
                      ship.thrust_nm_per_min2)
    return dataclasses.replace(ship, thrust_nm_per_min2=thrust)


# --------------------------------------------------------------------------------- ship motion


def integrate(batch: ScenarioBatch, x: np.ndarray, delta: np.ndarray, integral: np.ndarray,
              commands: Commands, finished: np.ndarray, t: float, world) -> None:
    """Advance the runs still going by one guidance step (in place): the course controller, the
    rudder and the ship model `inner_steps` times. Ended runs drop out of the arithmetic instead
    of being computed and discarded (each element's arithmetic is the same either way); the
    compiled loop reads and writes the batch's arrays at the live columns themselves."""
    n = x.shape[1]
    live = np.flatnonzero(~finished)
    cols = slice(None) if live.size == n else live
    commanded = _thrust_for_commands(batch.ship, commands.speed)
    ship = batch.ship if commanded is None else commanded
    advance_in_place(x, delta, integral, commands.psi_d, ship, batch.controller, batch.rudder,
                     batch.dt_min / batch.inner_steps, batch.inner_steps, live)
    # Current and wind set the ship over ground; the ship model moves it through the water.
    drift = world.drift_nm(t, batch.dt_min, None if live.size == n else live)
    if drift is not None:
        x[NORTH, cols], x[EAST, cols] = x[NORTH, cols] + drift[:, 0], x[EAST, cols] + drift[:, 1]
    check_finite(x, delta, live, batch, t)
    x[PSI, cols] = (x[PSI, cols] + np.pi) % (2.0 * np.pi) - np.pi


# --------------------------------------------------------------------------------- the loop


def simulate(scenarios: Sequence[Scenario] | ScenarioBatch, ctx: SimContext) -> Trajectory:
    """Run a batch to the end of its longest scenario and return every guidance-step sample.

    Each navigator gets its rule bases, if it needs any, from ctx (`SimContext.rules_for`)."""
    batch = scenarios if isinstance(scenarios, ScenarioBatch) else build_batch(scenarios)
    groups = navigator_groups(batch, ctx)
    try:
        return _run(batch, groups)
    finally:
        for group in groups:
            group.navigator.close()


def _run(batch: ScenarioBatch, groups: Sequence[NavigatorGroup]) -> Trajectory:
    """The time loop of `simulate`: guidance every dt_min, the ship model in between."""
    n, n_steps = batch.x0.shape[1], batch.n_steps
    recorder = Recorder(n, batch.obstacles.present.shape[1], n_steps)
    x = batch.x0.copy()
    commands = Commands.initial(x)
    delta, integral = np.zeros(n), np.zeros(n)
    leg = np.zeros(n, dtype=np.intp)
    finished = np.zeros(n, dtype=bool)
    goal_time = np.full(n, np.nan)
    t_grid = np.arange(n_steps) * batch.dt_min
    motion = TargetMotion(batch.obstacles, batch.traffic.coupled, batch.dt_min, n_steps)
    world = build_world(batch.scenarios, batch.dt_min, motion)

    for k, t in enumerate(t_grid):
        ended_before = finished.copy()
        pos = np.stack([x[NORTH], x[EAST]], axis=1)
        if motion.coupling:
            motion.update(k, pos, world.over_ground(t, velocity_over_ground(x)), ended_before)
        tgt_pos, tgt_vel = motion.at(t)
        # The navigators see the targets through the sensor model; the recording keeps the truth.
        seen_pos, seen_vel, seen_present = world.sensed_targets(k, t, pos, tgt_pos, tgt_vel, batch.obstacles.present)
        geom = leg_geometry(pos, batch.waypoints, leg)
        new_leg, reached = advance_legs(pos, batch.waypoints, batch.n_waypoints, leg, batch.acceptance_nm, geom)
        if not np.array_equal(new_leg, leg):     # else the geometry of the legs is that one
            geom = leg_geometry(pos, batch.waypoints, new_leg)
        leg = new_leg
        newly = reached & ~finished
        goal_time[newly] = t
        finished |= newly | (t >= batch.duration_min - 1e-9)
        # A run that has ended keeps its last commands: they must not depend on what the other
        # runs of the batch still do (a batch of N equals N batches of one).
        guide(groups, commands, ~ended_before, t, x, geom, batch, seen_pos, seen_vel, seen_present, world)
        commands.mode[ended_before | finished] = GuidanceMode.FINISHED
        recorder.sample(k, x, delta, commands, geom.cross_nm, leg, tgt_pos, tgt_vel)
        if finished.all():
            # Every run has ended: own ships stay frozen, targets still move on the clock.
            recorder.hold_after(k)
            for j in range(k + 1, n_steps):
                motion.sail_on(j)
                recorder.targets(j, *motion.at(t_grid[j]))
            break
        if k < n_steps - 1:
            integrate(batch, x, delta, integral, commands, finished, t, world)
    return recorder.trajectory(batch, t_grid, goal_time)
