"""Oracle profiles: every threshold of the oracles and of the COLREG compliance score.

A profile is a TOML file validated by the pydantic models below, as strictly as a scenario file:
unknown keys, missing keys, non-finite or non-positive numbers and inconsistent thresholds are
errors that name the file and the field. The numbers live in the profile file only; the default
profile is `harness/data/oracles_default.toml`, where each number carries its source. `mvff run`,
`mvff campaign` and `mvff nightly` take another one with `--oracles FILE`; every stored run
records the profile's name and hash (`OracleConfig.hash`, over the thresholds, not the name).

Distances in nautical miles, times in minutes, angles in degrees.
"""

from __future__ import annotations

import hashlib
import json
from enum import Enum
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Annotated, Any

from pydantic import Field, model_validator

from mvff.errors import FieldsError, InputError, parse_toml, read_input_bytes, validate_model
from mvff.scenario import SCENARIO_ID_PATTERN, Number
from mvff.strict import StrictModel

DEFAULT_PROFILE_RESOURCE = "oracles_default.toml"

# Numbers as strict as a scenario file's: no bool, no numeric string (mvff.scenario.Number).
Positive = Annotated[Number, Field(gt=0.0, allow_inf_nan=False)]
NonNegative = Annotated[Number, Field(ge=0.0, allow_inf_nan=False)]
Weight = Annotated[Number, Field(gt=0.0, le=1.0, allow_inf_nan=False)]


class _Strict(StrictModel):
    """Oracle profile tables: immutable, no unknown key, no NaN (mvff.strict)."""


class ColregScoreConfig(_Strict):
    """Weights and limits of the Woerner-style COLREG compliance score (harness.metrics).

    A score is 1 for an unimpeachable encounter and falls towards 0 with each penalty. The
    meaning and source of each field is in the default profile file.
    """

    near_miss_dist_nm: Positive
    near_miss_weight: Weight
    collision_weight: Weight
    min_detectable_change_deg: Positive
    starboard_manoeuvre_limit_deg: Positive
    head_on_non_starboard_weight: Weight
    head_on_starboard_to_starboard_weight: Weight
    head_on_delay_weight: Weight
    non_apparent_weight: Weight
    crossing_ahead_weight: Weight
    overtaking_ahead_weight: Weight
    overtaking_ahead_limit_deg: Annotated[Number, Field(gt=0.0, le=180.0, allow_inf_nan=False)]
    stand_on_course_change_weight: Weight
    stand_on_speed_change_weight: Weight
    apparent_speed_change_fraction: Annotated[Number, Field(gt=0.0, le=1.0, allow_inf_nan=False)]
    stand_on_port_turn_weight: Weight

    @model_validator(mode="after")
    def _weights_sum(self) -> "ColregScoreConfig":
        if self.near_miss_weight + self.collision_weight > 1.0 + 1e-12:
            raise ValueError("near_miss_weight + collision_weight must be <= 1, got "
                             f"{self.near_miss_weight + self.collision_weight}")
        return self


class CollisionRule(str, Enum):
    """How the no-collision oracle and the `collision` metric decide that two ships collided."""

    CENTRE_DISTANCE = "centre-distance"  # centres within collision_dist_nm (ships as points)
    HULL_OVERLAP = "hull-overlap"        # the ships' rectangles (length x beam, on their headings) touch
    SHIP_DOMAIN = "ship-domain"          # the target's centre enters own ship's elliptical domain


