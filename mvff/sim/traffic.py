"""Targets that navigate: every navigating ship of a scenario becomes a row of the batch.

A moving obstacle with a navigator (`ObstacleSpec.navigator`) is a ship like own ship. The
simulator steps it as one more row of the batch, alongside the own ships and with the same
code: navigator groups, course controller, ship model, environment and sensors. That row's
scenario is the **view** of the scenario from that ship (`ship_view`):
- its own ship is the target, with the target's navigator, model and controller;
- its targets are the scenario's own ship (id `OWN_SHIP_ID`) and the other obstacles.

So each navigating ship sees its targets and is judged against its own encounters, exactly as
own ship is.

Coupling. At every guidance step the simulator overwrites the scripted motion of a coupled
target slot (`Traffic.coupled`, the batch row of the ship in that slot) with that row's live
position and velocity over ground. A ship that has ended its run (reached its last waypoint)
is seen by the others sailing on at its last velocity over ground, as a routed scripted target
does after its last leg (mvff.world.obstacles).

Decisions where the issue was silent (docs/traffic.md):
- **Service speed.** A navigating target's service speed is its `speed_kn`, or its route's
  first-leg speed. Per-leg route speeds are scripted-motion data and are not commanded.
- **Route.** A target with a `route` follows it; its first point is the start. A target
  without a route heads its course_deg. Its goal is where that course takes it at its speed
  GOAL_MARGIN_MIN before the end of the scenario, the generator's goal convention for own ship.
- **Defaults.** Without `model` or `controller`, a target uses the paper's ship model and the
  default controller, with own ship's inner_steps, so one batch steps them together.
- **Views are derived data.** Views keep the scenario's time step, duration, seed, origin,
  environment and sensors. A view's id is `<scenario id>.<ship id as a slug>`, and its
  `view_of` names the scenario and the ship. Stored, a view runs as an ordinary scenario: its
  own-ship target then follows a straight course, since own ship's waypoints are not an
  obstacle's route. To replay the traffic exactly, run the scenario the view names.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from mvff.scenario import (OWN_SHIP_ID, ControllerSpec, NavigatorKind, ObstacleKind, ObstacleSpec,
                           OwnShipSpec, Point, Scenario, ShipModelSpec, ViewOf, _spec_text)
from mvff.units import course_to_velocity, kn_to_nm_per_min

__all__ = ["GOAL_MARGIN_MIN", "TargetMotion", "Traffic", "expand", "navigating_slots", "ship_view", "start_course_speed", "view_id",
           "with_ship_navigator"]

# A target without a route is given the goal its course reaches this long before the end.
GOAL_MARGIN_MIN = 5.0
_MAX_ID = 128


def navigating_slots(scenario: Scenario) -> list[int]:
    """The obstacle slots of `scenario` that are navigating ships."""
    return [j for j, ob in enumerate(scenario.obstacles) if ob.navigator is not None]


def _slug(text: str) -> str:
    slug = re.sub(r"[^a-z0-9._-]+", "-", text.lower()).strip("-") or "ship"
    return slug


def view_id(scenario_id: str, ship_id: str, taken: set[str] = frozenset()) -> str:
    """`<scenario id>.<ship slug>`, at most 128 characters, not one of `taken`."""
    slug = _slug(ship_id)
    base = f"{scenario_id[: _MAX_ID - len(slug) - 1]}.{slug}"[:_MAX_ID]
    candidate, k = base, 2
    while candidate in taken:
        suffix = f"-{k}"
        candidate, k = base[: _MAX_ID - len(suffix)] + suffix, k + 1
    return candidate


def start_course_speed(ob: ObstacleSpec) -> tuple[float, float, float, float]:
    """(north_nm, east_nm, course_deg, speed_kn) at the start of an obstacle: a routed one starts at its
    first route point, heading along its first leg (a static one has no course or speed: None)."""
    if ob.route is None:
        return ob.north_nm, ob.east_nm, ob.course_deg, ob.speed_kn
    a, b = ob.route[0], ob.route[1]
    course = float(np.degrees(np.arctan2(b.east_nm - a.east_nm, b.north_nm - a.north_nm))) % 360.0
    speed = a.speed_kn if a.speed_kn is not None else ob.speed_kn
    return a.north_nm, a.east_nm, course, speed


def _own_ship_of(ob: ObstacleSpec, scenario: Scenario) -> OwnShipSpec:
    north, east, course, speed = start_course_speed(ob)
    if ob.route is not None:
        waypoints = [Point(north_nm=p.north_nm, east_nm=p.east_nm) for p in ob.route]
    else:
        run_min = max(scenario.duration_min - GOAL_MARGIN_MIN, 0.5 * scenario.duration_min)
        vn, ve = course_to_velocity(course, speed)
        waypoints = [Point(north_nm=north, east_nm=east),
                     Point(north_nm=north + float(vn) * run_min, east_nm=east + float(ve) * run_min)]
    inner = scenario.own_ship.controller.inner_steps
    return OwnShipSpec(
        north_nm=north, east_nm=east, heading_deg=course, speed_kn=speed, waypoints=waypoints,
        model=ob.model or ShipModelSpec(), controller=ob.controller or ControllerSpec(inner_steps=inner),
        navigator=ob.navigator, length_m=ob.length_m, beam_m=ob.beam_m)


def _target_of(scenario: Scenario) -> ObstacleSpec:
    """Own ship of `scenario` as a navigating target (its start, heading, speed and navigator)."""
    own = scenario.own_ship
    ship_id = scenario.view_of.ship_id if scenario.view_of is not None else OWN_SHIP_ID
    return ObstacleSpec(
        id=ship_id, kind=ObstacleKind.MOVING, north_nm=own.north_nm, east_nm=own.east_nm,
        course_deg=own.heading_deg, speed_kn=own.speed_kn, navigator=own.navigator, model=own.model,
        controller=own.controller, length_m=own.length_m, beam_m=own.beam_m)


def ship_view(scenario: Scenario, slot: int, view_scenario_id: str | None = None) -> Scenario:
    """The scenario seen from its navigating obstacle `slot`: that ship is own ship, and the
    others (own ship first, as `OWN_SHIP_ID`) are its targets."""
    ob = scenario.obstacles[slot]
    if ob.navigator is None:
        raise ValueError(f"{scenario.id}: obstacle {ob.id!r} does not navigate")
    others = [_target_of(scenario)] + [o for k, o in enumerate(scenario.obstacles) if k != slot]
    return Scenario(
        id=view_scenario_id or view_id(scenario.id, ob.id), title=f"{scenario.title or scenario.id}, seen from {ob.id}",
        description=scenario.description, duration_min=scenario.duration_min, dt_min=scenario.dt_min,
        seed=scenario.seed, origin=scenario.origin, own_ship=_own_ship_of(ob, scenario), obstacles=others,
        environment=scenario.environment, sensors=scenario.sensors,
        view_of=ViewOf(scenario_id=scenario.id, ship_id=ob.id))


def with_ship_navigator(scenario: Scenario, ship_id: str, kind: NavigatorKind | str) -> Scenario:
    """The scenario with the navigating obstacle `ship_id` steered by another navigator (its
    params kept only when the navigator stays the same, as `Scenario.with_navigator`)."""
    spec = _spec_text(kind)
    obstacles = []
    for ob in scenario.obstacles:
        if ob.id == ship_id:
            if ob.navigator is None:
                raise ValueError(f"{scenario.id}: obstacle {ship_id!r} does not navigate")
            nav = ob.navigator.model_copy(update={"kind": spec, "params": ob.navigator.params if spec == ob.navigator.kind else {}})
            ob = ob.model_copy(update={"navigator": nav})
        obstacles.append(ob)
    return scenario.model_copy(update={"obstacles": obstacles})


@dataclass(frozen=True)
class Traffic:
    """The rows of a batch: the scenarios given, then one view per navigating target.

    parent[r]: the given row a view belongs to, -1 for a given row; ship_id[r]: the ship a view
    is seen from, None for a given row; coupled[r, m]: the batch row of the ship in target slot
    m of row r, -1 for a scripted target (or a padding slot)."""

    rows: tuple[Scenario, ...]
    parent: np.ndarray          # (R,) intp
    ship_id: tuple[str | None, ...]
    coupled: np.ndarray         # (R, M) intp

    def row_of(self, given_row: int, ship_id: str | None) -> int:
        """The row of ship `ship_id` (None: own ship) of given row `given_row`."""
        if ship_id is None:
            return given_row
        for r in np.flatnonzero(self.parent == given_row):
            if self.ship_id[r] == ship_id:
                return int(r)
        raise KeyError(f"row {given_row} has no navigating ship {ship_id!r}")

    def views_of(self, given_row: int) -> list[int]:
        return [int(r) for r in np.flatnonzero(self.parent == given_row)]


def expand(scenarios: Sequence[Scenario]) -> Traffic:
    """The batch rows of `scenarios`: each given scenario, then the views of its navigating
    targets (in the order of the scenarios, then of their obstacle slots), coupled."""
    given = tuple(scenarios)
    rows, parent, ship = list(given), [-1] * len(given), [None] * len(given)
    # (given row, ship id) -> batch row; own ship is ship None.
    where: dict[tuple[int, str | None], int] = {(i, None): i for i in range(len(given))}
    for i, scenario in enumerate(given):
        slots = navigating_slots(scenario)
        taken = {scenario.id}
        for j in slots:
            ob = scenario.obstacles[j]
            vid = view_id(scenario.id, ob.id, taken)
            taken.add(vid)
            where[(i, ob.id)] = len(rows)
            rows.append(ship_view(scenario, j, vid))
            parent.append(i)
            ship.append(ob.id)
    m = max((len(s.obstacles) for s in rows), default=0)
    coupled = np.full((len(rows), m), -1, dtype=np.intp)
    for r, scenario in enumerate(rows):
        home = r if parent[r] < 0 else parent[r]
        own_id = given[home].view_of.ship_id if given[home].view_of is not None else OWN_SHIP_ID
        for k, ob in enumerate(scenario.obstacles):
            if ob.navigator is None:
                continue
            # In a view, the own-ship target is the given scenario's own ship.
            key = (home, None) if (parent[r] >= 0 and k == 0 and ob.id == own_id) else (home, ob.id)
            coupled[r, k] = where[key]
    return Traffic(tuple(rows), np.asarray(parent, dtype=np.intp), tuple(ship), coupled)


class TargetMotion:
    """The true motion of every target slot of a batch: scripted slots from their legs
    (mvff.world.obstacles), coupled slots from the ship rows they are coupled to.

    `update(k, pos, vel, ended)` is called once per guidance step, before anyone reads step
    k. It records where each coupled ship is seen: live while its run goes on, sailing on at its
    last velocity over ground after it has ended. `at(t)` then gives (position, velocity) of
    every slot: at the current step for a scalar t, or at earlier report times (N, M) for the
    sensor model, interpolated linearly between the recorded steps. Only the ship rows that some
    slot is coupled to are recorded, so a batch without navigating targets records nothing and
    is computed exactly as before."""

    def __init__(self, scripted, coupled: np.ndarray, dt_min: float, n_steps: int):
        self.scripted = scripted
        self.dt_min = dt_min
        self.slots = np.nonzero(coupled >= 0)
        self.ships, self.source = np.unique(coupled[self.slots], return_inverse=True)
        s = self.ships.size
        self.pos = np.zeros((s, n_steps, 2))
        self.vel = np.zeros((s, n_steps, 2))
        self.k = -1

    @property
    def coupling(self) -> bool:
        return self.ships.size > 0

    def update(self, k: int, pos: np.ndarray, vel: np.ndarray, ended: np.ndarray) -> None:
        """pos, vel (N, 2): every row's position and velocity over ground at step k; ended (N,):
        the rows whose run had ended before step k (their state is frozen)."""
        if not self.coupling:
            return
        live = ~ended[self.ships]
        self.pos[live, k], self.vel[live, k] = pos[self.ships[live]], vel[self.ships[live]]
        self._sail_on(k, ~live)

    def sail_on(self, k: int) -> None:
        """Step k when every run of the batch has ended: each coupled ship sails on."""
        if self.coupling:
            self._sail_on(k, np.ones(self.ships.size, dtype=bool))

    def _sail_on(self, k: int, gone: np.ndarray) -> None:
        if gone.any():
            if k == 0:
                raise ValueError("a ship cannot have ended before the first step")
            self.vel[gone, k] = self.vel[gone, k - 1]
            self.pos[gone, k] = self.pos[gone, k - 1] + self.vel[gone, k - 1] * self.dt_min
        self.k = k

    def at(self, t_min: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        pos, vel = self.scripted.at(t_min)
        if not self.coupling:
            return pos, vel
        rows, slots = self.slots
        if np.ndim(t_min) == 0:
            pos[rows, slots], vel[rows, slots] = self.pos[self.source, self.k], self.vel[self.source, self.k]
            return pos, vel
        f = np.clip(np.asarray(t_min)[rows, slots] / self.dt_min, 0.0, float(self.k))
        i0 = np.floor(f).astype(np.intp)
        i1 = np.minimum(i0 + 1, self.k)
        w = (f - i0)[:, None]
        src = self.source
        pos[rows, slots] = (1.0 - w) * self.pos[src, i0] + w * self.pos[src, i1]
        vel[rows, slots] = (1.0 - w) * self.vel[src, i0] + w * self.vel[src, i1]
        return pos, vel
