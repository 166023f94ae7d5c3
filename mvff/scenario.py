"""Frozen scenario specifications: the model of a scenario (files: mvff.scenario_io).

A scenario file is data: it is validated against the pydantic models below and every error names
the file, the field, what was expected and what came (all errors of a file, `mvff.errors`). The
JSON Schema of the format is `scenario_json_schema()`; `mvff schema` prints it.

Strict about what it accepts:
- unknown keys, NaN or infinite numbers, negative speeds and impossible values are rejected;
- types are not converted: a number field takes a number, never a boolean or a numeric string
  (`speed_kn = "19.7"`, `duration_min = true`), an integer field takes an integer, never a float
  (`seed = -0.0`) - TOML is as strict here as JSON;
- every value lies in a stated plausible range (`PLAUSIBLE_*` below, with the reason for each),
  so no accepted value can make the simulation diverge into NaN verdicts;
- the number of time steps (`MAX_STEPS`) and state cells per run (`MAX_STATE_CELLS`) are bounded,
  so a tiny `dt_min` is an error with the limit, not an array that eats the machine's memory.

Waypoints: the own ship starts at (north_nm, east_nm) and follows the legs between consecutive
waypoints; the FIRST WAYPOINT IS THE START OF THE FIRST LEG, not the first place to sail to. A
ship that starts away from the first leg first joins it (track keeping steers onto the extended
line from waypoint 1 to waypoint 2), which with one or two waypoints behind the start can mean a
large turn. `start_leg_warnings` says when the start lies far from the first leg.

Frame and units in files: positions in nautical miles north and east of the scenario origin,
compass degrees (clockwise from north), knots, minutes.
"""

from __future__ import annotations

import hashlib
import json
from enum import Enum
from typing import Annotated, Any, Protocol

import numpy as np
from pydantic import BeforeValidator, Field, Strict, ValidationInfo, field_validator, model_validator

from mvff.errors import FieldsError
from mvff.fuzzy.rulebase import rule_base_names
from mvff.strict import StrictModel

SCENARIO_SCHEMA_VERSION = 1
SCENARIO_ID_PATTERN = r"^[a-z0-9][a-z0-9._-]{0,127}$"

# Plausibility bounds (why each: see the names' comments). Values outside are input errors.
# Positions: the farthest a ship at the speed bound sails in the longest scenario is
# 60 kn x 24 h = 1,440 nm; a flat local frame is meant for an encounter area, far smaller.
PLAUSIBLE_POSITION_NM = 2000.0
# Speeds: the fastest commercial high-speed craft make about 40-45 kn; 60 kn leaves room for
# fast patrol craft. Lee 2004's model ship is a 16 kn tanker.
PLAUSIBLE_SPEED_KN = 60.0
# Obstacles per scenario: encounters involve a handful; 1,000 already makes a slow report.
MAX_OBSTACLES = 1000
MAX_WAYPOINTS = 1000
# Time steps per run (duration_min / dt_min): 24 h at dt 0.03 min; more is a typo, not a test.
MAX_STEPS = 50_000
# Steps x (1 + obstacles) per run: each cell holds ~ a dozen float64 (~100 B), so 2e6 cells are
# ~200 MB for one run.
MAX_STATE_CELLS = 2_000_000
# Model parameters: between PARAMETER_RANGE_FACTOR times smaller and larger than the paper's
# value (Section 5 of the paper, mvff.ships.lee2004); outside, the model is no longer a ship.
PARAMETER_RANGE_FACTOR = 100.0
# Explicit RK4 on the linear damping terms is stable for rate x step < 2.78; the bound keeps
# every accepted time step well inside (the paper: 1.084 /min x 0.01 min = 0.011).
MAX_DAMPING_TIMES_STEP = 1.0
# Distance of the own ship's start from its first leg above which a warning is given.
START_OFF_LEG_WARN_NM = 1.0


def _integer_only(value: Any) -> Any:
    # numpy integers (from generators) are integers; bools and floats are not.
    if isinstance(value, np.integer):
        return int(value)
    return value


