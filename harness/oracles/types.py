"""Oracle names, the result record, and the encounter roles the oracles depend on."""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import Any

import numpy as np

from harness.encounters.types import EncounterType
from mvff.errors import InputError


class OracleName(str, Enum):
    NO_COLLISION = "no-collision"
    MIN_PASSING_DISTANCE = "min-passing-distance"
    STARBOARD_FIRST_ACTION = "give-way-starboard-first"
    NO_PORT_TURN = "give-way-no-port-turn"
    READILY_APPARENT = "action-readily-apparent"
    EARLY_ACTION = "action-early"
    STAND_ON_COURSE = "stand-on-course"
    STAND_ON_SPEED = "stand-on-speed"
    STAND_ON_MUST_ACT = "stand-on-must-act"
    STAND_ON_NO_PORT_TURN = "stand-on-no-port-turn"
    RETURN_TO_TRACK = "return-to-track"
    GOAL_REACHED = "goal-reached"
    RUDDER_ANGLE_LIMIT = "rudder-angle-limit"
    RUDDER_RATE_LIMIT = "rudder-rate-limit"


# The classifier's vocabulary (one home: harness.encounters.types), as the plain strings the
# oracles compare; enum members are accepted through their `.value`.
HEAD_ON = EncounterType.HEAD_ON.value
CROSSING_GIVE_WAY = EncounterType.CROSSING_GIVE_WAY.value
CROSSING_STAND_ON = EncounterType.CROSSING_STAND_ON.value
OVERTAKING_GIVE_WAY = EncounterType.OVERTAKING_GIVE_WAY.value
OVERTAKING_STAND_ON = EncounterType.OVERTAKING_STAND_ON.value
STATIC = EncounterType.STATIC.value
NO_RISK = EncounterType.NO_RISK.value
ENCOUNTER_TYPES = (HEAD_ON, CROSSING_GIVE_WAY, CROSSING_STAND_ON, OVERTAKING_GIVE_WAY,
                   OVERTAKING_STAND_ON, STATIC, NO_RISK)
GIVE_WAY_TYPES = (HEAD_ON, CROSSING_GIVE_WAY, OVERTAKING_GIVE_WAY)
STAND_ON_TYPES = (CROSSING_STAND_ON, OVERTAKING_STAND_ON)

# The rule a give-way or stand-on check encodes, refined by the encounter type.
RULE_BY_TYPE = {
    HEAD_ON: "Rule 14",
    CROSSING_GIVE_WAY: "Rule 15/16",
    OVERTAKING_GIVE_WAY: "Rule 13/16",
    CROSSING_STAND_ON: "Rule 15/17",
    OVERTAKING_STAND_ON: "Rule 13/17",
}


def normalise_encounters(encounters: Any, present: np.ndarray) -> np.ndarray:
    """(N, M) array of encounter-type strings from strings or enum members.

    Padding slots (present False) may hold anything, including None; they become "".
    """
    raw = np.asarray(encounters, dtype=object)
    if raw.shape != present.shape:
        raise InputError("encounters", "<shape>", f"an array of shape {present.shape} (runs, targets)",
                         raw.shape)
    flat = [getattr(v, "value", v) for v in raw.ravel()]
    values = np.array(flat + [None], dtype=object)[:-1].reshape(raw.shape)
    known = np.array([isinstance(v, str) and v in ENCOUNTER_TYPES for v in flat],
                     dtype=bool).reshape(raw.shape)
    bad = present & ~known
    if bad.any():
        n, j = (int(i[0]) for i in np.nonzero(bad))
        raise InputError("encounters", f"[{n}][{j}]", "one of " + ", ".join(ENCOUNTER_TYPES), raw[n, j])
    out = np.where(present, values, "")
    return out.astype(str)


def _json_float(x: float | None) -> float | None:
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


@dataclass(frozen=True)
class OracleResult:
    """The verdict of one oracle on one run (and one target, for per-target oracles).

    margin is signed: positive = passed with that much room, negative = violated by that much,
    in `units`. t_min is the time of the first violation, or of the decisive moment when passed
    (where the deciding value was attained); None where not applicable. Not-applicable results
    have passed True (vacuously), NaN actual and margin, and say why in `note`.
    """

    name: OracleName
    rule: str
    passed: bool
    expected: str
    actual: float
    units: str
    margin: float
    t_min: float | None
    target: str | None
    applicable: bool
    run: int
    scenario_id: str
    threshold: float | None = None
    note: str = ""

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: enum as its string, non-finite numbers as None."""
        return {
            "name": self.name.value,
            "rule": self.rule,
            "passed": bool(self.passed),
            "expected": self.expected,
            "threshold": _json_float(self.threshold),
            "actual": _json_float(self.actual),
            "units": self.units,
            "margin": _json_float(self.margin),
            "t_min": _json_float(self.t_min),
            "target": self.target,
            "applicable": bool(self.applicable),
            "run": int(self.run),
            "scenario_id": self.scenario_id,
            "note": self.note,
        }

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> "OracleResult":
        """The inverse of to_dict (None numbers come back as NaN, None times stay None)."""
        def num(key: str) -> float:
            value = data.get(key)
            return float("nan") if value is None else float(value)

        return cls(
            name=OracleName(data["name"]), rule=data["rule"], passed=bool(data["passed"]),
            expected=data["expected"], actual=num("actual"), units=data["units"],
            margin=num("margin"), t_min=data.get("t_min"), target=data.get("target"),
            applicable=bool(data["applicable"]), run=int(data["run"]),
            scenario_id=data["scenario_id"], threshold=data.get("threshold"),
            note=data.get("note", ""),
        )
