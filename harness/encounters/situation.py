"""A generated encounter: own ship's start, its targets, and the user-level parameters behind them.

`Encounter` is what the strategies produce and regression files store; `encounter_to_scenario`
turns it into a validated `mvff.scenario.Scenario` whose id is derived from its content only
(`gen-<label>-<hash12>`, label = the encounter type, or `multi` for several targets).
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import math
import re
from dataclasses import dataclass

import numpy as np

from harness.encounters.classify import ClassificationConfig, classify
from harness.encounters.types import ENCOUNTER_TYPES_BY_CODE, EncounterType
from mvff.errors import InputError
from mvff.scenario import NavigatorKind, Scenario
from mvff.scenario_io import scenario_from_dict

# After the last CPA own ship keeps sailing this long, enough for a 4 nm circle to clear at
# 10 kn (24 min) so a run ends with the navigator back on its track.
DEFAULT_TAIL_MIN = 25.0
# The own ship's goal lies where it would be this many minutes before the end of the run on its
# initial course: the slack absorbs the detour of an avoidance manoeuvre, so a navigator that
# avoids and returns reaches its goal (the goal-reached oracle is meaningful) and one that
# wanders off does not. Sized for a seamanlike action and return: an alteration of 60 deg (Rule
# 8(b)'s readily apparent, Rule 16's substantial) held 12 min and a return at the same angle
# lose 2 * 12 * (1 - cos 60 deg) = 12 min of progress, plus the turns. It was 5 min (generator
# version 1), which a held alteration exceeds: the witness search found multi-target encounters
# whose only COLREG-keeping manoeuvres missed the goal (docs/witness.md).
GOAL_SLACK_MIN = 15.0
# Version of what the generator makes of the drawn parameters (the goal, multi-target types);
# docs quoting generated-campaign figures name it. 2: GOAL_SLACK_MIN 15 min (was 5), and a
# stand-on target beside an acting one drawn as its give-way mirror; 3: every stand-on target of
# a multi-target encounter so drawn (harness.encounters.multi.keepable_multi_types). 3 differs
# from 2 only in multi-target encounters that held stand-on targets only (their ids change).
GENERATOR_VERSION = 3
MULTI_LABEL = "multi"
GENERATED_ID_RE = re.compile(r"^gen-(?P<label>[a-z-]+?)-(?P<digest>[0-9a-f]{12})$")


@dataclass(frozen=True)
class EncounterParams:
    """The user-level parameters of one target, for readability (angles in deg, [0, 360)).

    rel_course_deg, speed_ratio: drawn (target course minus own course; target/own speed);
        None for a static obstacle.
    tcpa_min, dcpa_nm: the prediction without action the target was built for. dcpa_nm is signed:
        positive when the target's track relative to own ship leaves own ship on its port hand
        (head-on: port-to-port; crossing: the target crosses ahead of own ship).
    rel_bearing_deg, range_nm: the resulting initial relative bearing and range (derived).
    """

    rel_course_deg: float | None
    speed_ratio: float | None
    tcpa_min: float
    dcpa_nm: float
    rel_bearing_deg: float
    range_nm: float


@dataclass(frozen=True)
class TargetSpec:
    id: str
    north_nm: float
    east_nm: float
    course_deg: float | None  # None for a static obstacle
    speed_kn: float
    static: bool
    intended_type: EncounterType
    params: EncounterParams


@dataclass(frozen=True)
class Encounter:
    own_north_nm: float
    own_east_nm: float
    own_heading_deg: float
    own_speed_kn: float
    targets: tuple[TargetSpec, ...]

    @property
    def intended_types(self) -> tuple[EncounterType, ...]:
        return tuple(t.intended_type for t in self.targets)

    @property
    def label(self) -> str:
        """The single target's type name, or `multi` for several targets."""
        return self.targets[0].intended_type.value if len(self.targets) == 1 else MULTI_LABEL

    def fingerprint(self) -> str:
        """Canonical JSON of the encounter (the basis of generated scenario ids)."""
        return json.dumps(_plain(self), sort_keys=True, separators=(",", ":"), default=str)


def _plain(value):
    """`dataclasses.asdict` for what JSON encodes: dataclasses as dicts of their fields, tuples
    and lists as lists, other values as they are (asdict deep-copies them, which JSON does not
    need: a quarter of a campaign unit's scenario building went to it). The same text."""
    kind = type(value)
    if kind in _LEAF_TYPES:
        return value
    names = _field_names(kind)
    if names is not None:
        return {name: _plain(getattr(value, name)) for name in names}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value


_LEAF_TYPES = frozenset({float, int, str, bool, type(None)})