def _number_only(value: Any) -> Any:
    if isinstance(value, np.floating):
        return float(value)
    if isinstance(value, np.integer):
        return int(value)
    return value


Number = Annotated[float, BeforeValidator(_number_only), Strict()]
Integer = Annotated[int, BeforeValidator(_integer_only), Strict()]
Finite = Annotated[Number, Field(allow_inf_nan=False)]
Coordinate = Annotated[Number, Field(ge=-PLAUSIBLE_POSITION_NM, le=PLAUSIBLE_POSITION_NM, allow_inf_nan=False)]
NonNegative = Annotated[Number, Field(ge=0.0, allow_inf_nan=False)]
Positive = Annotated[Number, Field(gt=0.0, allow_inf_nan=False)]
CompassDeg = Annotated[Number, Field(ge=0.0, lt=360.0, allow_inf_nan=False)]
SpeedKn = Annotated[Number, Field(ge=0.0, le=PLAUSIBLE_SPEED_KN, allow_inf_nan=False)]
OwnSpeedKn = Annotated[Number, Field(gt=0.0, le=PLAUSIBLE_SPEED_KN, allow_inf_nan=False)]


def _around(paper_value: float, *, zero_ok: bool = False) -> Any:
    """A positive parameter within PARAMETER_RANGE_FACTOR of the paper's value."""
    low = 0.0 if zero_ok else paper_value / PARAMETER_RANGE_FACTOR
    return Annotated[Number, Field(ge=low, le=paper_value * PARAMETER_RANGE_FACTOR, allow_inf_nan=False)]


class Spec(StrictModel):
    """Base of every scenario model: immutable, strict about unknown keys and non-finite numbers."""


# The key of a validation context (`Scenario.model_validate(data, context={NAVIGATOR_CHECKS: ...})`)
# that carries the checks of the navigator fields; mvff.scenario_io passes the registry's.
NAVIGATOR_CHECKS = "navigator_checks"


class NavigatorChecks(Protocol):
    """Checks of `own_ship.navigator` a reader of scenarios supplies (the model imports no navigator)."""

    def check_kind(self, spec: str) -> None:
        """Raise ValueError (its text: what was expected) unless spec names a navigator."""

    def check_params(self, spec: str, params: dict[str, Any]) -> None:
        """Raise FieldsError unless params are valid for the navigator spec names."""


def navigator_checks(info: ValidationInfo) -> NavigatorChecks | None:
    context = info.context
    return context.get(NAVIGATOR_CHECKS) if isinstance(context, dict) else None


class NavigatorKind(str, Enum):
    """The names of the built-in navigators, for code that picks one of them (the baseline of
    the counterfactual, defaults). The schema is open: `NavigatorSpec.kind` takes any navigator
    spec the registry resolves (mvff.navigators.registry), these names among them."""

    MVFF = "mvff"
    TRACK_KEEPING = "track-keeping"
    VFF = "vff"
    SBMPC = "sbmpc"
    COLREGS = "colregs"


def _spec_text(value: Any) -> Any:
    # A NavigatorKind member is its name; anything else is validated as it came.
    return value.value if isinstance(value, NavigatorKind) else value


NavigatorName = Annotated[str, BeforeValidator(_spec_text), Strict(), Field(min_length=1, max_length=1000)]


class ControllerKind(str, Enum):
    P = "p"
    PID = "pid"


class ObstacleKind(str, Enum):
    STATIC = "static"
    MOVING = "moving"


class Point(Spec):
    north_nm: Coordinate
    east_nm: Coordinate


class RoutePoint(Spec):
    """A waypoint of a target's route; speed_kn is the speed on the leg that starts here."""

    north_nm: Coordinate
    east_nm: Coordinate
    speed_kn: SpeedKn | None = None


class Origin(Spec):
    """Geographic origin of the local frame (used for LocationFix and lat/lon import/export)."""

    lat_deg: Annotated[Number, Field(ge=-90.0, le=90.0, allow_inf_nan=False)] = 0.0
    lon_deg: Annotated[Number, Field(ge=-180.0, le=180.0, allow_inf_nan=False)] = 0.0


