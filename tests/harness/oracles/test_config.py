import tomllib
from importlib import resources

import pydantic
import pytest

from harness.oracles import OracleConfig, default_oracle_config, load_oracle_profile
from harness.oracles.config import DEFAULT_PROFILE_RESOURCE
from mvff.errors import InputError


def _default_text() -> str:
    return resources.files("harness.data").joinpath(DEFAULT_PROFILE_RESOURCE).read_text()


def test_default_profile_is_the_packaged_file():
    c = default_oracle_config()
    assert c.name == "default"
    assert (c.collision_dist_nm, c.min_passing_dist_nm, c.action_detect_deg) == (0.1, 0.5, 5.0)
    assert (c.readily_apparent_deg, c.early_tcpa_min, c.port_tolerance_deg) == (30.0, 6.0, 5.0)
    assert (c.risk_tcpa_min, c.risk_dcpa_nm, c.risk_range_nm) == (12.0, 2.0, 2.0)
    assert c.score.stand_on_course_change_weight == 0.5
    assert c == OracleConfig.model_validate(tomllib.loads(_default_text()))


def test_every_number_of_the_default_profile_has_a_comment_above_it():
    lines = _default_text().splitlines()
    for k, line in enumerate(lines):
        if "=" in line and not line.startswith("#") and line.split("=")[0].strip() not in ("name", "description"):
            above = k - 1
            while above >= 0 and lines[above].strip() and not lines[above].startswith("#") and "=" in lines[above]:
                above -= 1            # a group of keys shares the comment above the group
            assert above >= 0 and lines[above].startswith("#"), f"no source comment for: {line}"


def test_frozen():
    with pytest.raises(pydantic.ValidationError):
        default_oracle_config().min_passing_dist_nm = 1.0  # type: ignore[misc]


def test_hash_follows_the_thresholds_not_the_name():
    c = default_oracle_config()
    assert c.with_changes(name="renamed", description="x").hash == c.hash
    assert c.with_changes(readily_apparent_deg=20.0).hash != c.hash


@pytest.mark.parametrize("field,value", [("min_passing_dist_nm", -1.0),
                                         ("early_tcpa_min", float("nan")),
                                         ("return_within_min", 0.0)])
def test_rejects_non_positive_or_non_finite(field, value):
    with pytest.raises(InputError) as err:
        default_oracle_config().with_changes(**{field: value})
    assert err.value.field == field and err.value.source == "OracleConfig"


def test_rejects_inconsistent_thresholds():
    with pytest.raises(InputError, match="collision_dist_nm"):
        default_oracle_config().with_changes(collision_dist_nm=0.6)
    with pytest.raises(InputError, match="early_tcpa_min"):
        default_oracle_config().with_changes(early_tcpa_min=20.0)
    with pytest.raises(InputError, match="near_miss_weight"):
        default_oracle_config().with_changes(score={"near_miss_weight": 0.5, "collision_weight": 0.6})


def test_profile_file_unknown_key_is_an_error_naming_file_and_field(tmp_path):
    path = tmp_path / "strict.toml"
    path.write_text(_default_text().replace("min_passing_dist_nm = 0.5", "min_passing_dist_nm = 0.5\nmin_pasing_nm = 1.0"))
    with pytest.raises(InputError) as err:
        load_oracle_profile(path)
    assert err.value.source == str(path) and err.value.field == "min_pasing_nm"
    assert "unknown" in err.value.expected


def test_profile_file_missing_key_and_bad_toml(tmp_path):
    path = tmp_path / "missing.toml"
    path.write_text(_default_text().replace("risk_tcpa_min = 12.0", ""))
    with pytest.raises(InputError) as err:
        load_oracle_profile(path)
    assert err.value.field == "risk_tcpa_min"
    bad = tmp_path / "bad.toml"
    bad.write_text("name = ")
    with pytest.raises(InputError, match="valid TOML"):
        load_oracle_profile(bad)
    with pytest.raises(InputError, match="readable"):
        load_oracle_profile(tmp_path / "nope.toml")


def test_profile_file_round_trip(tmp_path):
    path = tmp_path / "strict.toml"
    path.write_text(_default_text().replace('name = "default"', 'name = "strict"')
                    .replace("readily_apparent_deg = 30.0", "readily_apparent_deg = 35.0"))
    c = load_oracle_profile(path)
    assert c.name == "strict" and c.readily_apparent_deg == 35.0
    assert c == default_oracle_config().with_changes(name="strict", readily_apparent_deg=35.0)


def test_the_must_act_point_comes_no_earlier_than_the_may_act_point():
    with pytest.raises(InputError) as err:
        default_oracle_config().with_changes(stand_on_must_act_tcpa_min=6.5)
    assert "stand_on_must_act_tcpa_min" in err.value.field and "stand_on_overdue_tcpa_min" in err.value.field
    with pytest.raises(InputError, match="stand_on_imminent_range_nm"):
        default_oracle_config().with_changes(stand_on_must_act_range_nm=1.5)
    same = default_oracle_config().with_changes(stand_on_must_act_tcpa_min=6.0, stand_on_must_act_range_nm=1.0)
    assert same.hash != default_oracle_config().hash
