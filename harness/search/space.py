"""The encounter parameters an adaptive search varies, and the encounter a set of them builds.

One trial is one encounter. Its parameters are those the random generator
(`harness.campaign.generate`) draws, on the same grids and inside the same ranges, so a
searched encounter is one the random campaign could have drawn and every guarantee of
`harness.encounters.construct` (the intended type holds at the start) still holds:

- `kind`: one of the searched kinds (an encounter type, `static`, or `multi`);
- `own_speed_kn`, `own_heading_deg`;
- `n_targets` (multi only, MULTI_MIN_TARGETS..MULTI_MAX_TARGETS) and each target's type (multi);
- per target `t<i>.rel_course` and `t<i>.speed_ratio` (0..1 across the type's range: the
  ranges differ by type and the speed-ratio range by own speed, so a search model sees one
  unit interval whatever the type), `t<i>.tcpa_min` and `t<i>.dcpa_nm` (signed).

The initial relative bearing is not a free parameter: of bearing, relative course, speed ratio,
TCPA and DCPA only four are independent (construct.py), and the generator derives the bearing.
The search reaches every bearing the generator reaches, through the other four; the failure
maps plot the derived bearing.

Realism: when a generation profile gives a current or a wind drift, its set (deg) and drift
(kn) are searched inside the profile's ranges (present in every trial); the profile's other
factors (sensors, ship size, reactive targets) are drawn per trial from (seed, trial number)
as a campaign draws them per encounter (`realism_fields`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from harness.campaign.generate import MULTI_KIND, MULTI_MAX_TARGETS, MULTI_MIN_TARGETS
from harness.encounters import (
    GENERATED_TYPES,
    TYPE_RANGES,
    Encounter,
    EncounterType,
    GenerationConfig,
    construct_target,
)
from harness.encounters.construct import speed_ratio_range
from mvff.errors import InputError

__all__ = ["FLOW_FACTORS", "ParameterSpace", "TrialParams", "encounter_of", "grid_value"]

SOURCE = "mvff search"
# Realism factors whose set and drift are searched when a profile gives them.
FLOW_FACTORS = ("current", "wind_drift")


def grid_value(u: float, lo: float, hi: float, per_unit: int) -> float:
    """The point of the 1/per_unit grid inside [lo, hi] nearest lo + u (hi - lo), u in [0, 1]
    (the generator's grids: 0.1 deg, 0.01 speed ratio)."""
    lo_i, hi_i = math.ceil(lo * per_unit - 1e-9), math.floor(hi * per_unit + 1e-9)
    return int(lo_i + round(min(max(u, 0.0), 1.0) * (hi_i - lo_i))) / per_unit


@dataclass(frozen=True)
class TrialParams:
    """One trial's parameters as a plain mapping (what the sampler suggested), and its number."""

    number: int
    values: Mapping[str, Any]


@dataclass(frozen=True)
class ParameterSpace:
    """The searched kinds and ranges (`GenerationConfig`) and the profile's flow ranges."""

    kinds: tuple[str, ...]
    generation: GenerationConfig
    # factor -> ((set lo, set hi) deg, (drift lo, drift hi) kn), for the flows the profile gives.
    flows: Mapping[str, tuple[tuple[float, float], tuple[float, float]]]

    def suggest(self, trial) -> dict[str, Any]:
        """Ask an optuna trial for one encounter's parameters (a conditional space: a target's
        parameters exist only for the targets the kind has)."""
        cfg = self.generation
        kind = trial.suggest_categorical("kind", list(self.kinds))
        values: dict[str, Any] = {"kind": kind}
        values["own_speed_kn"] = trial.suggest_float("own_speed_kn", *cfg.own_speed_kn, step=0.1)
        values["own_heading_deg"] = trial.suggest_float("own_heading_deg", 0.0, 359.9, step=0.1)
        if kind == MULTI_KIND:
            n = trial.suggest_int("n_targets", MULTI_MIN_TARGETS, MULTI_MAX_TARGETS)
            types = [trial.suggest_categorical(f"t{i}.type", [t.value for t in GENERATED_TYPES])
                     for i in range(1, n + 1)]
        else:
            types = [kind]
        values["types"] = types
        for i, t in enumerate(types, start=1):
            if t != EncounterType.STATIC.value:
                values[f"t{i}.rel_course"] = trial.suggest_float(f"t{i}.rel_course", 0.0, 1.0)
                values[f"t{i}.speed_ratio"] = trial.suggest_float(f"t{i}.speed_ratio", 0.0, 1.0)
            values[f"t{i}.tcpa_min"] = trial.suggest_float(f"t{i}.tcpa_min", *cfg.tcpa_min, step=0.1)
            values[f"t{i}.dcpa_nm"] = trial.suggest_float(f"t{i}.dcpa_nm", -cfg.dcpa_max_nm, cfg.dcpa_max_nm,
                                                          step=0.01)
        for name, (set_deg, drift_kn) in self.flows.items():
            values[f"{name}.set_deg"] = trial.suggest_float(f"{name}.set_deg", *set_deg, step=0.1)
            values[f"{name}.drift_kn"] = trial.suggest_float(f"{name}.drift_kn", *drift_kn, step=0.01)
        return values


def encounter_of(values: Mapping[str, Any], config: GenerationConfig) -> Encounter:
    """The encounter a trial's parameters build (own ship at the origin, as generated)."""
    heading_deg = round(float(values["own_heading_deg"]), 1) % 360.0
    speed_kn = round(float(values["own_speed_kn"]), 1)
    targets = []
    for i, name in enumerate(values["types"], start=1):
        kind = EncounterType(name)
        if kind is EncounterType.STATIC:
            rel_course_deg = speed_ratio = None
        else:
            ranges = TYPE_RANGES[kind]
            rel_course_deg = grid_value(values[f"t{i}.rel_course"], *ranges.rel_course_deg, 10) % 360.0
            speed_ratio = grid_value(values[f"t{i}.speed_ratio"], *speed_ratio_range(kind, speed_kn, config), 100)
        targets.append(construct_target(
            kind, target_id=f"t{i}", own_north_nm=0.0, own_east_nm=0.0, own_heading_deg=heading_deg,
            own_speed_kn=speed_kn, rel_course_deg=rel_course_deg, speed_ratio=speed_ratio,
            tcpa_min=round(float(values[f"t{i}.tcpa_min"]), 1),
            dcpa_nm=round(float(values[f"t{i}.dcpa_nm"]), 2), config=config))
    return Encounter(own_north_nm=0.0, own_east_nm=0.0, own_heading_deg=heading_deg, own_speed_kn=speed_kn,
                     targets=tuple(targets))


def flows_of(realism) -> dict[str, tuple[tuple[float, float], tuple[float, float]]]:
    """The searched flow ranges of a generation profile's realism (None: none)."""
    if realism is None:
        return {}
    out = {}
    for name in FLOW_FACTORS:
        spec = getattr(realism, name, None)
        if spec is not None:
            out[name] = (tuple(spec.set_deg), tuple(spec.drift_kn))
    return out


def check_kinds(kinds: Sequence[str]) -> tuple[str, ...]:
    from harness.campaign.generate import parse_kinds

    out = parse_kinds(kinds)
    if not out:
        raise InputError(SOURCE, "--types", "one or more kinds", list(kinds))
    return out