class ShipModelSpec(Spec):
    """Parameters of eq. (8) of the paper (mvff.ships.lee2004). Defaults are the paper's values.

    The thrust term S is not given here: it follows from the requested service speed (S = f u).
    Physical range: each parameter lies within PARAMETER_RANGE_FACTOR (100) of the paper's value
    (terms the paper sets to zero: 0 to 100 x the scale of their neighbours), the rudder within
    90 deg and turning at most 600 deg/min (10 deg/s; steering gear turns 2-3 deg/s), and the
    damping rates times the inner time step below MAX_DAMPING_TIMES_STEP (RK4 stability).
    """

    a_per_min: _around(1.084) = 1.084
    b_min: _around(0.62, zero_ok=True) = 0.62
    c_per_min: _around(3.553) = 3.553
    f_per_min: _around(0.86) = 0.86
    w_nm_per_rad2: _around(0.067, zero_ok=True) = 0.067
    g1_nm_per_min: Annotated[Number, Field(ge=-3.75, le=3.75, allow_inf_nan=False)] = -0.0375
    g2: Annotated[Number, Field(ge=0.0, le=100.0, allow_inf_nan=False)] = 0.0
    sway_damping_per_min: _around(0.86) | None = None
    rudder_limit_deg: Annotated[Number, Field(gt=0.0, le=90.0, allow_inf_nan=False)] = 35.0
    rudder_rate_limit_deg_per_min: Annotated[Number, Field(gt=0.0, le=600.0, allow_inf_nan=False)] = 120.0


class ControllerSpec(Spec):
    """Course-keeping controller. Gains are dimensionless (rudder rad per heading-error rad);
    ki_per_min and kd_min carry the time units of the integral and derivative terms."""

    kind: ControllerKind = ControllerKind.P
    kp: Annotated[Number, Field(gt=0.0, le=100.0, allow_inf_nan=False)] = 0.08
    ki_per_min: Annotated[Number, Field(ge=0.0, le=100.0, allow_inf_nan=False)] = 0.0
    kd_min: Annotated[Number, Field(ge=0.0, le=100.0, allow_inf_nan=False)] = 0.0
    inner_steps: Annotated[Integer, Field(ge=1, le=100)] = 10


