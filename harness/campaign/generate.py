"""Deterministic encounter generation for campaigns, with numpy instead of Hypothesis.

Encounter k of a campaign with seed s is drawn from its own generator
`np.random.default_rng([s, k])`, so it is the same encounter whatever the campaign's count, its
chunking into work units, the worker count or the backend: seeds derive from the encounter's
identity, never from scheduling. Its kind is `kinds[k % len(kinds)]`, so kinds alternate evenly
and every kind is present from `len(kinds)` encounters on.

The parameters are those of `harness.encounters.strategies`, drawn uniformly on the same grids
(0.1 deg, 0.1 kn, 0.01 speed ratio, 0.1 min, 0.01 nm) from the same ranges (`TYPE_RANGES`,
`GenerationConfig`, `speed_ratio_range`), and the geometry is `construct_target`'s: a campaign
encounter is one a strategy could have produced, and scenario files stay readable.

Kinds: the five COLREG types and `static` (one target each), and `multi`: MULTI_MIN_TARGETS to
MULTI_MAX_TARGETS targets, each of a type drawn from GENERATED_TYPES, all meeting the same own
ship (the range `multi_target_encounters` draws from by default), with a stand-on target drawn
as its give-way mirror when another target obliges own ship to act
(`harness.encounters.multi.keepable_multi_types`: Rule 17 and Rule 16 cannot both be kept then).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence

import numpy as np

from harness.encounters import (
    GENERATED_TYPES,
    TYPE_RANGES,
    Encounter,
    EncounterType,
    GenerationConfig,
    TargetSpec,
    construct_target,
    encounter_to_scenario,
)
from harness.encounters.construct import speed_ratio_range
from harness.encounters.multi import keepable_multi_types
from harness.encounters.situation import MULTI_LABEL
from mvff.errors import InputError
from mvff.scenario import NavigatorKind, Scenario

__all__ = [
    "ALL_KINDS",
    "MULTI_KIND",
    "MULTI_MAX_TARGETS",
    "MULTI_MIN_TARGETS",
    "encounter_kind",
    "generate_encounter",
    "generate_encounters",
    "generate_scenarios",
    "parse_kinds",
]

MULTI_KIND = MULTI_LABEL
# multi_target_encounters' defaults (harness.encounters.strategies).
MULTI_MIN_TARGETS = 2
MULTI_MAX_TARGETS = 3
# Every generated type and the multi-vessel kind, in report order.
ALL_KINDS: tuple[str, ...] = (*(t.value for t in GENERATED_TYPES), MULTI_KIND)

SOURCE = "generate_encounters"


def parse_kinds(kinds: Iterable[EncounterType | str] | None) -> tuple[str, ...]:
    """Kind names (generated encounter types or `multi`), checked, duplicates refused."""
    if kinds is None:
        return ALL_KINDS
    out = tuple(getattr(k, "value", k) for k in kinds)
    bad = [k for k in out if k not in ALL_KINDS]
    if bad or not out or len(set(out)) != len(out):
        raise InputError(SOURCE, "types", f"distinct kinds among {list(ALL_KINDS)}", list(out))
    return out


def encounter_kind(k: int, kinds: Sequence[str] = ALL_KINDS) -> str:
    return kinds[k % len(kinds)]


def _grid(rng: np.random.Generator, lo: float, hi: float, per_unit: int) -> float:
    """Uniform on the 1/per_unit grid inside [lo, hi] (the strategies' grid, same rounding)."""
    lo_i, hi_i = math.ceil(lo * per_unit - 1e-9), math.floor(hi * per_unit + 1e-9)
    return int(rng.integers(lo_i, hi_i, endpoint=True)) / per_unit


def _target(rng: np.random.Generator, kind: EncounterType, target_id: str, heading_deg: float,
            speed_kn: float, config: GenerationConfig) -> TargetSpec:
    if kind is EncounterType.STATIC:
        rel_course_deg = speed_ratio = None
    else:
        ranges = TYPE_RANGES[kind]
        rel_course_deg = _grid(rng, *ranges.rel_course_deg, 10) % 360.0
        speed_ratio = _grid(rng, *speed_ratio_range(kind, speed_kn, config), 100)
    tcpa_min = _grid(rng, *config.tcpa_min, 10)
    dcpa_nm = _grid(rng, -config.dcpa_max_nm, config.dcpa_max_nm, 100)
    return construct_target(
        kind, target_id=target_id, own_north_nm=0.0, own_east_nm=0.0, own_heading_deg=heading_deg,
        own_speed_kn=speed_kn, rel_course_deg=rel_course_deg, speed_ratio=speed_ratio,
        tcpa_min=tcpa_min, dcpa_nm=dcpa_nm, config=config)


def generate_encounter(seed: int, k: int, kind: str, config: GenerationConfig) -> Encounter:
    """Encounter k of the campaign with this seed (own ship at the origin, like the strategies)."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError(SOURCE, "seed", "a non-negative integer", seed)
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 0:
        raise InputError(SOURCE, "index", "a non-negative integer", k)
    rng = np.random.default_rng([int(seed), int(k)])
    heading_deg = _grid(rng, 0.0, 359.9, 10)
    speed_kn = _grid(rng, *config.own_speed_kn, 10)
    if kind == MULTI_KIND:
        n_targets = int(rng.integers(MULTI_MIN_TARGETS, MULTI_MAX_TARGETS, endpoint=True))
        drawn = [GENERATED_TYPES[int(i)] for i in rng.integers(0, len(GENERATED_TYPES), size=n_targets)]
        types = list(keepable_multi_types(drawn))
    else:
        types = [EncounterType(kind)]
    targets = tuple(_target(rng, t, f"t{i + 1}", heading_deg, speed_kn, config) for i, t in enumerate(types))
    return Encounter(own_north_nm=0.0, own_east_nm=0.0, own_heading_deg=heading_deg,
                     own_speed_kn=speed_kn, targets=targets)


def generate_encounters(count: int, seed: int, *, types: Iterable[EncounterType | str] | None = None,
                        config: GenerationConfig | None = None,
                        indices: Iterable[int] | None = None) -> list[Encounter]:
    """Encounters 0..count-1 (or just `indices`, each < count) of the campaign with `seed`.

    types: the kinds to cycle through (default ALL_KINDS: every generated COLREG type, static and
    multi). Encounter k is identical for any count > k and any selection of indices.
    """
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count <= 0:
        raise InputError(SOURCE, "count", "a positive integer", count)
    kinds = parse_kinds(types)
    cfg = config or GenerationConfig()
    ks = range(count) if indices is None else list(indices)
    bad = [k for k in ks if not 0 <= k < count]
    if bad:
        raise InputError(SOURCE, "indices", f"indices in [0, {count})", bad[:5])
    return [generate_encounter(seed, k, encounter_kind(k, kinds), cfg) for k in ks]


def generate_scenarios(encounters: Sequence[Encounter],
                       navigator: NavigatorKind | str) -> list[Scenario]:
    """One scenario per encounter for a navigator (ids depend on the encounter only)."""
    return [encounter_to_scenario(e, navigator=navigator) for e in encounters]
