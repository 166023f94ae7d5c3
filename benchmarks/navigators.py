"""Cost of one guidance step per navigator, on the public interface (mvff.navigators.api).

1. MVFF's fuzzy rules against SB-MPC's candidate search. Both navigators see the same inputs:
   the head-on encounters of the simulator benchmark (benchmarks.simulator), at their first
   guidance step, where the target is 3.9 nm ahead, so MVFF's collision-avoidance rules fire and
   SB-MPC is active (target within d_init) and compares all its candidates. The SB-MPC state is
   nominal and the replanning interval has elapsed, so every call re-chooses: the figure is the
   cost of a decision, not of holding one. "mvff ÷ sbmpc" is how many times cheaper MVFF's step is.
   SB-MPC runs its compiled kernel (mvff.guidance.sbmpc_compiled), seeking the least cost only
   (the navigator's default); a line under the table times the numpy form of the same decisions
   beside it, and the kernel costing every candidate.
   colregs (mvff.guidance.colregs) sees the same step: the target enters its 4 nm action range, so
   it decides the role and chooses its give-way candidate ("colregs ÷ sbmpc").
2. The scalar adapter (mvff.navigators.scalar) against the batched form of the same rule (steer
   back to the leg by line of sight, `LineOfSight` below, written both ways): "batched ÷ scalar"
   is what a per-ship Python function costs against one numpy call per step (`run_scalar_adapter`,
   its own section `scalar-adapter`).

The rate is guidance steps (scenario decisions) per second.
"""

from __future__ import annotations

import numpy as np

from benchmarks.config import NavigatorBenchConfig
from benchmarks.results import Engine, Measure, Row, Section
from benchmarks.simulator import head_on_scenarios
from benchmarks.timing import best_time
from mvff.guidance.route import leg_geometry
from mvff.guidance.sbmpc import DEFAULT_PARAMS
from mvff.navigators.api import Command, Navigator, NoParams, Observation, StepResult
from mvff.navigators.registry import resolve_navigator, validate_params
from mvff.navigators.scalar import ScalarCommand, ScalarNavigator
from mvff.ships.lee2004 import EAST, NORTH, PSI, SURGE
from mvff.sim import SimContext, build_batch

LOOKAHEAD_NM = 2.0


class LineOfSight(Navigator):
    """Back to the leg by line of sight, batched."""

    name = "bench-line-of-sight"

    def step(self, obs: Observation, state=None) -> StepResult:
        course = np.arctan2(obs.leg.direction[:, 1], obs.leg.direction[:, 0])
        return StepResult(Command(course - np.arctan2(obs.leg.cross_nm, LOOKAHEAD_NM)))


class ScalarLineOfSight(ScalarNavigator):
    """The same rule, one ship at a time."""

    name = "bench-line-of-sight-scalar"

    def decide(self, ship, params, state):
        return ScalarCommand(ship.leg_course_rad - float(np.arctan2(ship.cross_track_nm, LOOKAHEAD_NM))), state


def first_step(n: int) -> tuple[tuple, Observation]:
    """(the scenarios, the observation of their first guidance step)."""
    scenarios = head_on_scenarios(n, 10.0)
    batch = build_batch(scenarios)
    x = batch.x0
    pos = np.stack([x[NORTH], x[EAST]], axis=1)
    vel = np.stack([x[SURGE] * np.cos(x[PSI]), x[SURGE] * np.sin(x[PSI])], axis=1)
    tgt_pos, tgt_vel = batch.obstacles.at(0.0)
    geom = leg_geometry(pos, batch.waypoints, np.zeros(n, dtype=np.intp))
    obs = Observation(
        rows=np.arange(n), t_min=np.zeros(n), scenario_ids=tuple(s.id for s in scenarios), own_pos_nm=pos,
        own_heading_rad=x[PSI].copy(), own_vel_nm_per_min=vel, service_speed_nm_per_min=batch.service_speed_nm_per_min,
        leg=geom, target_ids=tuple(tuple(o.id for o in s.obstacles) for s in scenarios), target_pos_nm=tgt_pos,
        target_vel_nm_per_min=tgt_vel, target_present=batch.obstacles.present)
    return batch.scenarios, obs


def _navigator(cls, scenarios, ctx):
    return cls(scenarios, [validate_params(cls, s.own_ship.navigator.params) for s in scenarios], ctx)


def _rate(navigator: Navigator, obs: Observation, n: int, cfg: NavigatorBenchConfig) -> Measure:
    timing = best_time(lambda: navigator.step(obs, navigator.init_state(n)), cfg.repeat_s, cfg.repeats)
    return Measure(n / timing.seconds_per_call, n * timing.calls)