class NavigatorSpec(Spec):
    """The navigator and its parameters.

    kind: the navigator spec, resolved by mvff.navigators.registry: a registered name (`mvff`,
    `track-keeping`, `vff`, `sbmpc` or a plugin's entry point), `package.module:Class` or
    `path/to/file.py:Class`. params: the `[own_ship.navigator.params]` table, validated by that
    navigator's `Params` model (unknown keys are errors). The other fields are the route-following
    and region parameters the built-ins share, so `--navigator` can swap the kind while they stay
    as written (a swap drops `params`, which belong to the navigator they were written for).
    """

    kind: NavigatorName = NavigatorKind.MVFF.value
    mode_number: Annotated[Number, Field(ge=0.0, le=1000.0, allow_inf_nan=False)] = 1.0
    mode_max: Annotated[Number, Field(gt=0.0, le=1000.0, allow_inf_nan=False)] = 10.0
    safe_region_width_nm: Annotated[Number, Field(gt=0.0, le=PLAUSIBLE_POSITION_NM, allow_inf_nan=False)] = 10.0
    danger_region_width_nm: Annotated[Number, Field(gt=0.0, le=PLAUSIBLE_POSITION_NM, allow_inf_nan=False)] = 5.0
    ca_radius_nm: Annotated[Number, Field(gt=0.0, le=PLAUSIBLE_POSITION_NM, allow_inf_nan=False)] = 4.0
    acceptance_radius_nm: Annotated[Number, Field(gt=0.0, le=PLAUSIBLE_POSITION_NM, allow_inf_nan=False)] = 0.5
    vff_attraction: Annotated[Number, Field(gt=0.0, le=1e6, allow_inf_nan=False)] = 1.0
    vff_repulsion: Annotated[Number, Field(gt=0.0, le=1e6, allow_inf_nan=False)] = 1.0
    # The fuzzy rule base of MVFF (and of its track keeping) by name, one of the packaged
    # reconstructions (mvff/data/rule_bases/); None = the default one.
    rule_base: str | None = None
    params: dict[str, Any] = {}

    @field_validator("kind")
    @classmethod
    def _known_navigator(cls, spec: str, info: ValidationInfo) -> str:
        # The model resolves no navigator: the checks come with the validation context
        # (mvff.scenario_io passes the registry's); without them only the field's type is checked.
        checks = navigator_checks(info)
        if checks is not None:
            checks.check_kind(spec)
        return spec

    @field_validator("params")
    @classmethod
    def _params_of_the_navigator(cls, params: dict[str, Any], info: ValidationInfo) -> dict[str, Any]:
        checks = navigator_checks(info)
        spec = info.data.get("kind")
        if checks is None or spec is None:   # no checks, or the kind itself was wrong: that is the error
            return params
        checks.check_params(spec, params)
        return params

    @field_validator("rule_base")
    @classmethod
    def _known_rule_base(cls, name: str | None) -> str | None:
        if name is not None and name not in rule_base_names():
            raise ValueError(f"unknown rule base {name!r}, expected one of {list(rule_base_names())}")
        return name

    def with_rule_base(self, name: str | None) -> "NavigatorSpec":
        return self.model_copy(update={"rule_base": self._known_rule_base(name)})

    @model_validator(mode="after")
    def _mode_in_range(self) -> "NavigatorSpec":
        if self.mode_number > self.mode_max:
            raise FieldsError(
                ("mode_number", "mode_max"), f"mode_number must lie in [0, mode_max={self.mode_max}], got {self.mode_number}"
            )
        return self


# Ship size. The longest ships afloat are about 400 m long and 62 m wide; the bounds leave room.
PLAUSIBLE_LENGTH_M = 500.0
PLAUSIBLE_BEAM_M = 100.0
# Optional fields added after schema version 1 that are left out of `canonical_json` when
# absent, so the content hashes and run ids of scenarios without them do not change.
OPTIONAL_REALISM_KEYS = ("length_m", "beam_m", "environment", "sensors", "navigator", "model",
                         "controller", "view_of")
# The id the own ship carries as a target in the scenario as seen from a navigating target
# (mvff.sim.traffic); no obstacle of a scenario with navigating targets may use it.
OWN_SHIP_ID = "own-ship"


class HullSize(Spec):
    """Optional length and beam of a ship (metres), as trafficgen's `static.dimensions` gives
    them. Both or neither; without them a collision rule that needs a hull uses the oracle
    profile's assumed size (harness.oracles.collision)."""

    length_m: Annotated[Number, Field(gt=0.0, le=PLAUSIBLE_LENGTH_M, allow_inf_nan=False)] | None = None
    beam_m: Annotated[Number, Field(gt=0.0, le=PLAUSIBLE_BEAM_M, allow_inf_nan=False)] | None = None

    @model_validator(mode="after")
    def _both_or_neither(self) -> "HullSize":
        if (self.length_m is None) != (self.beam_m is None):
            raise FieldsError(("length_m", "beam_m"), "give both length_m and beam_m, or neither")
        if self.length_m is not None and self.beam_m > self.length_m:
            raise FieldsError(("length_m", "beam_m"), f"beam_m ({self.beam_m}) must not exceed length_m ({self.length_m})")
        return self


class OwnShipSpec(HullSize):
    """The own ship: start position, heading and service speed, and its route. The first
    waypoint is the start of the first leg (see the module's docstring), not a goal."""

    north_nm: Coordinate
    east_nm: Coordinate
    heading_deg: CompassDeg
    speed_kn: OwnSpeedKn
    waypoints: Annotated[list[Point], Field(
        min_length=1, max_length=MAX_WAYPOINTS,
        description="The route. The first waypoint is the START of the first leg (waypoint 1 -> 2), "
                    "not the first place to sail to: a ship starting off that leg first turns to join "
                    "its extension. Put the start on the first leg, or make it the first waypoint; a "
                    f"start more than {START_OFF_LEG_WARN_NM:g} nm off the first leg gives a warning.")]
    model: ShipModelSpec = ShipModelSpec()
    controller: ControllerSpec = ControllerSpec()
    navigator: NavigatorSpec = NavigatorSpec()


