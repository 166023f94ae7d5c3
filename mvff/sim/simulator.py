"""The batch simulator: many independent scenarios advance at once as arrays.

One scenario is a batch of one. Per guidance step (dt_min, the outer loop) every navigator kind
present in the batch computes psi_d for its scenarios; then the course controller, the rudder
actuator and the ship model advance `inner_steps` times (10 in the paper) at dt_min / inner_steps.
There is no per-scenario Python loop in the stepping: only loops over time and over the
navigator kinds. A navigator's per-scenario state (`init_state`) lives here for the run, and a
speed command sets the thrust of the ship model: S = f u_cmd, the thrust whose steady
straight-line surge is u_cmd, so the surge follows with the model's own first-order response
(time constant 1 / f); see docs/sbmpc.md. Navigators that command no speed leave the thrust at
its service value and the arithmetic exactly as before.

A run ends when its final waypoint is reached or its duration has elapsed; from then on its state
is frozen and its steps are marked `finished`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from mvff.errors import InputError
from mvff.control.course import CourseController, RudderLimits
from mvff.fuzzy.rulebase import RuleBase, load_rule_base
from mvff.fuzzy.stack import RuleBaseStack
from mvff.guidance.navigators import NAVIGATORS, GuidanceInputs, NavigatorParams, put, take
from mvff.guidance.route import advance_legs, leg_geometry
from mvff.scenario import ControllerKind, NavigatorKind, Scenario
from mvff.ships.lee2004 import EAST, NORTH, PSI, SURGE, SWAY, YAW_RATE, Lee2004Params, rk4_step
from mvff.sim.obstacles import ObstacleBatch, build_obstacles
from mvff.sim.trajectory import GuidanceMode, Trajectory
from mvff.units import compass_deg, kn_to_nm_per_min, nm_per_min_to_kn
from mvff.world import build_world


@dataclass(frozen=True)
class SimContext:
    """What a simulation needs besides the scenarios: the rule bases (passed, never global).

    `rules` serves scenarios whose navigator names no rule base; one that names a rule base gets
    it from the packaged ones, loaded once per context.
    """

    rules: RuleBase
    loaded: dict[str, RuleBase] = field(default_factory=dict, compare=False, repr=False)

    @staticmethod
    def default() -> "SimContext":
        return SimContext(rules=load_rule_base())

    def rule_base(self, name: str | None) -> RuleBase:
        if name is None or name == self.rules.name:
            return self.rules
        if name not in self.loaded:
            self.loaded[name] = load_rule_base(name)
        return self.loaded[name]

    def rule_base_of(self, scenario: Scenario) -> RuleBase:
        return self.rule_base(scenario.own_ship.navigator.rule_base)


@dataclass(frozen=True)
class ScenarioBatch:
    scenarios: tuple[Scenario, ...]
    dt_min: float
    inner_steps: int
    n_steps: int
    duration_min: np.ndarray          # (N,)
    x0: np.ndarray                    # (6, N) initial state
    ship: Lee2004Params
    rudder: RudderLimits
    controller: CourseController
    nav: NavigatorParams
    nav_kind: tuple[NavigatorKind, ...]  # (N,)
    acceptance_nm: np.ndarray
    waypoints: np.ndarray             # (N, W, 2)
    n_waypoints: np.ndarray           # (N,)
    obstacles: ObstacleBatch
    rule_bases: tuple[str | None, ...] = (None,)  # distinct names; nav.rule_row indexes them


def _arr(values) -> np.ndarray:
    return np.asarray(values, dtype=float)


def build_batch(scenarios: Sequence[Scenario]) -> ScenarioBatch:
    """Arrays of shape (N, ...) from frozen specs. All scenarios must share dt_min and inner_steps
    (`group_for_batching` splits a mixed list)."""
    scenarios = tuple(scenarios)
    if not scenarios:
        raise ValueError("a batch needs at least one scenario")
    dts = {s.dt_min for s in scenarios}
    inner = {s.own_ship.controller.inner_steps for s in scenarios}
    if len(dts) != 1 or len(inner) != 1:
        raise ValueError(f"one batch needs one dt_min and inner_steps, got {sorted(dts)} and {sorted(inner)}")
    dt = dts.pop()
    own = [s.own_ship for s in scenarios]
    model = [o.model for o in own]
    speed = kn_to_nm_per_min(_arr([o.speed_kn for o in own]))
    f = _arr([m.f_per_min for m in model])
    ship = Lee2004Params(
        a_per_min=_arr([m.a_per_min for m in model]),
        b_min=_arr([m.b_min for m in model]),
        c_per_min=_arr([m.c_per_min for m in model]),
        f_per_min=f,
        w_nm_per_rad2=_arr([m.w_nm_per_rad2 for m in model]),
        thrust_nm_per_min2=Lee2004Params.thrust_for_speed(speed, f),
        g1_nm_per_min=_arr([m.g1_nm_per_min for m in model]),
        g2_min_per_nm2=_arr([m.g2 for m in model]),
        sway_damping_per_min=_arr([m.f_per_min if m.sway_damping_per_min is None else m.sway_damping_per_min
                                   for m in model]),
    )
    x0 = np.zeros((6, len(scenarios)))
    x0[NORTH] = [o.north_nm for o in own]
    x0[EAST] = [o.east_nm for o in own]
    x0[PSI] = np.radians([o.heading_deg for o in own])
    x0[SURGE] = speed
    routes = []
    for o in own:
        pts = [(w.north_nm, w.east_nm) for w in o.waypoints]
        # A single waypoint is reached along the track from the start position.
        routes.append([(o.north_nm, o.east_nm)] + pts if len(pts) == 1 else pts)
    n_wp = np.array([len(r) for r in routes])
    waypoints = np.zeros((len(scenarios), n_wp.max(), 2))
    for i, r in enumerate(routes):
        waypoints[i, : len(r)] = r
        waypoints[i, len(r):] = r[-1]
    ctrl = [o.controller for o in own]
    kp = _arr([c.kp for c in ctrl])
    pid = np.array([c.kind is ControllerKind.PID for c in ctrl])
    nav = [o.navigator for o in own]
    rule_bases = tuple(dict.fromkeys(n.rule_base for n in nav))
    durations = _arr([s.duration_min for s in scenarios])
    return ScenarioBatch(
        scenarios=scenarios,
        dt_min=dt,
        inner_steps=inner.pop(),
        n_steps=int(round(durations.max() / dt)) + 1,
        duration_min=durations,
        x0=x0,
        ship=ship,
        rudder=RudderLimits(np.radians([m.rudder_limit_deg for m in model]),
                            np.radians([m.rudder_rate_limit_deg_per_min for m in model])),
        controller=CourseController(kp,
                                    np.where(pid, [c.ki_per_min for c in ctrl], 0.0),
                                    np.where(pid, [c.kd_min for c in ctrl], 0.0)),
        nav=NavigatorParams(
            mode_number=_arr([n.mode_number for n in nav]),
            mode_max=_arr([n.mode_max for n in nav]),
            safe_width_nm=_arr([n.safe_region_width_nm for n in nav]),
            ca_radius_nm=_arr([n.ca_radius_nm for n in nav]),
            vff_attraction=_arr([n.vff_attraction for n in nav]),
            vff_repulsion=_arr([n.vff_repulsion for n in nav]),
            service_speed_nm_per_min=speed,
            # Dominant time constant of the linearised course loop (mvff.control.course).
            course_time_const_min=ship.a_per_min / (ship.c_per_min * kp),
            speed_time_const_min=1.0 / f,
            rule_row=np.array([rule_bases.index(n.rule_base) for n in nav], dtype=np.intp),
        ),
        nav_kind=tuple(n.kind for n in nav),
        acceptance_nm=_arr([n.acceptance_radius_nm for n in nav]),
        waypoints=waypoints,
        n_waypoints=n_wp,
        obstacles=build_obstacles(list(scenarios)),
        rule_bases=rule_bases,
    )


def group_for_batching(scenarios: Sequence[Scenario], max_batch: int = 2048) -> list[list[int]]:
    """Indices of `scenarios` grouped into batches that share dt_min and inner_steps."""
    groups: dict[tuple[float, int], list[int]] = {}
    for i, s in enumerate(scenarios):
        groups.setdefault((s.dt_min, s.own_ship.controller.inner_steps), []).append(i)
    return [idx[k:k + max_batch] for idx in groups.values() for k in range(0, len(idx), max_batch)]


def _velocity_over_ground(x: np.ndarray) -> np.ndarray:
    c, s = np.cos(x[PSI]), np.sin(x[PSI])
    return np.stack([x[SURGE] * c - x[SWAY] * s, x[SURGE] * s + x[SWAY] * c], axis=1)


def _thrust_for_commands(ship: Lee2004Params, speed_cmd: np.ndarray) -> Lee2004Params | None:
    """The ship parameters with the thrust of each commanded speed, or None when no scenario
    commands one (the service thrust stays, bit for bit)."""
    given = np.isfinite(speed_cmd)
    if not given.any():
        return None
    thrust = np.where(given, Lee2004Params.thrust_for_speed(np.where(given, speed_cmd, 0.0), ship.f_per_min),
                      ship.thrust_nm_per_min2)
    return dataclasses.replace(ship, thrust_nm_per_min2=thrust)


_STATE_NAMES = {NORTH: "north_nm", EAST: "east_nm", PSI: "heading", SURGE: "surge",
                SWAY: "sway", YAW_RATE: "yaw_rate"}


class NonFiniteStateError(InputError):
    """A run's state became NaN or infinite: the run is stopped and never judged (exit 2)."""

    def __init__(self, scenario_id: str, variable: str, t_min: float):
        super().__init__(
            scenario_id, variable,
            f"a finite simulation state (it diverged between t = {t_min:g} min and the next step; "
            "check the ship model parameters, the controller gains and dt_min)", "NaN or infinity")