@functools.lru_cache(maxsize=None)
def _field_names(kind: type) -> tuple[str, ...] | None:
    """The field names of a dataclass type, None for any other type."""
    return tuple(f.name for f in dataclasses.fields(kind)) if dataclasses.is_dataclass(kind) else None


def classify_encounter(encounter: Encounter, config: ClassificationConfig | None = None) -> tuple[EncounterType, ...]:
    """The classifier's verdict on every target of an encounter at its initial state."""
    targets = encounter.targets
    codes = classify(
        encounter.own_north_nm,
        encounter.own_east_nm,
        encounter.own_heading_deg,
        encounter.own_speed_kn,
        np.array([t.north_nm for t in targets]),
        np.array([t.east_nm for t in targets]),
        np.array([0.0 if t.course_deg is None else t.course_deg for t in targets]),
        np.array([t.speed_kn for t in targets]),
        np.array([t.static for t in targets]),
        config,
    )
    return tuple(ENCOUNTER_TYPES_BY_CODE[c] for c in codes)


def parse_generated_id(scenario_id: str) -> tuple[str, str]:
    """(label, digest) of a generated scenario id; InputError if it is not one."""
    match = GENERATED_ID_RE.match(scenario_id)
    labels = {t.value for t in EncounterType} | {MULTI_LABEL}
    if match is None or match["label"] not in labels:
        raise InputError("<scenario id>", "id", "gen-<encounter type or multi>-<12 hex digits>", scenario_id)
    return match["label"], match["digest"]


def _describe(target: TargetSpec) -> str:
    p = target.params
    motion = "static" if target.static else (
        f"rel course {p.rel_course_deg:.1f} deg, speed ratio {p.speed_ratio:.2f} ({target.speed_kn:.1f} kn)"
    )
    return (
        f"{target.id} {target.intended_type.value}: bearing {p.rel_bearing_deg:.1f} deg at {p.range_nm:.2f} nm, "
        f"{motion}, TCPA {p.tcpa_min:.1f} min, DCPA {p.dcpa_nm:+.2f} nm"
    )


def encounter_to_scenario(encounter: Encounter, *, navigator: NavigatorKind | str = "mvff",
                          duration_min: float | None = None, dt_min: float = 0.1,
                          scenario_id: str | None = None) -> Scenario:
    """A validated Scenario: own ship sails its initial heading towards a goal it reaches
    GOAL_SLACK_MIN before the end of the run if it keeps its course.

    duration_min defaults to the last target's TCPA plus DEFAULT_TAIL_MIN. The id (unless given)
    is `gen-<label>-<hash12>` of the encounter, duration and time step: the same encounter always
    gets the same id, whatever the navigator (run identity adds the navigator separately).
    Raises InputError for invalid arguments (bad navigator, duration, dt).
    """
    if duration_min is None:
        duration_min = round(max(t.params.tcpa_min for t in encounter.targets) + DEFAULT_TAIL_MIN, 1)
    if scenario_id is None:
        basis = json.dumps([encounter.fingerprint(), duration_min, dt_min])
        scenario_id = f"gen-{encounter.label}-{hashlib.sha256(basis.encode()).hexdigest()[:12]}"
    nav = navigator.value if isinstance(navigator, NavigatorKind) else navigator

    sail_min = max(float(duration_min) - GOAL_SLACK_MIN, 0.5 * float(duration_min))
    goal_nm = encounter.own_speed_kn / 60.0 * sail_min
    heading_rad = math.radians(encounter.own_heading_deg)
    start = {"north_nm": encounter.own_north_nm, "east_nm": encounter.own_east_nm}
    goal = {
        "north_nm": round(encounter.own_north_nm + goal_nm * math.cos(heading_rad), 2),
        "east_nm": round(encounter.own_east_nm + goal_nm * math.sin(heading_rad), 2),
    }
    obstacles = []
    for t in encounter.targets:
        if t.static:
            obstacles.append({"id": t.id, "kind": "static", "north_nm": t.north_nm, "east_nm": t.east_nm})
        else:
            obstacles.append({
                "id": t.id, "kind": "moving", "north_nm": t.north_nm, "east_nm": t.east_nm,
                "course_deg": t.course_deg, "speed_kn": t.speed_kn,
            })
    data = {
        "id": scenario_id,
        "title": f"Generated {encounter.label} encounter",
        "description": "; ".join(_describe(t) for t in encounter.targets),
        "duration_min": duration_min,
        "dt_min": dt_min,
        "own_ship": {
            **start,
            "heading_deg": encounter.own_heading_deg,
            "speed_kn": encounter.own_speed_kn,
            "waypoints": [start, goal],
            "navigator": {"kind": nav},
        },
        "obstacles": obstacles,
    }
    return scenario_from_dict(data, source="encounter_to_scenario")