class ObstacleSpec(HullSize):
    """A static obstacle, or a moving one with a constant course and speed, or a moving one that
    follows a route of waypoints (the first route point is its start).

    A moving obstacle with a `navigator` is a ship that navigates: the simulator steps it like
    own ship (mvff.sim.traffic), with that navigator, the ship model `model` and the controller
    `controller` (the defaults when absent; the controller's inner_steps must be own ship's),
    from its start position, heading its course (or its route's first leg) at its speed (or the
    first leg's) as service speed, following its route, or straight on along its course when it
    has none. Without a navigator it moves as scripted and never reacts."""

    id: Annotated[str, Field(min_length=1, max_length=64)]
    kind: ObstacleKind
    north_nm: Coordinate | None = None
    east_nm: Coordinate | None = None
    course_deg: CompassDeg | None = None
    speed_kn: SpeedKn | None = None
    route: Annotated[list[RoutePoint], Field(max_length=MAX_WAYPOINTS)] | None = None
    navigator: NavigatorSpec | None = None
    model: ShipModelSpec | None = None
    controller: ControllerSpec | None = None

    @model_validator(mode="after")
    def _navigates(self) -> "ObstacleSpec":
        if self.navigator is None:
            if self.model is not None or self.controller is not None:
                raise FieldsError(("model", "controller", "navigator"),
                                  "model and controller belong to a navigating obstacle: give it a navigator, or omit them")
            return self
        if self.kind is not ObstacleKind.MOVING:
            raise FieldsError(("kind", "navigator"), "only a moving obstacle can navigate (kind = \"moving\")")
        first = self.route[0].speed_kn if self.route else None
        speed = first if first is not None else self.speed_kn
        if not speed:
            raise FieldsError(("speed_kn", "navigator"),
                              f"a navigating obstacle needs a service speed above 0 kn (its speed_kn, or its route's "
                              f"first leg's), got {speed}")
        return self

    @model_validator(mode="after")
    def _consistent(self) -> "ObstacleSpec":
        if self.route is not None:
            if self.kind is not ObstacleKind.MOVING:
                raise FieldsError(("kind", "route"), "only a moving obstacle can have a route")
            if len(self.route) < 2:
                raise FieldsError(("route",), "a route needs at least two points")
            if any(p.speed_kn is None for p in self.route[:-1]) and self.speed_kn is None:
                raise FieldsError(("speed_kn", "route.*.speed_kn"), "a route needs speed_kn on the obstacle or on every leg")
            if self.north_nm is not None or self.east_nm is not None or self.course_deg is not None:
                raise FieldsError(("route", "north_nm", "east_nm", "course_deg"), "a routed obstacle starts at its first route point: omit north_nm, east_nm, course_deg")
            return self
        if self.north_nm is None or self.east_nm is None:
            raise FieldsError(("north_nm", "east_nm"), "north_nm and east_nm are required (a target without position)")
        if self.kind is ObstacleKind.MOVING:
            if self.course_deg is None or self.speed_kn is None:
                raise FieldsError(("course_deg", "speed_kn"), "a moving obstacle needs course_deg and speed_kn")
        elif self.course_deg is not None or (self.speed_kn or 0.0) != 0.0:
            raise FieldsError(("course_deg", "speed_kn"), "a static obstacle has no course_deg and no speed_kn")
        return self


# Environment. The strongest tidal streams run at 10-20 kn in a few narrows (Saltstraumen,
# Moskstraumen); 15 kn bounds any sea area a COLREG encounter is tested in. Wind drift (leeway)
# is a few per cent of the wind speed: 5 kn is a hurricane on a high-sided ship.
PLAUSIBLE_CURRENT_KN = 15.0
PLAUSIBLE_WIND_DRIFT_KN = 5.0
MAX_BREAKPOINTS = 1000


