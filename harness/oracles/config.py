"""Every threshold of the oracles and of the COLREG compliance score, with its source.

Distances in nautical miles, times in minutes, angles in degrees. "REFERENCE" below is the
project's collected field facts (sections 2 and 3: COLREG terms, the NTNU/Woerner evaluator
parameters); "Woerner 2018" is K. Woerner et al., "Quantifying protocol evaluation for autonomous
collision avoidance", Autonomous Robots 2018, doi:10.1007/s10514-018-9765-y, whose default weights
are also those of NTNU's open COLAV evaluator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from mvff.errors import InputError


def _check_positive(obj: object, source: str, allow_zero: tuple[str, ...] = ()) -> None:
    for f in fields(obj):  # type: ignore[arg-type]
        value = getattr(obj, f.name)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            continue
        floor_ok = value >= 0.0 if f.name in allow_zero else value > 0.0
        if not (math.isfinite(value) and floor_ok):
            expected = "a finite number >= 0" if f.name in allow_zero else "a finite number > 0"
            raise InputError(source, f.name, expected, value)


@dataclass(frozen=True)
class ColregScoreConfig:
    """Weights and limits of the Woerner-style COLREG compliance score (harness.metrics).

    A score is 1 for an unimpeachable encounter and falls towards 0 with each penalty.
    """

    # Range at CPA below which the safety score starts to fall: the minimum passing distance.
    # Near miss: NTNU's small-vessel ratio near miss / minimum CPA = 50 m / 100 m (REFERENCE 3),
    # applied to the 0.5 nm minimum passing distance -> 0.25 nm.
    near_miss_dist_nm: float = 0.25
    # Safety-score drop across the near-miss band and across the collision band (Woerner 2018
    # gamma_nm, gamma_col; their sum is 1 so a collision scores 0).
    near_miss_weight: float = 0.4
    collision_weight: float = 0.6
    # Heading change below which nothing was done (REFERENCE 3: minimum detectable change 2 deg).
    min_detectable_change_deg: float = 2.0
    # Starboard change that fully counts as "a starboard manoeuvre" (REFERENCE 3: 10 deg).
    starboard_manoeuvre_limit_deg: float = 10.0
    # Head-on weights (REFERENCE 3): non-starboard manoeuvre 0.4, starboard-to-starboard pass 0.6;
    # delayed action 0.2 (Woerner 2018 default gamma_delay for Rule 14).
    head_on_non_starboard_weight: float = 0.4
    head_on_starboard_to_starboard_weight: float = 0.6
    head_on_delay_weight: float = 0.2
    # Largest penalty of a non-apparent give-way manoeuvre (Woerner 2018 / Minne R_max 0.5).
    non_apparent_weight: float = 0.5
    # Passing ahead of the vessel one gives way to: crossing 0.5, overtaking 0.3 (Woerner 2018);
    # "ahead" in overtaking = own ship within 45 deg of the overtaken vessel's bow at CPA.
    crossing_ahead_weight: float = 0.5
    overtaking_ahead_weight: float = 0.3
    overtaking_ahead_limit_deg: float = 45.0
    # Stand-on course change penalty, reached at the readily-apparent 30 deg (REFERENCE 3: 0.5).
    stand_on_course_change_weight: float = 0.5
    # Stand-on speed change penalty (Woerner 2018 R_max 0.5), reached at the readily apparent
    # speed change of half the original speed (REFERENCE 3: speed reduction to 0.5).
    stand_on_speed_change_weight: float = 0.5
    apparent_speed_change_fraction: float = 0.5
    # Stand-on turning to port during a crossing (Rule 17(c); Minne's weight 0.7).
    stand_on_port_turn_weight: float = 0.7

    def __post_init__(self) -> None:
        _check_positive(self, "ColregScoreConfig")
        if self.near_miss_weight + self.collision_weight > 1.0 + 1e-12:
            raise InputError("ColregScoreConfig", "near_miss_weight + collision_weight",
                             "a sum <= 1", self.near_miss_weight + self.collision_weight)


@dataclass(frozen=True)
class OracleConfig:
    """Thresholds of every oracle. Frozen; pass a modified copy (dataclasses.replace) to vary one.

    Time windows (all per run and target, over the run's active steps):
    - entry: the first step at which the target's range is <= the scenario's collision-avoidance
      circle radius (`own_ship.navigator.ca_radius_nm`, 4 nm by default, the paper's value);
    - CPA: the first step of the achieved minimum range;
    - encounter window: entry .. CPA inclusive (the target is inside the circle at both ends and
      not yet passed).
    """

    # Achieved range at or below which two vessels have collided: about one length of a
    # 185 m ship (project brief; NTNU's small-vessel evaluator uses 30 m, REFERENCE 3).
    collision_dist_nm: float = 0.1
    # Minimum acceptable passing distance (Rule 8(d) "safe distance"): REFERENCE 3, open-sea
    # practice "0.5 nm is close quarters" (safe passing distances of 1-2 nm are common).
    min_passing_dist_nm: float = 0.5
    # A heading change of more than this, relative to the heading at entry, is an action
    # ("first turn" detection threshold of the project brief; 2.5x REFERENCE 3's minimum
    # detectable change of 2 deg so that track-keeping corrections do not count).
    action_detect_deg: float = 5.0
    # Port change relative to the entry heading tolerated before the give-way target is passed.
    port_tolerance_deg: float = 5.0
    # Course change large enough to be readily apparent (Rule 8(b); REFERENCE 3: 30 deg).
    readily_apparent_deg: float = 30.0
    # Rule 16 "early": the first action must come while the TCPA is still at least this. At the
    # paper's speeds (15 kn each) a head-on target enters the 4 nm circle at TCPA 8 min and a
    # 90 deg crossing at 11 min; 6 min (3 nm head-on) leaves a navigator that acts on entry
    # 2 min of slack for the turn to exceed the detection threshold, yet fails one that waits
    # until close quarters.
    early_tcpa_min: float = 6.0
    # Rule 17(a)(i): stand-on keeps course and speed; heading changes up to this (relative to
    # the entry heading) are course keeping (2.5x the 2 deg minimum detectable change, REFERENCE
    # 3, for a P-controlled ship's oscillation about the track), far below the 30 deg that others
    # would notice.
    stand_on_course_tol_deg: float = 5.0
    # Speed change (fraction of the surge speed at entry) still "keeping speed": one fifth of
    # the readily apparent reduction to 0.5 (REFERENCE 3), above the speed loss of small turns.
    stand_on_speed_tol_fraction: float = 0.1
    # The stand-on obligation ends (Rule 17(a)(ii)/(b)) at the first step where the give-way
    # vessel's action is overdue, i.e. the TCPA is below the Rule 16 deadline above, or
    # collision is imminent: range below twice the minimum passing distance (1 nm, 2 min at a
    # 30 kn closing speed).
    stand_on_overdue_tcpa_min: float = 6.0
    stand_on_imminent_range_nm: float = 1.0
    # Return to track: |cross-track| <= return_xte_nm at some step within return_within_min after
    # the CPA of the last target that entered the circle. 0.5 nm is the paper's waypoint
    # acceptance radius; 20 min is about twice the time a 15 kn ship needs to recover 2 nm on a
    # 45 deg intercept (2 / (0.25 sin 45) ~ 11 min).
    return_xte_nm: float = 0.5
    return_within_min: float = 20.0
    # Floating-point slack for the rudder angle and rate limits of the ship model spec.
    rudder_tolerance_deg: float = 1e-6
    # Rule 13 lets the overtaking vessel pass on either side, so the starboard-first and
    # no-port-turn oracles apply to head-on and crossing give-way encounters only unless this
    # is set.
    starboard_rule_for_overtaking: bool = False
    score: ColregScoreConfig = field(default_factory=ColregScoreConfig)

    def __post_init__(self) -> None:
        _check_positive(self, "OracleConfig")
        if self.collision_dist_nm >= self.min_passing_dist_nm:
            raise InputError("OracleConfig", "collision_dist_nm",
                             f"less than min_passing_dist_nm ({self.min_passing_dist_nm})",
                             self.collision_dist_nm)
        if self.score.near_miss_dist_nm <= self.collision_dist_nm or \
                self.score.near_miss_dist_nm >= self.min_passing_dist_nm:
            raise InputError("OracleConfig", "score.near_miss_dist_nm",
                             "between collision_dist_nm and min_passing_dist_nm",
                             self.score.near_miss_dist_nm)