class CollisionConfig(_Strict):
    """The collision rule (harness.oracles.collision) and what it needs. Only the centre-distance
    rule reads `collision_dist_nm`; the other two judge a clearance whose limit is 0 nm.

    assumed_length_m / assumed_beam_m: the hull of a ship whose scenario gives no length_m and
    beam_m. domain_ahead_lengths / domain_abeam_lengths: semi-axes of own ship's elliptical domain
    along and across its heading, in own ship lengths, centred on own ship.
    """

    rule: CollisionRule = CollisionRule.CENTRE_DISTANCE
    assumed_length_m: Annotated[Number, Field(gt=0.0, le=500.0, allow_inf_nan=False)] = 185.0
    assumed_beam_m: Annotated[Number, Field(gt=0.0, le=100.0, allow_inf_nan=False)] = 30.0
    domain_ahead_lengths: Annotated[Number, Field(gt=0.0, le=50.0, allow_inf_nan=False)] = 4.0
    domain_abeam_lengths: Annotated[Number, Field(gt=0.0, le=50.0, allow_inf_nan=False)] = 1.6

    @model_validator(mode="after")
    def _beam_within_length(self) -> "CollisionConfig":
        if self.assumed_beam_m > self.assumed_length_m:
            raise ValueError(f"assumed_beam_m ({self.assumed_beam_m}) must not exceed assumed_length_m "
                             f"({self.assumed_length_m})")
        return self

    def describe(self, collision_dist_nm: float) -> str:
        """One line for reports: which rule judged collisions, with its numbers."""
        if self.rule is CollisionRule.CENTRE_DISTANCE:
            return f"centre distance <= {collision_dist_nm:g} nm"
        if self.rule is CollisionRule.HULL_OVERLAP:
            return (f"hull overlap (length x beam rectangles on the headings; ships without a size: "
                    f"{self.assumed_length_m:g} m x {self.assumed_beam_m:g} m)")
        return (f"ship domain (ellipse {self.domain_ahead_lengths:g} x {self.domain_abeam_lengths:g} own "
                f"lengths, semi-axes along x across the heading; own ship without a size: "
                f"{self.assumed_length_m:g} m)")