CurrentKn = Annotated[Number, Field(ge=0.0, le=PLAUSIBLE_CURRENT_KN, allow_inf_nan=False)]
WindDriftKn = Annotated[Number, Field(ge=0.0, le=PLAUSIBLE_WIND_DRIFT_KN, allow_inf_nan=False)]
BreakpointTime = Annotated[Number, Field(ge=0.0, le=24 * 60.0, allow_inf_nan=False)]


class _Flow(Spec):
    """A uniform flow: the compass direction it flows TOWARD (set_deg) and its speed (drift_kn),
    either constant or given at breakpoints (t_min, set_deg, drift_kn), between which its north
    and east components are interpolated linearly (held before the first and after the last), so
    a set that reverses passes through slack water as a tide does."""

    @model_validator(mode="after")
    def _one_form(self):
        constant = self.set_deg is not None or self.drift_kn is not None
        if constant and self.breakpoints is not None:
            raise FieldsError(("set_deg", "drift_kn", "breakpoints"),
                              "give set_deg and drift_kn, or breakpoints, not both")
        if self.breakpoints is None and (self.set_deg is None or self.drift_kn is None):
            raise FieldsError(("set_deg", "drift_kn"), "a constant flow needs both set_deg and drift_kn")
        if self.breakpoints is not None:
            times = [p.t_min for p in self.breakpoints]
            if any(b <= a for a, b in zip(times, times[1:])):
                raise FieldsError(("breakpoints.*.t_min",), f"breakpoint times must increase strictly, got {times[:10]}")
        return self


class CurrentPoint(Spec):
    t_min: BreakpointTime
    set_deg: CompassDeg
    drift_kn: CurrentKn


class CurrentSpec(_Flow):
    __doc__ = "The current. " + _Flow.__doc__
    set_deg: CompassDeg | None = None
    drift_kn: CurrentKn | None = None
    breakpoints: Annotated[list[CurrentPoint], Field(min_length=1, max_length=MAX_BREAKPOINTS)] | None = None


class WindDriftPoint(Spec):
    t_min: BreakpointTime
    set_deg: CompassDeg
    drift_kn: WindDriftKn


class WindDriftSpec(_Flow):
    __doc__ = "The wind drift (the leeway the wind gives the ship). " + _Flow.__doc__
    set_deg: CompassDeg | None = None
    drift_kn: WindDriftKn | None = None
    breakpoints: Annotated[list[WindDriftPoint], Field(min_length=1, max_length=MAX_BREAKPOINTS)] | None = None


class EnvironmentSpec(Spec):
    """Current and wind drift over the scenario's area (mvff.world.environment). They move own
    ship: its velocity over ground is its velocity through the water plus both. Scripted targets
    move as scripted, over ground (trafficgen's sog/cog are over ground), whatever the
    environment; targets that navigate are ships in the same water and drift like own ship."""

    current: CurrentSpec | None = None
    wind_drift: WindDriftSpec | None = None


class SensorSpec(Spec):
    """How own ship's navigator sees the targets (mvff.world.sensors); the oracles judge the true
    states. Each target is reported every update_interval_s (AIS: 2-10 s under way; None = at
    every guidance step), each report taken latency_s before it arrives, lost with probability
    dropout_probability, with Gaussian noise on position (per axis), course and speed; targets
    beyond detection_range_nm (true range now; None = no limit) are not seen. The navigator sees
    the latest report it has, as reported (not extrapolated). Noise, dropouts and report phases
    are drawn from the scenario's seed and id, so a run repeats whatever batch it is in."""

    position_sigma_nm: Annotated[Number, Field(ge=0.0, le=1.0, allow_inf_nan=False)] = 0.0
    course_sigma_deg: Annotated[Number, Field(ge=0.0, le=45.0, allow_inf_nan=False)] = 0.0
    speed_sigma_kn: Annotated[Number, Field(ge=0.0, le=10.0, allow_inf_nan=False)] = 0.0
    update_interval_s: Annotated[Number, Field(gt=0.0, le=600.0, allow_inf_nan=False)] | None = None
    latency_s: Annotated[Number, Field(ge=0.0, le=600.0, allow_inf_nan=False)] = 0.0
    dropout_probability: Annotated[Number, Field(ge=0.0, le=0.9, allow_inf_nan=False)] = 0.0
    detection_range_nm: Annotated[Number, Field(gt=0.0, le=PLAUSIBLE_POSITION_NM, allow_inf_nan=False)] | None = None


