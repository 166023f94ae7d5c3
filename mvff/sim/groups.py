"""Navigator groups: the rows of a batch steered by one navigator spec, and each guidance step's calls
into the navigators under test (their commands checked, their failures named)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from mvff.errors import RULE_BROKEN, InputError
from mvff.guidance.route import LegGeometry
from mvff.navigators.api import Command, Navigator, Observation
from mvff.navigators.commands import command_problem
from mvff.navigators.deadline import CallTimedOut, call_deadline
from mvff.navigators.registry import params_errors, resolve_navigator, validate_params
from mvff.ships.lee2004 import EAST, NORTH, PSI, SURGE, SWAY
from mvff.sim.batch import ScenarioBatch
from mvff.sim.context import SimContext
from mvff.sim.errors import NavigatorStepError
from mvff.sim.rows import put, read_only, take
from mvff.navigators.modes import GuidanceMode

__all__ = ["Commands", "NavigatorGroup", "guide", "navigator_groups", "observe", "step_group", "velocity_over_ground"]


def velocity_over_ground(x: np.ndarray) -> np.ndarray:
    c, s = np.cos(x[PSI]), np.sin(x[PSI])
    return np.stack([x[SURGE] * c - x[SWAY] * s, x[SURGE] * s + x[SWAY] * c], axis=1)


@dataclass
class NavigatorGroup:
    """The rows of a batch steered by one navigator spec, its navigator object and state."""

    spec: str
    navigator: Navigator
    rows: np.ndarray                          # (R,) batch rows, ascending
    n_targets: int                            # M of the group (its largest target count)
    scenario_ids: tuple[str, ...]             # (R,)
    target_ids: tuple[tuple[str, ...], ...]   # (R,)
    state: Any = None
    # The rows as a slice when they are one run of consecutive batch rows (a batch of runs under
    # test and their counterfactuals is two such groups), else None: while all of them are live,
    # the observation's arrays are views of the batch's instead of copies, as they are for a
    # group that holds the whole batch.
    span: slice | None = None
    # The ids of the live rows, rebuilt only when a run ends: rows only ever drop out, so the
    # number of live rows identifies the live set within a run.
    _ids_of: dict[int, tuple[tuple[str, ...], tuple[tuple[str, ...], ...]]] = field(default_factory=dict)
    _id_arrays: tuple[np.ndarray, np.ndarray] | None = None

    def ids(self, local: np.ndarray) -> tuple[tuple[str, ...], tuple[tuple[str, ...], ...]]:
        if local.size == self.rows.size:
            return self.scenario_ids, self.target_ids
        if local.size not in self._ids_of:
            if self._id_arrays is None:   # object arrays: a live set is one take, not a Python loop
                targets = np.empty(len(self.target_ids), dtype=object)
                for i, ids in enumerate(self.target_ids):   # element by element: tuples of one length stay tuples
                    targets[i] = ids
                self._id_arrays = (np.array(self.scenario_ids, dtype=object), targets)
            scenarios, targets = self._id_arrays
            self._ids_of[local.size] = (tuple(scenarios[local].tolist()), tuple(targets[local].tolist()))
        return self._ids_of[local.size]


def navigator_groups(batch: ScenarioBatch, ctx: SimContext) -> list[NavigatorGroup]:
    """One navigator object per distinct spec in the batch, in order of first appearance."""
    groups: list[NavigatorGroup] = []
    try:
        _add_groups(groups, batch, ctx)
    except BaseException:
        for group in groups:    # a later group failed: the earlier ones' children must not outlive it
            group.navigator.close()
        raise
    return groups


def _add_groups(groups: list[NavigatorGroup], batch: ScenarioBatch, ctx: SimContext) -> None:
    specs = np.array(batch.navigators, dtype=object)
    for spec in dict.fromkeys(batch.navigators):
        rows = np.flatnonzero(specs == spec).astype(np.intp)
        cls = resolve_navigator(spec)
        scenarios = [batch.scenarios[i] for i in rows]
        ids = tuple(s.id for s in scenarios)
        params = []
        for s in scenarios:
            errors = params_errors(cls, s.own_ship.navigator.params)
            if errors:
                raise InputError(f"scenario {s.id}", "own_ship.navigator.params." + errors[0][0],
                                 f"the params of navigator {cls.name!r} ({cls.Params.__name__}): {errors[0][1]}",
                                 RULE_BROKEN)
            params.append(validate_params(cls, s.own_ship.navigator.params))
        navigator = _call_navigator(cls.name, ids, 0.0, "__init__", cls.step_timeout_s, cls, scenarios, params, ctx.for_rows(rows))
        try:
            state = _call_navigator(cls.name, ids, 0.0, "init_state", cls.step_timeout_s, navigator.init_state, rows.size)
        except BaseException:
            navigator.close()
            raise
        groups.append(NavigatorGroup(
            spec=spec, navigator=navigator, rows=rows,
            n_targets=max((len(s.obstacles) for s in scenarios), default=0),
            scenario_ids=ids,
            target_ids=tuple(tuple(o.id for o in s.obstacles) for s in scenarios),
            state=state, span=_span(rows)))


def _span(rows: np.ndarray) -> slice | None:
    """rows (ascending, distinct) as a slice when they are consecutive."""
    if rows.size and int(rows[-1]) - int(rows[0]) + 1 == rows.size:
        return slice(int(rows[0]), int(rows[-1]) + 1)
    return None


def _live_index(group: NavigatorGroup, local: np.ndarray) -> np.ndarray | slice:
    """The batch rows of the group's live rows `local`: its span while all are live, else an
    index array (a slice picks the same rows as a view)."""
    if group.span is not None and local.size == group.rows.size:
        return group.span
    return group.rows[local]


def _where(exc: BaseException) -> str:
    """' at file.py:line' of the innermost frame of exc's traceback (the navigator's own line)."""
    tb = exc.__traceback__
    while tb is not None and tb.tb_next is not None:
        tb = tb.tb_next
    return "" if tb is None else f" at {tb.tb_frame.f_code.co_filename.rsplit('/', 1)[-1]}:{tb.tb_lineno}"


def _call_navigator(name: str, ids: Sequence[str], t: float, what: str, timeout_s: float | None, fn, *args):
    """fn(*args), a call into the navigator under test: whatever it raises - an exception, or
    SystemExit from a sys.exit() that would otherwise end mvff with exit 0 and nothing stored -
    is a NavigatorStepError naming it (exit 2), and so is a call that outlasts timeout_s
    (mvff.navigators.deadline). KeyboardInterrupt stays the user's."""
    try:
        with call_deadline(timeout_s):
            return fn(*args)
    except (InputError, KeyboardInterrupt):
        raise
    except CallTimedOut:
        raise NavigatorStepError(name, ids, t, f"{what}() did not return within {timeout_s:g} s "
                                 f"(the navigator's step_timeout_s)") from None
    except (Exception, SystemExit) as exc:  # noqa: BLE001 (whatever the navigator under test raises, it is named)
        problem = (f"{what}() called sys.exit({exc.code!r})" if isinstance(exc, SystemExit)
                   else f"{what}() raised {type(exc).__name__}: {exc}")
        raise NavigatorStepError(name, ids, t, problem + _where(exc)) from exc