def _check_finite(xs: np.ndarray, delta: np.ndarray, runs: np.ndarray, batch, t: float) -> None:
    # A diverged run must stop here: NaN compares False everywhere, so every oracle downstream
    # would read it as "nothing violated".
    bad = ~(np.isfinite(xs).all(axis=0) & np.isfinite(delta))
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        rows = [r for r in range(xs.shape[0]) if not np.isfinite(xs[r, k])]
        name = _STATE_NAMES.get(rows[0], f"state[{rows[0]}]") if rows else "rudder"
        raise NonFiniteStateError(batch.scenarios[int(runs[k])].id, name, t)


def simulate(scenarios: Sequence[Scenario] | ScenarioBatch, ctx: SimContext,
             rules: RuleBase | RuleBaseStack | None = None) -> Trajectory:
    """Run a batch to the end of its longest scenario and return every guidance-step sample.

    rules: by default each scenario's rule base from ctx (several in one batch are stacked);
    the identification experiment passes a stack of candidates with its own `nav.rule_row`.
    """
    batch = scenarios if isinstance(scenarios, ScenarioBatch) else build_batch(scenarios)
    if rules is None:
        members = [ctx.rule_base(name) for name in batch.rule_bases]
        rules = members[0] if len(members) == 1 else RuleBaseStack.of(members)
    n, n_steps = batch.x0.shape[1], batch.n_steps
    m = batch.obstacles.present.shape[1]
    dt_inner = batch.dt_min / batch.inner_steps
    kinds = {kind: np.array([i for i, k in enumerate(batch.nav_kind) if k is kind], dtype=np.intp)
             for kind in NavigatorKind}
    kinds = {k: idx for k, idx in kinds.items() if idx.size}

    rec = {name: np.zeros((n, n_steps)) for name in (
        "north", "east", "psi", "u", "v", "r", "rudder", "psi_tk", "psi_ca", "psi_d", "cross")}
    rec["speed_cmd"] = np.full((n, n_steps), np.nan)
    states = {kind: NAVIGATORS[kind].init_state(n) for kind in kinds}
    speed_cmd = np.full(n, np.nan)
    rec_mode = np.zeros((n, n_steps), dtype=np.int8)
    rec_leg = np.zeros((n, n_steps), dtype=np.int16)
    tgt_n = np.zeros((n, m, n_steps))
    tgt_e = np.zeros((n, m, n_steps))
    tgt_vn = np.zeros((n, m, n_steps))
    tgt_ve = np.zeros((n, m, n_steps))

    x = batch.x0.copy()
    delta = np.zeros(n)
    integral = np.zeros(n)
    leg = np.zeros(n, dtype=np.intp)
    finished = np.zeros(n, dtype=bool)
    goal_time = np.full(n, np.nan)
    psi_d = x[PSI].copy()
    t_grid = np.arange(n_steps) * batch.dt_min

    psi_tk = np.zeros(n)
    psi_ca = np.zeros(n)
    world = build_world(batch.scenarios, batch.dt_min)
    for k, t in enumerate(t_grid):
        ended_before = finished.copy()
        pos = np.stack([x[NORTH], x[EAST]], axis=1)
        tgt_pos, tgt_vel = batch.obstacles.at(t)
        seen_pos, seen_vel, seen_present = world.sensed_targets(k, t, pos, tgt_pos, tgt_vel, batch.obstacles.present)
        leg, reached = advance_legs(pos, batch.waypoints, batch.n_waypoints, leg, batch.acceptance_nm)
        newly = reached & ~finished
        goal_time[newly] = t
        finished |= newly | (t >= batch.duration_min - 1e-9)
        geom = leg_geometry(pos, batch.waypoints, leg)
        inputs = GuidanceInputs(pos, x[PSI], world.over_ground(t, _velocity_over_ground(x)), geom, seen_pos,
                                seen_vel, seen_present, np.full(n, t))
        # A run that has ended keeps its last commands: they must not depend on what the other
        # runs of the batch still do (a batch of N equals N batches of one).
        idx_live = np.flatnonzero(~ended_before)
        mode = np.full(n, GuidanceMode.FINISHED, dtype=np.int8)
        for kind, idx in kinds.items():
            idx = np.intersect1d(idx, idx_live, assume_unique=True)
            if not idx.size:
                continue
            sub = inputs if idx.size == n else take(inputs, idx)
            state = states[kind]
            sub_state = state if state is None or idx.size == n else take(state, idx)
            out = NAVIGATORS[kind].guide(sub, take(batch.nav, idx) if idx.size != n else batch.nav, rules,
                                         sub_state)
            psi_tk[idx], psi_ca[idx], psi_d[idx], mode[idx] = out.psi_tk_rad, out.psi_ca_rad, out.psi_d_rad, out.mode
            if state is not None:
                put(state, idx, out.state)
            if out.speed_cmd_nm_per_min is not None:
                speed_cmd[idx] = out.speed_cmd_nm_per_min
        mode[finished] = GuidanceMode.FINISHED

        rec["north"][:, k], rec["east"][:, k], rec["psi"][:, k] = x[NORTH], x[EAST], x[PSI]
        rec["u"][:, k], rec["v"][:, k], rec["r"][:, k] = x[SURGE], x[SWAY], x[YAW_RATE]
        rec["rudder"][:, k], rec["psi_tk"][:, k], rec["psi_ca"][:, k] = delta, psi_tk, psi_ca
        rec["psi_d"][:, k], rec["cross"][:, k] = psi_d, geom.cross_nm
        rec["speed_cmd"][:, k] = speed_cmd
        rec_mode[:, k], rec_leg[:, k] = mode, leg
        tgt_n[:, :, k], tgt_e[:, :, k] = tgt_pos[..., 0], tgt_pos[..., 1]
        tgt_vn[:, :, k], tgt_ve[:, :, k] = tgt_vel[..., 0], tgt_vel[..., 1]

        if finished.all():
            # Every run has ended: own ships stay frozen, targets still move on the clock.
            for j in range(k + 1, n_steps):
                for name in rec:
                    rec[name][:, j] = rec[name][:, k]
                rec_mode[:, j], rec_leg[:, j] = GuidanceMode.FINISHED, leg
                pos_j, vel_j = batch.obstacles.at(t_grid[j])
                tgt_n[:, :, j], tgt_e[:, :, j] = pos_j[..., 0], pos_j[..., 1]
                tgt_vn[:, :, j], tgt_ve[:, :, j] = vel_j[..., 0], vel_j[..., 1]
            break
        if k == n_steps - 1:
            break
        # Only runs still going are integrated: ended runs drop out of the arithmetic instead of
        # being computed and discarded (each element's arithmetic is the same either way).
        live = np.flatnonzero(~finished)
        whole = live.size == n
        commanded = _thrust_for_commands(batch.ship, speed_cmd)
        xs = x if whole else x[:, live]
        ds, integ, target = (delta, integral, psi_d) if whole else (delta[live], integral[live], psi_d[live])
        ship = batch.ship if commanded is None else commanded
        ship = ship if whole else take(ship, live)
        rudder = batch.rudder if whole else take(batch.rudder, live)
        controller = batch.controller if whole else take(batch.controller, live)
        for _ in range(batch.inner_steps):
            error = (target - xs[PSI] + np.pi) % (2.0 * np.pi) - np.pi
            ds, integ = controller.step(error, xs[YAW_RATE], ds, integ, rudder, dt_inner)
            xs = rk4_step(xs, ds, ship, dt_inner)
        drift = world.drift_nm(t, batch.dt_min, None if whole else live)
        if drift is not None:
            xs[NORTH], xs[EAST] = xs[NORTH] + drift[:, 0], xs[EAST] + drift[:, 1]
        _check_finite(xs, ds, live, batch, t)
        xs[PSI] = (xs[PSI] + np.pi) % (2.0 * np.pi) - np.pi
        if whole:
            x, delta, integral = xs, ds, integ
        else:
            x[:, live], delta[live], integral[live] = xs, ds, integ

    speed = np.hypot(tgt_vn, tgt_ve)
    return Trajectory(
        scenarios=batch.scenarios,
        t_min=t_grid,
        own_north_nm=rec["north"],
        own_east_nm=rec["east"],
        own_heading_deg=compass_deg(rec["psi"]),
        own_surge_kn=nm_per_min_to_kn(rec["u"]),
        own_sway_kn=nm_per_min_to_kn(rec["v"]),
        own_yaw_rate_deg_per_min=np.degrees(rec["r"]),
        rudder_deg=np.degrees(rec["rudder"]),
        psi_tk_deg=compass_deg(rec["psi_tk"]),
        psi_ca_deg=np.degrees(rec["psi_ca"]),
        psi_d_deg=compass_deg(rec["psi_d"]),
        mode=rec_mode,
        leg_index=rec_leg,
        cross_track_nm=rec["cross"],
        target_north_nm=tgt_n,
        target_east_nm=tgt_e,
        target_course_deg=np.where(speed > 0, compass_deg(np.arctan2(tgt_ve, tgt_vn)), 0.0),
        target_speed_kn=nm_per_min_to_kn(speed),
        target_present=batch.obstacles.present.copy(),
        goal_reached=~np.isnan(goal_time),
        goal_time_min=goal_time,
        speed_cmd_kn=nm_per_min_to_kn(rec["speed_cmd"]),
    )