class ViewOf(Spec):
    """Which ship of which scenario a scenario is the view of (mvff.sim.traffic): set by the
    simulator on the scenario as seen from a navigating target, whose own ship is that target.
    It is provenance: a file holding it runs as an ordinary scenario."""

    scenario_id: Annotated[str, Field(pattern=SCENARIO_ID_PATTERN)]
    ship_id: Annotated[str, Field(min_length=1, max_length=64)]


class Scenario(Spec):
    """One scenario: own ship, its route and navigator, the obstacles, duration and time step."""

    schema_version: Annotated[Integer, Field(ge=1, le=SCENARIO_SCHEMA_VERSION)] = SCENARIO_SCHEMA_VERSION
    id: Annotated[str, Field(pattern=SCENARIO_ID_PATTERN)]
    title: Annotated[str, Field(max_length=1000)] = ""
    description: Annotated[str, Field(max_length=100_000)] = ""
    duration_min: Annotated[Number, Field(gt=0.0, le=24 * 60.0, allow_inf_nan=False)]
    dt_min: Annotated[Number, Field(gt=0.0, le=5.0, allow_inf_nan=False)] = 0.1
    # Stored as a signed 64-bit integer (Parquet), so bounded by its largest value.
    seed: Annotated[Integer, Field(ge=0, le=2**63 - 1)] = 0
    origin: Origin = Origin()
    own_ship: OwnShipSpec
    obstacles: Annotated[list[ObstacleSpec], Field(max_length=MAX_OBSTACLES)] = []
    environment: EnvironmentSpec | None = None
    sensors: SensorSpec | None = None
    view_of: ViewOf | None = None

    @model_validator(mode="after")
    def _navigating_obstacles(self) -> "Scenario":
        ships = [(j, o) for j, o in enumerate(self.obstacles) if o.navigator is not None]
        if not ships:
            return self
        inner = self.own_ship.controller.inner_steps
        for j, o in ships:
            # In a view (mvff.sim.traffic) the target of that id is the viewed scenario's own ship.
            if o.id == OWN_SHIP_ID and self.view_of is None:
                raise FieldsError((f"obstacles.{j}.id",), f"the obstacle id {OWN_SHIP_ID!r} is own ship's in a "
                                  "scenario with navigating obstacles; choose another id")
            if o.controller is not None and o.controller.inner_steps != inner:
                raise FieldsError((f"obstacles.{j}.controller.inner_steps", "own_ship.controller.inner_steps"),
                                  f"a navigating obstacle's controller.inner_steps must be own ship's ({inner}), "
                                  f"got {o.controller.inner_steps}")
            model, inner_dt = o.model or ShipModelSpec(), self.dt_min / inner
            for name in ("a_per_min", "f_per_min", "sway_damping_per_min"):
                rate = getattr(model, name)
                if rate is not None and rate * inner_dt > MAX_DAMPING_TIMES_STEP:
                    raise FieldsError((f"obstacles.{j}.model.{name}", "dt_min"),
                                      f"obstacles.{j}.model.{name} x inner time step = {rate * inner_dt:.3g}; at most "
                                      f"{MAX_DAMPING_TIMES_STEP} for a stable integration (lower dt_min)")
        return self

    @model_validator(mode="after")
    def _consistent(self) -> "Scenario":
        if self.dt_min > self.duration_min:
            raise FieldsError(("dt_min", "duration_min"), f"dt_min ({self.dt_min}) exceeds duration_min ({self.duration_min})")
        steps = self.duration_min / self.dt_min
        if steps > MAX_STEPS:
            raise FieldsError(("duration_min", "dt_min"), f"duration_min / dt_min = {steps:.10g} time steps; at most {MAX_STEPS} "
                             f"are allowed (raise dt_min or shorten duration_min)")
        # Every navigating target is one more run of the batch that observes, and records, all
        # the other ships: its rows, observations and traffic arrays grow with both counts.
        navigating = sum(ob.navigator is not None for ob in self.obstacles)
        cells = steps * (1 + len(self.obstacles)) * (1 + navigating)
        if cells > MAX_STATE_CELLS:
            raise FieldsError(("duration_min", "dt_min", "obstacles"),
                              f"time steps x (1 + obstacles) x (1 + navigating obstacles) = {steps:.10g} x "
                              f"{1 + len(self.obstacles)} x {1 + navigating} = {cells:.10g}; at most {MAX_STATE_CELLS} "
                              f"are allowed per scenario (raise dt_min, shorten duration_min or split the obstacles)")
        model, inner_dt = self.own_ship.model, self.dt_min / self.own_ship.controller.inner_steps
        for name in ("a_per_min", "f_per_min", "sway_damping_per_min"):
            rate = getattr(model, name)
            if rate is not None and rate * inner_dt > MAX_DAMPING_TIMES_STEP:
                raise FieldsError(
                    (f"own_ship.model.{name}", "dt_min", "own_ship.controller.inner_steps"), f"own_ship.model.{name} x inner time step (dt_min / controller.inner_steps) = "
                    f"{rate * inner_dt:.3g}; at most {MAX_DAMPING_TIMES_STEP} for a stable integration "
                    f"(lower dt_min or raise inner_steps)")
        ids = [o.id for o in self.obstacles]
        if len(set(ids)) != len(ids):
            dup = sorted({i for i in ids if ids.count(i) > 1})
            raise FieldsError(("obstacles.*.id",), f"obstacle ids must be unique; repeated: {dup[:10]}")
        return self

    def with_navigator(self, kind: NavigatorKind | str) -> "Scenario":
        """The same scenario steered by another navigator (shared parameters kept; `params` kept
        only when the navigator stays the same). The spec is not checked here:
        `mvff.scenario_io.with_navigator` checks it first (NavigatorLoadError)."""
        spec = _spec_text(kind)
        old = self.own_ship.navigator
        nav = old.model_copy(update={"kind": spec, "params": old.params if spec == old.kind else {}})
        own = self.own_ship.model_copy(update={"navigator": nav})
        return self.model_copy(update={"own_ship": own})

    def with_rule_base(self, name: str | None) -> "Scenario":
        """The same scenario with its navigator on another rule base (None = the default)."""
        own = self.own_ship.model_copy(update={"navigator": self.own_ship.navigator.with_rule_base(name)})
        return self.model_copy(update={"own_ship": own})

    def canonical_json(self) -> str:
        """A canonical serialisation: the basis of content hashes and of run identity.

        A navigator on the default rule base (rule_base None) and with an empty params table
        serialises as before the fields existed, so content hashes of existing scenarios stay;
        the rule base's own hash and the navigator's name, version and params hash are part of
        every run id (harness.pipeline.run_id)."""
        data = self.model_dump(mode="json")
        navigator = data["own_ship"]["navigator"]
        if navigator["rule_base"] is None:
            del navigator["rule_base"]
        if not navigator["params"]:
            del navigator["params"]
        # Likewise the realism fields (ship size, environment, sensors) when absent.
        for table in (data, data["own_ship"], *data["obstacles"]):
            for key in OPTIONAL_REALISM_KEYS:
                if key in table and table[key] is None:
                    del table[key]
        return json.dumps(data, sort_keys=True, separators=(",", ":"))

    def content_hash(self) -> str:
        return hashlib.sha256(self.canonical_json().encode()).hexdigest()[:16]