@dataclass
class Commands:
    """The commands in force for every row (N,): a run that has ended keeps its last ones."""

    psi_d: np.ndarray
    speed: np.ndarray                                   # NaN = service speed
    mode: np.ndarray
    diagnostics: dict[str, np.ndarray] = field(default_factory=dict)

    @staticmethod
    def initial(x: np.ndarray) -> "Commands":
        n = x.shape[1]
        return Commands(x[PSI].copy(), np.full(n, np.nan), np.full(n, GuidanceMode.FINISHED, dtype=np.int8))

    def set(self, rows: np.ndarray | slice, command: Command) -> None:
        self.psi_d[rows] = command.heading_rad
        self.mode[rows] = GuidanceMode.TRACK_KEEPING if command.mode is None else command.mode
        if command.speed_nm_per_min is not None:
            self.speed[rows] = command.speed_nm_per_min
        for name, values in command.diagnostics.items():
            if name not in self.diagnostics:
                self.diagnostics[name] = np.full(self.psi_d.shape, np.nan)
            self.diagnostics[name][rows] = values


def _check_command(group: NavigatorGroup, local: np.ndarray, command: Any, t: float) -> Command:
    def fail(problem: str):
        return NavigatorStepError(group.navigator.name, group.ids(local)[0], t, problem)

    if not isinstance(command, Command):
        raise fail(f"step() returned {type(command).__name__} in StepResult.command, not a Command")
    problem = command_problem(command.heading_rad, command.speed_nm_per_min, command.mode,
                              command.diagnostics, local.size)
    if problem is not None:
        raise fail(problem)
    return command


