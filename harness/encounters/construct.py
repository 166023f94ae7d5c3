"""Build a target whose encounter type holds by construction, working backwards from its CPA.

Inputs are the terms a navigator thinks in: target course relative to own course, speed ratio
target/own, and the TCPA and signed DCPA without action. With own ship at p_o, velocity v_o, and
the target's velocity v_t fixed by the first two, the target is placed so that after TCPA minutes
it lies DCPA beside own ship, perpendicular to the relative velocity v = v_t - v_o:
    r_cpa = dcpa * right(v / |v|),   r_0 = r_cpa - v * tcpa,   target start = p_o + r_0.
The predicted TCPA and |DCPA| of that start are then the requested ones. Of the five user-level
terms (bearing, relative course, speed ratio, TCPA, DCPA) only four are free, so the initial
relative bearing is the derived one (trafficgen derives the course instead; deriving the bearing
keeps every draw feasible, with no rejection).

Why the type holds (default `ClassificationConfig`): with DCPA = 0 the target bears along -v, and
a DCPA offset turns the bearing by at most `max_offset_deg` (DCPA is clipped to
range * tan(max_offset_deg)). The course and speed-ratio ranges below were chosen so that the
bearings beta and alpha stay inside trafficgen's sectors with that offset and a margin:
- head-on: course 180 +- 2 deg, offset <= 2.5 deg: |beta|, |alpha| <= 4.5 (sector 5). The sum of
  own and reversed target velocity lies between them, so |beta|, |alpha| <= |course dev| + offset.
- overtaking-give-way: course +-15 (NTNU colav-simulator's overtaking course range), ratio
  0.25-0.75: |beta| <= 41 and |beta - course| <= 56 (limit 67.5 for both).
- overtaking-stand-on: course +-15, ratio 1.5-2.0: target within 46 deg of dead astern (sector
  +-67.5), |alpha| <= 61 (limit 67.5).
- crossing: crossing angle 50-150 deg (target course own -+ that), ratio 0.5-1.5: beta in
  [4.9, 93.5] (sector (0, 112.5)), alpha in [-106, -6.9] (sector (-112.5, 5], and never within
  the 5-deg head-on cone). Stand-on is the mirror image.
(Bounds include the speed rounding; a scan of the range corners gives head-on 3.8, crossing beta
4.9-93.3 and alpha -105.9 to -6.9, overtaking-give-way |beta| 40.5, overtaking-stand-on 46 / 31.)
The worst cases are at the range corners; `tests/harness/encounters` checks them on a grid and
checks the classifier against every generated example.

Initial range: TCPA is raised where needed so the target starts at least `min_range_nm` (plus
RANGE_MARGIN_NM for rounding) away. Positions are rounded to 0.01 nm, speeds to 0.1 kn, angles
to 0.1 deg, TCPA to 0.1 min, DCPA to 0.01 nm so regression files stay readable.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from harness.encounters.classify import ClassificationConfig
from harness.encounters.situation import EncounterParams, TargetSpec
from harness.encounters.types import EncounterType
from mvff.errors import InputError
from mvff.scenario import PLAUSIBLE_SPEED_KN

# Rounding positions to 0.01 nm moves a point by at most 0.0071 nm: keep this much spare range.
RANGE_MARGIN_NM = 0.02
# Rounding speeds to 0.1 kn changes the closing speed by at most 0.05 kn; allow twice that.
SPEED_ROUNDING_KN = 0.1


@dataclass(frozen=True)
class TypeRanges:
    """Ranges for one encounter type. rel_course_deg = (lo, hi) with lo < hi, read modulo 360."""

    rel_course_deg: tuple[float, float]
    nominal_rel_course_deg: float
    speed_ratio: tuple[float, float]
    nominal_speed_ratio: float
    max_offset_deg: float


# Speed ratios are DNV trafficgen's relativeSpeed settings (REFERENCE section 4); course ranges
# and offsets are proven in the module docstring. Nominal values are where shrinking goes.
TYPE_RANGES: dict[EncounterType, TypeRanges] = {
    EncounterType.HEAD_ON: TypeRanges((178.0, 182.0), 180.0, (0.5, 1.5), 1.0, 2.5),
    EncounterType.CROSSING_GIVE_WAY: TypeRanges((210.0, 310.0), 270.0, (0.5, 1.5), 1.0, 5.0),
    EncounterType.CROSSING_STAND_ON: TypeRanges((50.0, 150.0), 90.0, (0.5, 1.5), 1.0, 5.0),
    EncounterType.OVERTAKING_GIVE_WAY: TypeRanges((-15.0, 15.0), 0.0, (0.25, 0.75), 0.5, 5.0),
    EncounterType.OVERTAKING_STAND_ON: TypeRanges((-15.0, 15.0), 0.0, (1.5, 2.0), 1.5, 5.0),
}
GENERATED_TYPES: tuple[EncounterType, ...] = (*TYPE_RANGES, EncounterType.STATIC)


@dataclass(frozen=True)
class GenerationConfig:
    """What generated encounters look like. Generators guarantee their intended type for the
    default `ClassificationConfig`.

    min_range_nm: 5.0. The paper assumes no obstacle inside the navigator's 4 nm
        collision-avoidance circle at onset; 1 nm more leaves room to see the circle entered.
    own_speed_kn: (10, 20). Around the paper's 15 kn steady speed (16.5 kn in Sim. C).
    tcpa_min: (12, 30). trafficgen's vector time is 10-30 min; 12 keeps a 5 nm start reachable
        for most closing speeds (TCPA is raised where it is not, see module docstring).
    dcpa_max_nm: 0.5. Close quarters in open sea (REFERENCE section 3): a real encounter.
    max_tcpa_min: 90.0. Upper bound of any (raised) TCPA; below the classifier's 120 min horizon.
        Slow overtakings get their speed ratio capped so the start range is reachable by then.
    """

    min_range_nm: float = 5.0
    own_speed_kn: tuple[float, float] = (10.0, 20.0)
    tcpa_min: tuple[float, float] = (12.0, 30.0)
    dcpa_max_nm: float = 0.5
    max_tcpa_min: float = 90.0

    def __post_init__(self) -> None:
        def check(ok: bool, field: str, expected: str, got: object) -> None:
            if not ok:
                raise InputError("GenerationConfig", field, expected, got)

        for name in ("own_speed_kn", "tcpa_min"):
            lo, hi = getattr(self, name)
            check(0 < lo <= hi and math.isfinite(hi), name, "(lo, hi) with 0 < lo <= hi", (lo, hi))
            # Both are drawn on a 0.1 grid: the range must hold a grid point.
            check(math.ceil(lo * 10 - 1e-9) <= math.floor(hi * 10 + 1e-9), name,
                  "(lo, hi) holding a multiple of 0.1 (values are drawn on a 0.1 grid)", (lo, hi))
        # What the ranges can produce must be a valid scenario: the fastest target (the largest
        # speed ratio of any type) at the fastest own speed stays within the schema's bound.
        fastest_ratio = max(r.speed_ratio[1] for r in TYPE_RANGES.values())
        check(round(fastest_ratio * self.own_speed_kn[1], 1) <= PLAUSIBLE_SPEED_KN, "own_speed_kn",
              f"a highest own speed of at most {PLAUSIBLE_SPEED_KN / fastest_ratio:g} kn (targets are drawn at up "
              f"to {fastest_ratio:g} x own speed and a scenario's speeds are at most {PLAUSIBLE_SPEED_KN:g} kn)",
              self.own_speed_kn)
        check(0 < self.min_range_nm < 100, "min_range_nm", "a range in (0, 100) nm", self.min_range_nm)
        default = ClassificationConfig()
        check(0 <= self.dcpa_max_nm < default.risk_dcpa_nm - 0.05, "dcpa_max_nm",
              f"a DCPA below the classifier's {default.risk_dcpa_nm} nm risk gate", self.dcpa_max_nm)
        check(self.tcpa_min[1] <= self.max_tcpa_min < default.tcpa_horizon_min, "max_tcpa_min",
              f"a TCPA in [tcpa_min hi, {default.tcpa_horizon_min}) min", self.max_tcpa_min)
        # The slowest closing speed of any type is an overtaking-stand-on target at 1.5x own speed.
        needed_kn = _closing_speed_needed_kn(self)
        slowest_kn = 0.5 * self.own_speed_kn[0] - SPEED_ROUNDING_KN
        check(slowest_kn >= needed_kn, "own_speed_kn",
              f"a lowest own speed that closes min_range_nm within max_tcpa_min (>= {2 * (needed_kn + SPEED_ROUNDING_KN):.2f} kn)",
              self.own_speed_kn)


def _closing_speed_needed_kn(config: GenerationConfig) -> float:
    """Closing speed at which the start range is reached within max_tcpa_min (TCPA rounds up 0.1)."""
    return 60.0 * (config.min_range_nm + RANGE_MARGIN_NM) / (config.max_tcpa_min - 0.1)


def speed_ratio_range(encounter_type: EncounterType, own_speed_kn: float, config: GenerationConfig) -> tuple[float, float]:
    """The feasible (lo, hi) speed ratio of a type at this own speed (2 decimals)."""
    lo, hi = TYPE_RANGES[encounter_type].speed_ratio
    if encounter_type is EncounterType.OVERTAKING_GIVE_WAY:
        # Own ship closes at no less than u - V: cap V so the start range is reached in time.
        v_max_kn = own_speed_kn - _closing_speed_needed_kn(config) - SPEED_ROUNDING_KN
        hi = min(hi, math.floor(100.0 * v_max_kn / own_speed_kn) / 100.0)
    return lo, hi


def _round(x: float, ndigits: int) -> float:
    return round(x, ndigits) + 0.0  # + 0.0 turns -0.0 into 0.0 for readable files


def _in_course_range(rel_course_deg: float, lo: float, hi: float) -> bool:
    x = rel_course_deg % 360.0
    if lo < 0.0 and x >= 180.0:
        x -= 360.0
    return lo - 1e-9 <= x <= hi + 1e-9


def _relative_bearing_deg(own_north_nm: float, own_east_nm: float, own_heading_deg: float,
                          tgt_north_nm: float, tgt_east_nm: float) -> float:
    """`classify.relative_bearings`' beta for one pair of floats, in the math module: the same
    operations (the C library's atan2, x * 180 / pi, floor modulo by fmod, a result of 360
    folded to 0), so the same bits, at a tenth of numpy's cost on scalars (a campaign draws
    its 10,000 encounters in one process before the units start)."""
    bearing_deg = math.degrees(math.atan2(tgt_east_nm - own_east_nm, tgt_north_nm - own_north_nm))
    beta_deg = (bearing_deg - own_heading_deg) % 360.0
    return 0.0 if beta_deg >= 360.0 else beta_deg


def construct_target(encounter_type: EncounterType, *, target_id: str,
                     own_north_nm: float, own_east_nm: float, own_heading_deg: float, own_speed_kn: float,
                     rel_course_deg: float | None, speed_ratio: float | None,
                     tcpa_min: float, dcpa_nm: float,
                     config: GenerationConfig) -> TargetSpec:
    """A target of `encounter_type` with the given user-level parameters (see module docstring).

    TCPA is raised to reach min_range_nm; |DCPA| is clipped to dcpa_max_nm and to what the type's
    bearing tolerance allows. rel_course_deg and speed_ratio are None for a static obstacle.
    Raises InputError for parameters outside the type's ranges.
    """
    source = f"construct_target({encounter_type.value})"
    static = encounter_type is EncounterType.STATIC
    if static:
        if rel_course_deg is not None or speed_ratio is not None:
            raise InputError(source, "rel_course_deg/speed_ratio", "None for a static obstacle", (rel_course_deg, speed_ratio))
        max_offset_deg = 89.0  # no sector to stay inside; only dcpa_max_nm limits the offset
    elif encounter_type in TYPE_RANGES:
        ranges = TYPE_RANGES[encounter_type]
        if rel_course_deg is None or not _in_course_range(rel_course_deg, *ranges.rel_course_deg):
            raise InputError(source, "rel_course_deg", f"a relative course in {ranges.rel_course_deg} deg (mod 360)", rel_course_deg)
        lo, hi = speed_ratio_range(encounter_type, own_speed_kn, config)
        if speed_ratio is None or not lo - 1e-9 <= speed_ratio <= hi + 1e-9:
            raise InputError(source, "speed_ratio", f"a speed ratio in [{lo}, {hi}]", speed_ratio)
        max_offset_deg = ranges.max_offset_deg
    else:
        raise InputError(source, "encounter_type", f"one of {[t.value for t in GENERATED_TYPES]}", encounter_type.value)
    if not tcpa_min > 0:
        raise InputError(source, "tcpa_min", "a positive TCPA", tcpa_min)

    heading_rad = math.radians(own_heading_deg)
    u_nm_per_min = own_speed_kn / 60.0
    vo_n, vo_e = u_nm_per_min * math.cos(heading_rad), u_nm_per_min * math.sin(heading_rad)
    if static:
        course_deg, speed_kn = None, 0.0
        vt_n = vt_e = 0.0
    else:
        course_deg = round((own_heading_deg + rel_course_deg) % 360.0, 1) % 360.0
        speed_kn = round(speed_ratio * own_speed_kn, 1)
        course_rad = math.radians(course_deg)
        vt_n, vt_e = speed_kn / 60.0 * math.cos(course_rad), speed_kn / 60.0 * math.sin(course_rad)
    v_n, v_e = vt_n - vo_n, vt_e - vo_e
    closing_nm_per_min = math.hypot(v_n, v_e)

    needed_min = math.ceil(10.0 * (config.min_range_nm + RANGE_MARGIN_NM) / closing_nm_per_min - 1e-9) / 10.0
    tcpa_eff_min = round(max(tcpa_min, needed_min), 1)
    if tcpa_eff_min > config.max_tcpa_min:
        raise InputError(source, "tcpa_min", f"a start range reachable within max_tcpa_min={config.max_tcpa_min}", tcpa_eff_min)
    line_nm = closing_nm_per_min * tcpa_eff_min
    cap_nm = min(config.dcpa_max_nm, math.floor(100.0 * line_nm * math.tan(math.radians(max_offset_deg)) + 1e-9) / 100.0)
    dcpa_eff_nm = _round(math.copysign(min(abs(dcpa_nm), cap_nm), dcpa_nm), 2)

    # right(v/|v|) = (-v_e, v_n)/|v| in the (north, east) frame: clockwise of the relative track.
    right_n, right_e = -v_e / closing_nm_per_min, v_n / closing_nm_per_min
    north_nm = _round(own_north_nm + dcpa_eff_nm * right_n - v_n * tcpa_eff_min, 2)
    east_nm = _round(own_east_nm + dcpa_eff_nm * right_e - v_e * tcpa_eff_min, 2)

    beta_deg = _relative_bearing_deg(own_north_nm, own_east_nm, own_heading_deg, north_nm, east_nm)
    params = EncounterParams(
        rel_course_deg=None if static else round(rel_course_deg % 360.0, 1) % 360.0,
        speed_ratio=None if static else round(speed_ratio, 2),
        tcpa_min=tcpa_eff_min,
        dcpa_nm=dcpa_eff_nm,
        rel_bearing_deg=round(float(beta_deg), 1) % 360.0,
        range_nm=round(math.hypot(north_nm - own_north_nm, east_nm - own_east_nm), 2),
    )
    return TargetSpec(
        id=target_id, north_nm=north_nm, east_nm=east_nm, course_deg=course_deg, speed_kn=speed_kn,
        static=static, intended_type=encounter_type, params=params,
    )