def run_navigators(cfg: NavigatorBenchConfig, ctx: SimContext | None = None) -> Section:
    """The table compares mvff with sbmpc as configured by default (the route following
    re-evaluated at every predicted sample); the lines under it time the same SB-MPC with the
    course held over the horizon (`predict_nominal_course = false`), side by side."""
    ctx = ctx or SimContext.default()
    rows, facts, details = [], {}, []
    k = len(DEFAULT_PARAMS.course_offsets_deg) * len(DEFAULT_PARAMS.speed_factors)
    held = DEFAULT_PARAMS.model_copy(update={"predict_nominal_course": False})
    sbmpc = resolve_navigator(Engine.SBMPC.value)
    for n in cfg.batch_sizes:
        scenarios, obs = first_step(n)
        measures = {engine: _rate(_navigator(resolve_navigator(engine.value), scenarios, ctx), obs, n, cfg)
                    for engine in (Engine.MVFF, Engine.SBMPC, Engine.COLREGS)}
        held_rate = _rate(sbmpc(scenarios, [held] * n, ctx), obs, n, cfg)
        # The same decisions by the numpy form, the reference the compiled kernel equals bit for bit.
        numpy_form = _navigator(sbmpc, scenarios, ctx)
        numpy_form.compiled = False
        numpy_rate = _rate(numpy_form, obs, n, cfg)
        # And by the kernel costing every candidate (no branch and bound: the same choices).
        every = _navigator(sbmpc, scenarios, ctx)
        every.least_only = False
        every_rate = _rate(every, obs, n, cfg)
        for engine, m in measures.items():
            facts[f"nav.{n}.{engine.value}.steps_per_s"] = m.value
        facts[f"nav.{n}.sbmpc-held.steps_per_s"] = held_rate.value
        facts[f"nav.{n}.sbmpc-numpy.steps_per_s"] = numpy_rate.value
        facts[f"nav.{n}.sbmpc-every.steps_per_s"] = every_rate.value
        note = (f"first guidance step of {n:,} head-on encounters; SB-MPC: {k} candidates x "
                f"{DEFAULT_PARAMS.n_samples} horizon samples x 1 target; colregs: role decided and a give-way "
                f"candidate chosen (closed-form passing distances)")
        rows.append(Row("guidance step: mvff vs sbmpc vs colregs", n, "steps/s", measures, note))
        details.append(f"sbmpc at {n:,}: route following in the prediction {measures[Engine.SBMPC].value:,.0f} "
                       f"steps/s, held course {held_rate.value:,.0f} steps/s: the held form is "
                       f"{held_rate.value / measures[Engine.SBMPC].value:.2f}x as fast")
        details.append(f"sbmpc at {n:,}: compiled kernel {measures[Engine.SBMPC].value:,.0f} steps/s, numpy form "
                       f"{numpy_rate.value:,.0f} steps/s (the same bits): compiled ÷ numpy "
                       f"{measures[Engine.SBMPC].value / numpy_rate.value:.2f}x; the kernel costing every "
                       f"candidate {every_rate.value:,.0f} steps/s (the least cost only ÷ every candidate "
                       f"{measures[Engine.SBMPC].value / every_rate.value:.2f}x)")
    return Section("navigators", tuple(rows), tuple(details), facts)


def run_scalar_adapter(cfg: NavigatorBenchConfig, ctx: SimContext | None = None) -> Section:
    """Batched against scalar, side by side per batch size, as lines under the table (its engine
    columns are the navigators'; this compares two forms of one rule)."""
    ctx = ctx or SimContext.default()
    lines, facts = [], {}
    for n in cfg.batch_sizes:
        scenarios, obs = first_step(n)
        batched = _rate(LineOfSight(scenarios, [NoParams()] * n, ctx), obs, n, cfg)
        scalar = _rate(ScalarLineOfSight(scenarios, [NoParams()] * n, ctx), obs, n, cfg)
        facts[f"scalar_adapter.{n}.batched.steps_per_s"] = batched.value
        facts[f"scalar_adapter.{n}.scalar.steps_per_s"] = scalar.value
        lines.append(f"scalar adapter, guidance step of {n:,} ship(s), the same line-of-sight rule: batched "
                     f"{batched.value:,.0f} steps/s, scalar {scalar.value:,.0f} steps/s, batched ÷ scalar "
                     f"{batched.value / scalar.value:.3g}×")
    return Section("scalar-adapter", (), tuple(lines), facts)