def observe(group: NavigatorGroup, local: np.ndarray, rows: np.ndarray | slice, t: float, pos: np.ndarray,
            x: np.ndarray, vel: np.ndarray, geom: LegGeometry, service_speed: np.ndarray, tgt_pos: np.ndarray,
            tgt_vel: np.ndarray, present: np.ndarray) -> Observation:
    """The group's live rows `local` (indices into group.rows; `rows`: their batch rows,
    `_live_index`) as the navigator sees them."""
    # Read-only: for a group of consecutive rows (the whole batch among them) that are all live
    # the arrays are views of the simulator's own (the ship state's heading among them), so a
    # navigator that wrote into its observation would change the run; it gets an error naming
    # it instead, whichever rows it holds (copies are locked too, so the contract does not
    # depend on the batch).
    def pick(a: np.ndarray) -> np.ndarray:
        return read_only(a[rows])

    m = group.n_targets
    scenario_ids, target_ids = group.ids(local)
    return Observation(
        rows=local, t_min=np.full(local.size, t), scenario_ids=scenario_ids,
        own_pos_nm=pick(pos), own_heading_rad=pick(x[PSI]), own_vel_nm_per_min=pick(vel),
        service_speed_nm_per_min=pick(service_speed),
        leg=type(geom)(**{f.name: pick(getattr(geom, f.name)) for f in fields(geom)}),
        target_ids=target_ids, target_pos_nm=pick(tgt_pos)[:, :m], target_vel_nm_per_min=pick(tgt_vel)[:, :m],
        target_present=pick(present)[:, :m])


def step_group(group: NavigatorGroup, obs: Observation, t: float) -> Command:
    """One guidance step of a group: call the navigator, check its command, keep its state."""
    local = obs.rows
    state = group.state
    sub_state = state if state is None or local.size == group.rows.size else take(state, local)
    result = _call_navigator(group.navigator.name, obs.scenario_ids, t, "step",
                             group.navigator.step_timeout_s, group.navigator.step, obs, sub_state)
    command = _check_command(group, local, getattr(result, "command", result), t)
    if state is not None:
        if result.state is None:
            raise NavigatorStepError(group.navigator.name, obs.scenario_ids, t,
                                     "step() returned no state, but init_state() gave one")
        if local.size == group.rows.size:
            group.state = result.state
        else:
            put(state, local, result.state)
    return command


def guide(groups: Sequence[NavigatorGroup], commands: Commands, live: np.ndarray, t: float, x: np.ndarray,
          geom: LegGeometry, batch: ScenarioBatch, tgt_pos: np.ndarray, tgt_vel: np.ndarray,
          present: np.ndarray, world) -> None:
    """Step every group on its rows that are live (bool (N,)) and write their commands.
    tgt_*/present: the targets as sensed; the own velocity is over ground (current and wind)."""
    pos = np.stack([x[NORTH], x[EAST]], axis=1)
    vel = world.over_ground(t, velocity_over_ground(x))
    for group in groups:
        local = np.flatnonzero(live[group.rows])
        if not local.size:
            continue
        rows = _live_index(group, local)
        obs = observe(group, local, rows, t, pos, x, vel, geom, batch.service_speed_nm_per_min, tgt_pos, tgt_vel,
                      present)
        commands.set(rows, step_group(group, obs, t))
