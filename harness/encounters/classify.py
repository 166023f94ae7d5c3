"""Classify an own-ship/target situation as a COLREG encounter, vectorised over any shape.

Geometry (from own ship's view, as in COLREG Rules 13-15 and DNV trafficgen):
- beta  = relative bearing of the target from own ship, relative to own heading, in [0, 360);
- alpha = relative bearing of own ship from the target, relative to the target's heading, in
  [-180, 180). Headings are taken equal to the courses given (no drift angle).

Sectors (defaults are DNV trafficgen 0.9.1's `encounter_settings.json` "classification" block and
its `determine_colreg`; names in brackets are trafficgen's):
- overtaking-stand-on (the target overtakes own ship): beta in (abaft_beam, 360 - abaft_beam),
  i.e. the target comes up from more than 22.5 deg abaft own ship's beam (Rule 13), and
  |alpha| <= overtaking_max_bearing, i.e. the target sees own ship within 67.5 deg of its bow
  [theta15 = (112.5, 247.5), theta13Criteria = 67.5]. REFERENCE's summary calls the 67.5 deg a
  "course difference"; trafficgen's code applies it to the overtaker's relative bearing of the
  overtaken vessel, and so do we (MOOS-IvP's "contact angle 180 +- 67.5" is the same test).
- overtaking-give-way (own ship overtakes): the mirror image, alpha in the target's stern sector
  and |beta| <= 67.5 (beta taken in (-180, 180]).
- head-on: |beta| <= 5 and |alpha| <= 5 [theta14Criteria = 5]: both see the other nearly ahead,
  which with a closing range means reciprocal or nearly reciprocal courses (Rule 14).
- crossing-give-way: the target is on own ship's starboard side forward of the overtaking sector,
  0 < beta < 112.5, and sees own ship on its port side or nearly ahead, -112.5 < alpha <= 5
  [theta15Criteria = 5, the crossing aspect limit] (Rule 15: own ship has the other on her
  starboard side).
- crossing-stand-on: the mirror image, 0 < alpha < 112.5 (alpha taken in [0, 360)) and
  -112.5 < beta <= 5 (beta in (-180, 180]).

Precedence (trafficgen's order): overtaking-stand-on, overtaking-give-way, head-on,
crossing-give-way, crossing-stand-on. Overtaking comes first because Rule 13 applies
"notwithstanding" Rules 14-15; head-on before crossing because the 5-deg aspect tolerance lets
the two crossing tests overlap near dead ahead, where Rule 14 says to assume head-on when in doubt.
Geometries no sector covers (e.g. near-reciprocal courses with the target 5-30 deg on the
starboard bow seeing own ship on *its* starboard bow, or vessels drawing apart abeam) are
`no-risk`, as in trafficgen, where "no rule applies" and "no risk" share one type.
Comparisons are exact (trafficgen adds a 0.001 rad slack to its `<=` tests; we do not).

Risk gate (applied first, to every target): an encounter exists only when the constant-velocity
prediction gives 0 < TCPA <= tcpa_horizon_min and DCPA <= risk_dcpa_nm; otherwise `no-risk`.
Static obstacles are `static` when they pass the gate (own ship's motion alone closes on them),
else `no-risk`; their course and speed are ignored. Any non-finite input of a slot makes it
`no-risk`, so NaN-padded absent targets classify as no encounter.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from harness.encounters.cpa import cpa_from_courses
from harness.encounters.types import CODE_DTYPE, ENCOUNTER_CODES, EncounterType
from mvff.errors import InputError


@dataclass(frozen=True)
class ClassificationConfig:
    """Sector thresholds (degrees) and the risk gate. Every default is sourced below.

    head_on_max_deg: 5.0, trafficgen theta14Criteria ("reciprocal or nearly reciprocal").
    abaft_beam_deg: 112.5, trafficgen theta15[0] = 90 + 22.5 (Rule 13: "more than 22.5 degrees
        abaft her beam"); the overtaking sector is (abaft_beam, 360 - abaft_beam) and crossing
        bearings stay below abaft_beam.
    overtaking_max_bearing_deg: 67.5, trafficgen theta13Criteria (= 90 - 22.5): how far off the
        overtaker's bow the overtaken vessel may bear.
    crossing_aspect_max_deg: 5.0, trafficgen theta15Criteria: how far onto the *other* side the
        give-way vessel may appear to the stand-on vessel and still be crossing.
    risk_dcpa_nm: 2.0. Open-sea practice keeps 1-2 nm passing distances (REFERENCE section 3);
        a predicted passage inside the upper end of that band is treated as a risk of collision
        (Rule 7), one outside it already passes at an accepted distance. It is half the paper's
        4 nm collision-avoidance circle, so every gated encounter would enter that circle.
    tcpa_horizon_min: 120.0, trafficgen situationDevelopTime: trafficgen requires the encounter
        type to hold 120 min before the meeting, so a meeting up to 120 min ahead is an
        encounter. Slow overtakings need this: at 2.5 kn closing speed 5 nm take 120 min.
    """

    head_on_max_deg: float = 5.0
    abaft_beam_deg: float = 112.5
    overtaking_max_bearing_deg: float = 67.5
    crossing_aspect_max_deg: float = 5.0
    risk_dcpa_nm: float = 2.0
    tcpa_horizon_min: float = 120.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, (int, float)) or not np.isfinite(value) or value <= 0:
                raise InputError("ClassificationConfig", f.name, "a finite positive number", value)
        if not 90.0 <= self.abaft_beam_deg < 180.0:
            raise InputError("ClassificationConfig", "abaft_beam_deg", "a bearing in [90, 180)", self.abaft_beam_deg)
        for name in ("head_on_max_deg", "overtaking_max_bearing_deg", "crossing_aspect_max_deg"):
            if getattr(self, name) >= 90.0:
                raise InputError("ClassificationConfig", name, "an angle below 90 deg", getattr(self, name))


def relative_bearings(own_north_nm, own_east_nm, own_course_deg, tgt_north_nm, tgt_east_nm, tgt_course_deg):
    """(beta_deg in [0, 360), alpha_deg in [-180, 180)): see the module docstring."""
    dn = np.subtract(tgt_north_nm, own_north_nm, dtype=float)
    de = np.subtract(tgt_east_nm, own_east_nm, dtype=float)
    bearing_deg = np.degrees(np.arctan2(de, dn))
    beta_deg = _mod360(bearing_deg - own_course_deg)
    alpha_deg = _mod360(bearing_deg - np.asarray(tgt_course_deg, dtype=float)) - 180.0  # (brg + 180 - c) + 180
    return beta_deg, alpha_deg


def _mod360(angle_deg):
    # A tiny negative angle modulo 360 rounds to exactly 360.0 in floating point: fold it to 0.
    deg = np.mod(angle_deg, 360.0)
    return np.where(deg >= 360.0, 0.0, deg)


def classify_sectors(beta_deg, alpha_deg, config: ClassificationConfig | None = None) -> np.ndarray:
    """COLREG type codes from the two relative bearings alone (no risk gate), any shape.

    Returns `no-risk` where no sector applies; the caller gates on risk (see `classify`).
    """
    cfg = config or ClassificationConfig()
    beta = _mod360(np.asarray(beta_deg, dtype=float))
    alpha = _mod360(np.asarray(alpha_deg, dtype=float) + 180.0) - 180.0
    beta_pi = np.where(beta > 180.0, beta - 360.0, beta)  # (-180, 180]
    alpha_2pi = _mod360(alpha)  # [0, 360)
    lo = cfg.abaft_beam_deg
    hi = 360.0 - cfg.abaft_beam_deg

    overtaking_stand_on = (beta > lo) & (beta < hi) & (np.abs(alpha) <= cfg.overtaking_max_bearing_deg)
    overtaking_give_way = (alpha_2pi > lo) & (alpha_2pi < hi) & (np.abs(beta_pi) <= cfg.overtaking_max_bearing_deg)
    head_on = (np.abs(beta_pi) <= cfg.head_on_max_deg) & (np.abs(alpha) <= cfg.head_on_max_deg)
    crossing_give_way = (beta > 0.0) & (beta < lo) & (alpha > -lo) & (alpha <= cfg.crossing_aspect_max_deg)
    crossing_stand_on = (alpha_2pi > 0.0) & (alpha_2pi < lo) & (beta_pi > -lo) & (beta_pi <= cfg.crossing_aspect_max_deg)

    codes = np.select(
        [overtaking_stand_on, overtaking_give_way, head_on, crossing_give_way, crossing_stand_on],
        [
            ENCOUNTER_CODES[EncounterType.OVERTAKING_STAND_ON],
            ENCOUNTER_CODES[EncounterType.OVERTAKING_GIVE_WAY],
            ENCOUNTER_CODES[EncounterType.HEAD_ON],
            ENCOUNTER_CODES[EncounterType.CROSSING_GIVE_WAY],
            ENCOUNTER_CODES[EncounterType.CROSSING_STAND_ON],
        ],
        default=ENCOUNTER_CODES[EncounterType.NO_RISK],
    )
    return codes.astype(CODE_DTYPE)


def classify(own_north_nm, own_east_nm, own_course_deg, own_speed_kn,
             tgt_north_nm, tgt_east_nm, tgt_course_deg, tgt_speed_kn, tgt_static,
             config: ClassificationConfig | None = None) -> np.ndarray:
    """int8 encounter codes (see `ENCOUNTER_CODES`) of the broadcast shape of all arguments.

    Positions in nm (north, east), courses in compass degrees, speeds in knots; `tgt_static` is
    a bool array (course and speed of static targets are ignored and may be NaN).
    """
    cfg = config or ClassificationConfig()
    arrays = np.broadcast_arrays(
        *(np.asarray(a, dtype=float) for a in (
            own_north_nm, own_east_nm, own_course_deg, own_speed_kn,
            tgt_north_nm, tgt_east_nm, tgt_course_deg, tgt_speed_kn,
        )),
        np.asarray(tgt_static, dtype=bool),
    )
    own_n, own_e, own_c, own_u, tgt_n, tgt_e, tgt_c, tgt_u, static = arrays
    # Static targets do not move whatever their course/speed slots hold (0 or NaN padding).
    tgt_c = np.where(static, 0.0, tgt_c)
    tgt_u = np.where(static, 0.0, tgt_u)
    finite = np.isfinite(own_n) & np.isfinite(own_e) & np.isfinite(own_c) & np.isfinite(own_u)
    finite &= np.isfinite(tgt_n) & np.isfinite(tgt_e) & np.isfinite(tgt_c) & np.isfinite(tgt_u)

    with np.errstate(invalid="ignore"):
        tcpa_min, dcpa_nm = cpa_from_courses(own_n, own_e, own_c, own_u, tgt_n, tgt_e, tgt_c, tgt_u)
        risk = finite & (tcpa_min > 0.0) & (tcpa_min <= cfg.tcpa_horizon_min) & (dcpa_nm <= cfg.risk_dcpa_nm)
        beta_deg, alpha_deg = relative_bearings(own_n, own_e, own_c, tgt_n, tgt_e, tgt_c)
    sector = classify_sectors(beta_deg, alpha_deg, cfg)

    no_risk = ENCOUNTER_CODES[EncounterType.NO_RISK]
    codes = np.where(static, ENCOUNTER_CODES[EncounterType.STATIC], sector)
    return np.where(risk, codes, no_risk).astype(CODE_DTYPE)
