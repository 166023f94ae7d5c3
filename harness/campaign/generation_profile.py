"""Generation profiles: what a campaign generates, read from a TOML file (`mvff campaign
--generation FILE`) and validated like a scenario file (unknown keys, wrong types, empty or
reversed ranges are errors naming the file and the field).

    types = ["head-on", "crossing-give-way"]     # encounter kinds (default: all of them)

    [ranges]                                      # harness.encounters.GenerationConfig
    own_speed_kn = [10.0, 20.0]
    tcpa_min = [12.0, 30.0]
    dcpa_max_nm = 0.5

    [realism.current]                             # a uniform current (mvff.world.environment)
    probability = 1.0                             # share of the encounters that get one
    set_deg = [0.0, 360.0]
    drift_kn = [0.5, 2.0]

    [realism.wind_drift]                          # the same keys as current
    [realism.sensors]                             # mvff.world.sensors; each key a range
    [realism.ship_size]                           # length_m range and beam as a share of it

    [realism.reactive]                            # moving targets that navigate (mvff.sim.traffic)
    probability = 0.5                             # chance that each moving target navigates
    navigator = "own-ship"                        # own ship's navigator, or a spec: "sbmpc", or a
                                                  # table [realism.reactive.navigator] kind = ...

Every range [lo, hi] is drawn uniformly (lo = hi fixes the value). The realism of encounter k
of a campaign with seed s is drawn from its own generator `np.random.default_rng([s, k,
REALISM_STREAM])`, apart from the encounter's geometry (`harness.campaign.generate`), so the
same encounters come with and without realism, and realism is deterministic for any count,
chunking, worker count or backend. Each factor draws from its own generator split off that one
(one split per factor, whether the profile has it or not), so adding or changing one factor never
moves another's draws.

Reactive targets: every target slot of the encounter draws one number; a moving target (speed
above 0 kn) whose number is below `probability` navigates, steered by `navigator`. "own-ship"
(the default) gives it own ship's navigator spec, whatever that is in the unit being generated,
so in a campaign of several navigators each meets copies of itself; a spec string or a table
gives every navigating target that navigator. It sails straight on along its generated course at
its generated speed (its service speed), with the default ship model and controller, and the
simulator steps it like own ship (`ObstacleSpec.navigator`).

A scenario that gets realism fields gets an id whose hash covers them (`gen-<label>-<12 hex>`),
so ids never name two different encounters; "own-ship" enters the hash unresolved, so like the
plain scenario's id it leaves the navigator under test to the run id.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import numpy as np
from pydantic import BeforeValidator, Field, field_validator, model_serializer, model_validator

from harness.campaign.generate import ALL_KINDS, parse_kinds
from harness.encounters import GenerationConfig
from harness.encounters.realism import OWN_SHIP_NAVIGATOR, with_realism
from mvff.errors import FieldsError, InputError, parse_toml, read_input_bytes, validate_model
from mvff.scenario import (PLAUSIBLE_BEAM_M, PLAUSIBLE_CURRENT_KN, PLAUSIBLE_LENGTH_M, PLAUSIBLE_WIND_DRIFT_KN,
                           NavigatorSpec, Number)
from mvff.scenario_io import SCENARIO_CONTEXT
from mvff.strict import StrictModel

# The third seed word of the realism generator (the encounter's own is [seed, k]).
REALISM_STREAM = 14
# Rounding of drawn values, so generated scenario files stay readable.
_DECIMALS = 3


class _Strict(StrictModel):
    """Profile tables: immutable, no unknown key, no NaN (mvff.strict)."""


def _range(lo: float, hi: float):
    """A [lo, hi] pair within [lo, hi] bounds, lo <= hi."""
    value = Annotated[Number, Field(ge=lo, le=hi, allow_inf_nan=False)]
    return Annotated[tuple[value, value], Field()]


class _Ranged(_Strict):
    @model_validator(mode="after")
    def _ordered(self):
        for name in type(self).model_fields:
            value = getattr(self, name)
            if isinstance(value, tuple) and len(value) == 2 and value[0] > value[1]:
                raise FieldsError((name,), f"a range [lo, hi] with lo <= hi, got {list(value)}")
        return self


Probability = Annotated[Number, Field(ge=0.0, le=1.0, allow_inf_nan=False)]


class CurrentRealism(_Ranged):
    """A constant uniform current with a drawn set and drift."""

    probability: Probability = 1.0
    set_deg: _range(0.0, 360.0) = (0.0, 360.0)
    drift_kn: _range(0.0, PLAUSIBLE_CURRENT_KN)


class WindDriftRealism(_Ranged):
    """A constant wind drift (leeway) with a drawn direction and speed."""

    probability: Probability = 1.0
    set_deg: _range(0.0, 360.0) = (0.0, 360.0)
    drift_kn: _range(0.0, PLAUSIBLE_WIND_DRIFT_KN)


class SensorRealism(_Ranged):
    """Sensor parameters, each drawn from its range (omitted: the SensorSpec default)."""

    probability: Probability = 1.0
    position_sigma_nm: _range(0.0, 1.0) | None = None
    course_sigma_deg: _range(0.0, 45.0) | None = None
    speed_sigma_kn: _range(0.0, 10.0) | None = None
    update_interval_s: _range(0.1, 600.0) | None = None
    latency_s: _range(0.0, 600.0) | None = None
    dropout_probability: _range(0.0, 0.9) | None = None
    detection_range_nm: _range(0.1, 2000.0) | None = None


class ShipSizeRealism(_Ranged):
    """Length of own ship and of every target, and beam as a share of the length."""

    probability: Probability = 1.0
    length_m: _range(1.0, PLAUSIBLE_LENGTH_M)
    beam_fraction: _range(0.05, 1.0) = (0.12, 0.18)

    @model_validator(mode="after")
    def _beam_within_bounds(self) -> "ShipSizeRealism":
        if self.length_m[1] * self.beam_fraction[1] > PLAUSIBLE_BEAM_M:
            raise FieldsError(("length_m", "beam_fraction"),
                              f"a largest beam (length x fraction) of at most {PLAUSIBLE_BEAM_M} m, got "
                              f"{self.length_m[1] * self.beam_fraction[1]:g}")
        return self


def _navigator_shorthand(value: Any) -> Any:
    # "own-ship" is the absence of a given spec; any other string is a spec's kind.
    if value == OWN_SHIP_NAVIGATOR:
        return None
    return {"kind": value} if isinstance(value, str) else value


class ReactiveRealism(_Strict):
    """Moving targets that navigate: each with this probability, steered by `navigator`
    ("own-ship", the default: own ship's navigator spec; or a spec string or table)."""

    probability: Probability = 1.0
    navigator: Annotated[NavigatorSpec | None, BeforeValidator(_navigator_shorthand)] = Field(
        default=None, description=f'"{OWN_SHIP_NAVIGATOR}" (own ship\'s navigator), a navigator spec string '
                                  "or a navigator table")

    def navigator_fields(self) -> str | dict[str, Any]:
        """What a navigating target gets: the own-ship marker, or the given spec as a table."""
        if self.navigator is None:
            return OWN_SHIP_NAVIGATOR
        return self.navigator.model_dump(mode="json", exclude_none=True)


class Realism(_Strict):
    current: CurrentRealism | None = None
    wind_drift: WindDriftRealism | None = None
    sensors: SensorRealism | None = None
    ship_size: ShipSizeRealism | None = None
    reactive: ReactiveRealism | None = None

    def is_empty(self) -> bool:
        return all(getattr(self, name) is None for name in type(self).model_fields)

    @model_serializer(mode="wrap")
    def _absent_reactive_left_out(self, handler):
        # Campaign names hash this dump: a profile without reactive targets keeps the name it
        # had before the factor existed, so its stored campaigns resume under it.
        data = handler(self)
        if self.reactive is None:
            data.pop("reactive", None)
        return data


class Ranges(_Strict):
    """The geometry ranges of `GenerationConfig` (its defaults where omitted)."""

    min_range_nm: Annotated[Number, Field(gt=0.0, lt=100.0)] | None = None
    own_speed_kn: tuple[Annotated[Number, Field(gt=0.0)], Annotated[Number, Field(gt=0.0)]] | None = None
    tcpa_min: tuple[Annotated[Number, Field(gt=0.0)], Annotated[Number, Field(gt=0.0)]] | None = None
    dcpa_max_nm: Annotated[Number, Field(ge=0.0)] | None = None
    max_tcpa_min: Annotated[Number, Field(gt=0.0)] | None = None


class GenerationProfile(_Strict):
    """A generation profile file (see the module docstring)."""

    description: str = ""
    types: Annotated[list[str], Field(min_length=1)] | None = None
    ranges: Ranges = Ranges()
    realism: Realism = Realism()

    @field_validator("types")
    @classmethod
    def _known_types(cls, types: list[str] | None) -> list[str] | None:
        if types is None:
            return None
        bad = [t for t in types if t not in ALL_KINDS]
        if bad or len(set(types)) != len(types):
            raise ValueError(f"distinct encounter kinds among {list(ALL_KINDS)}, got {types}")
        return types

    def kinds(self) -> tuple[str, ...]:
        return ALL_KINDS if self.types is None else tuple(self.types)

    def generation_config(self, source: str) -> GenerationConfig:
        """The GenerationConfig of `ranges`; its own checks become errors naming the file."""
        given = {k: v for k, v in self.ranges.model_dump().items() if v is not None}
        try:
            return GenerationConfig(**{k: tuple(v) if isinstance(v, (list, tuple)) else v for k, v in given.items()})
        except InputError as exc:
            raise InputError(source, f"ranges.{exc.field}", exc.expected, exc.got) from None


def load_generation_profile(path: str | Path) -> GenerationProfile:
    """Read and validate a generation profile TOML file; InputError names the file and field."""
    source = str(path)
    raw = read_input_bytes(path, "a generation profile (TOML)")
    profile = validate_model(GenerationProfile, parse_toml(raw, source), source, SCENARIO_CONTEXT)
    profile.generation_config(source)   # the geometry checks, now, with the file's name
    return profile


def narrow_kinds(kinds: tuple[str, ...], types_option: str | None, source: str = "--types") -> tuple[str, ...]:
    """The kinds of `--types a,b` (comma-separated), which must be among `kinds`."""
    if types_option is None:
        return kinds
    asked = tuple(t.strip() for t in types_option.split(","))
    bad = [t for t in asked if t not in kinds]
    if bad or not asked or len(set(asked)) != len(asked):
        raise InputError(source, "types", f"distinct kinds among {list(kinds)}, comma-separated", types_option)
    return parse_kinds(asked)


# ------------------------------------------------------------------------------ drawing


def _draw(rng: np.random.Generator, pair: tuple[float, float]) -> float:
    lo, hi = pair
    return round(float(lo + (hi - lo) * rng.random()), _DECIMALS) if hi > lo else float(lo)


def _flow(rng: np.random.Generator, spec) -> dict[str, float] | None:
    if spec is None or rng.random() >= spec.probability:
        return None
    return {"set_deg": _draw(rng, spec.set_deg) % 360.0, "drift_kn": _draw(rng, spec.drift_kn)}


def realism_fields(realism: Realism, seed: int, k: int, n_targets: int) -> dict[str, Any]:
    """The realism fields drawn for encounter k of the campaign with `seed`: top-level
    `environment` / `sensors`, `sizes` (own ship first, then each target) and `navigating` (per
    target: the navigator it gets if it moves, or None; `with_realism` applies it to the moving
    ones)."""
    rng = np.random.default_rng([int(seed), int(k), REALISM_STREAM])
    out: dict[str, Any] = {}
    # Each factor draws a fixed number of values, present or not, so one factor's settings never
    # shift another's draws.
    env = {}
    for name in ("current", "wind_drift"):
        sub = np.random.default_rng(rng.integers(2**63))
        flow = _flow(sub, getattr(realism, name))
        if flow is not None:
            env[name] = flow
    if env:
        out["environment"] = env
    sub = np.random.default_rng(rng.integers(2**63))
    spec = realism.sensors
    if spec is not None and sub.random() < spec.probability:
        sensors = {}
        for name in SensorRealism.model_fields:
            value = getattr(spec, name)
            if name != "probability" and value is not None:
                sensors[name] = _draw(sub, value)
        out["sensors"] = sensors
    sub = np.random.default_rng(rng.integers(2**63))
    size = realism.ship_size
    if size is not None and sub.random() < size.probability:
        sizes = []
        for _ in range(1 + n_targets):
            length = _draw(sub, size.length_m)
            sizes.append((length, round(length * _draw(sub, size.beam_fraction), 1) or 0.1))
        out["sizes"] = sizes
    sub = np.random.default_rng(rng.integers(2**63))
    reactive = realism.reactive
    if reactive is not None:
        draws = sub.random(n_targets)
        fields = reactive.navigator_fields()
        navigating = [{"navigator": fields} if u < reactive.probability else None for u in draws]
        if any(n is not None for n in navigating):
            out["navigating"] = navigating
    return out


__all__ = ["OWN_SHIP_NAVIGATOR", "GenerationProfile", "ReactiveRealism", "Realism", "load_generation_profile",
           "narrow_kinds", "realism_fields", "with_realism"]