class OracleConfig(_Strict):
    """An oracle profile. Frozen; `with_changes(...)` gives a validated copy with some fields
    changed.

    Windows (per run and target, over the run's active steps; harness.oracles.analysis):
    - risk: the situation poses a risk of collision at a step when 0 <= TCPA <= risk_tcpa_min and
      DCPA < risk_dcpa_nm, or when the range is <= risk_range_nm. It is judged on the
      counterfactual (own ship without avoidance) and on the actual run, whichever comes first;
      it never reads the navigator's parameters;
    - judging window: from the first risk step to the CPA (first step of the achieved minimum
      range) inclusive;
    - stand-on obligation: judging-window steps before the in-extremis point, the first step
      where TCPA < stand_on_overdue_tcpa_min or range < stand_on_imminent_range_nm (Rule
      17(a)(ii): from there own ship may act);
    - stand-on must-act point (Rule 17(b)): the first judging-window step where, had own ship
      stood on, TCPA < stand_on_must_act_tcpa_min or range < stand_on_must_act_range_nm (the
      CPA at the latest); own ship must have acted by then when the give-way vessel has not.
    """

    name: Annotated[str, Field(pattern=SCENARIO_ID_PATTERN)]
    description: str = ""
    collision_dist_nm: Positive
    min_passing_dist_nm: Positive
    risk_tcpa_min: Positive
    risk_dcpa_nm: Positive
    risk_range_nm: Positive
    action_detect_deg: Positive
    port_tolerance_deg: Positive
    readily_apparent_deg: Annotated[Number, Field(gt=0.0, le=180.0, allow_inf_nan=False)]
    early_tcpa_min: Positive
    stand_on_course_tol_deg: Positive
    stand_on_speed_tol_fraction: Annotated[Number, Field(gt=0.0, lt=1.0, allow_inf_nan=False)]
    stand_on_overdue_tcpa_min: NonNegative
    stand_on_imminent_range_nm: NonNegative
    stand_on_must_act_tcpa_min: NonNegative
    stand_on_must_act_range_nm: NonNegative
    return_xte_nm: Positive
    return_within_min: Positive
    rudder_tolerance_deg: Positive
    starboard_rule_for_overtaking: bool
    score: ColregScoreConfig
    # Optional, so profiles written before it stay valid: the centre-distance rule by default.
    collision: CollisionConfig = CollisionConfig()

    @model_validator(mode="after")
    def _consistent(self) -> "OracleConfig":
        if self.collision_dist_nm >= self.min_passing_dist_nm:
            raise ValueError(f"collision_dist_nm ({self.collision_dist_nm}) must be less than "
                             f"min_passing_dist_nm ({self.min_passing_dist_nm})")
        near = self.score.near_miss_dist_nm
        if not self.collision_dist_nm < near < self.min_passing_dist_nm:
            raise ValueError(f"score.near_miss_dist_nm ({near}) must lie between collision_dist_nm "
                             f"and min_passing_dist_nm")
        if self.action_detect_deg >= self.readily_apparent_deg:
            raise ValueError(f"action_detect_deg ({self.action_detect_deg}) must be less than "
                             f"readily_apparent_deg ({self.readily_apparent_deg})")
        if self.stand_on_must_act_tcpa_min > self.stand_on_overdue_tcpa_min:
            raise FieldsError(("stand_on_must_act_tcpa_min", "stand_on_overdue_tcpa_min"),
                              f"stand_on_must_act_tcpa_min ({self.stand_on_must_act_tcpa_min}) must not exceed "
                              f"stand_on_overdue_tcpa_min ({self.stand_on_overdue_tcpa_min}): Rule 17(b)'s "
                              "must-act point comes no earlier than 17(a)(ii)'s may-act point")
        if self.stand_on_must_act_range_nm > self.stand_on_imminent_range_nm:
            raise FieldsError(("stand_on_must_act_range_nm", "stand_on_imminent_range_nm"),
                              f"stand_on_must_act_range_nm ({self.stand_on_must_act_range_nm}) must not exceed "
                              f"stand_on_imminent_range_nm ({self.stand_on_imminent_range_nm}): Rule 17(b)'s "
                              "must-act point comes no earlier than 17(a)(ii)'s may-act point")
        if self.early_tcpa_min > self.risk_tcpa_min:
            raise ValueError(f"early_tcpa_min ({self.early_tcpa_min}) must not exceed risk_tcpa_min "
                             f"({self.risk_tcpa_min}): an action cannot be early before the risk exists")
        return self

    def thresholds(self) -> dict[str, Any]:
        """Every threshold (the profile without its name and description)."""
        data = self.model_dump(mode="json", exclude={"name", "description"})
        # Under the centre-distance rule the collision table judges nothing beyond
        # collision_dist_nm: left out, so the hash of every profile before it stays.
        if self.collision.rule is CollisionRule.CENTRE_DISTANCE:
            del data["collision"]
        return data

    @property
    def hash(self) -> str:
        """12 hex of the SHA-256 of the thresholds: equal for profiles that judge alike."""
        text = json.dumps(self.thresholds(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:12]

    def with_changes(self, source: str = "OracleConfig", **changes: Any) -> "OracleConfig":
        """A validated copy with some fields changed (`score` takes a dict of score fields)."""
        data = self.model_dump(mode="python")
        score = changes.pop("score", None)
        if score is not None:
            data["score"] = {**data["score"], **dict(score)}
        return oracle_config_from_dict({**data, **changes}, source)


def oracle_config_from_dict(data: dict[str, Any], source: str = "<dict>") -> OracleConfig:
    return validate_model(OracleConfig, data, source)


def load_oracle_profile(path: str | Path) -> OracleConfig:
    """Read and validate an oracle profile TOML file; InputError names the file and field."""
    raw = read_input_bytes(path, "a readable oracle profile (TOML)")
    return _parse_profile(raw, str(path))


def _parse_profile(raw: bytes, source: str) -> OracleConfig:
    # The one TOML reader of inputs (mvff.errors.parse_toml): deep nesting and huge integers
    # are input errors there, not RecursionError / ValueError.
    return oracle_config_from_dict(parse_toml(raw, source), source)


@lru_cache(maxsize=1)
def default_oracle_config() -> OracleConfig:
    """The packaged default profile (immutable, so it is read once)."""
    raw = resources.files("harness.data").joinpath(DEFAULT_PROFILE_RESOURCE).read_bytes()
    return _parse_profile(raw, f"harness/data/{DEFAULT_PROFILE_RESOURCE}")


def oracle_profile_option(path: str | Path | None) -> OracleConfig:
    """The profile of a command's `--oracles FILE` option (the default profile without one)."""
    return default_oracle_config() if path is None else load_oracle_profile(path)
