"""Generation profiles (`mvff campaign --generation FILE`, `--types`): validated like scenario
files, realism drawn deterministically per encounter, the same for any worker count."""

from __future__ import annotations

import dataclasses
from importlib import resources
from pathlib import Path

import pytest

from harness.campaign import CampaignConfig, run_campaign
from harness.campaign.generation_profile import (GenerationProfile, load_generation_profile, narrow_kinds,
                                                 realism_fields)
from harness.campaign.runner import unit_scenarios
from harness.cli import main
from mvff.errors import InputError

EXAMPLE = Path(str(resources.files("harness.data").joinpath("generation_realism.toml")))


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "gen.toml"
    path.write_text(text)
    return path


def test_the_packaged_example_loads() -> None:
    profile = load_generation_profile(EXAMPLE)
    assert len(profile.kinds()) == 7
    assert profile.realism.current.drift_kn == (0.5, 2.0)
    assert profile.generation_config("x").tcpa_min == (12.0, 30.0)


@pytest.mark.parametrize("text, field", [
    ('types = ["head-on", "crosing-give-way"]', "types"),
    ('typs = ["head-on"]', "typs"),
    ("[realism.current]\ndrift_kn = [2.0, 1.0]", "realism.current.drift_kn"),
    ("[realism.current]\ndrift_kn = [0.5, 40.0]", "realism.current.drift_kn"),
    ("[realism.sensors]\nnoise = [0.0, 1.0]", "realism.sensors.noise"),
    ('[realism.sensors]\nlatency_s = ["1", 2.0]', "realism.sensors.latency_s"),
    ("[realism.ship_size]\nbeam_fraction = [0.1, 0.2]", "realism.ship_size.length_m"),
    ("[ranges]\ntcpa_min = [30.0, 12.0]", "ranges.tcpa_min"),
    ("[ranges]\ndcpa_max_nm = 5.0", "ranges.dcpa_max_nm"),
])
def test_bad_profiles_are_errors_naming_file_and_field(tmp_path: Path, text: str, field: str) -> None:
    path = _write(tmp_path, text)
    with pytest.raises(InputError) as info:
        load_generation_profile(path)
    assert str(path) in str(info.value) and field in str(info.value), str(info.value)


def test_types_narrow_within_the_profile() -> None:
    assert narrow_kinds(("head-on", "static", "multi"), "static,head-on") == ("static", "head-on")
    with pytest.raises(InputError, match="--types"):
        narrow_kinds(("head-on", "static"), "head-on,crossing-give-way")
    with pytest.raises(InputError, match="--types"):
        narrow_kinds(("head-on",), "head-on,head-on")


def test_realism_is_drawn_per_encounter_and_leaves_the_geometry() -> None:
    realism = load_generation_profile(EXAMPLE).realism
    assert realism_fields(realism, 3, 5, 1) == realism_fields(realism, 3, 5, 1)
    assert realism_fields(realism, 3, 5, 1) != realism_fields(realism, 3, 6, 1)
    plain = CampaignConfig(count=7, workers=1)
    real = dataclasses.replace(plain, realism=realism)
    a, b = unit_scenarios(plain, plain.units()[0]), unit_scenarios(real, real.units()[0])
    for s, r in zip(a, b, strict=True):
        assert s.environment is None and r.environment is not None and r.sensors is not None
        assert r.own_ship.length_m is not None and all(o.length_m is not None for o in r.obstacles)
        assert (s.own_ship.heading_deg, s.own_ship.speed_kn) == (r.own_ship.heading_deg, r.own_ship.speed_kn)
        assert [(o.north_nm, o.east_nm) for o in s.obstacles] == [(o.north_nm, o.east_nm) for o in r.obstacles]
        assert r.id != s.id and r.id.startswith(s.id.rsplit("-", 1)[0])
    assert real.name != plain.name


def test_a_profile_without_realism_keeps_the_default_campaign(tmp_path: Path) -> None:
    profile = load_generation_profile(_write(tmp_path, 'types = ["head-on"]'))
    assert profile.realism.is_empty() and profile.kinds() == ("head-on",)
    assert GenerationProfile().generation_config("x") == CampaignConfig().generation


def test_sensor_noise_campaign_is_identical_with_one_and_two_workers(tmp_path: Path) -> None:
    profile = load_generation_profile(_write(tmp_path, """
types = ["head-on", "crossing-give-way"]
[realism.current]
drift_kn = [0.5, 1.5]
[realism.sensors]
position_sigma_nm = [0.02, 0.05]
course_sigma_deg = [1.0, 3.0]
update_interval_s = [5.0, 10.0]
dropout_probability = [0.05, 0.2]
"""))
    base = CampaignConfig(count=4, batch_size=2, navigators=("mvff",), kinds=profile.kinds(),
                          realism=profile.realism, workers=1)
    one = run_campaign(base)
    two = run_campaign(dataclasses.replace(base, workers=2))
    key = lambda r: sorted((s.index, s.run_id, s.passed, s.min_dist_nm, s.colregs_score) for s in r.summaries)  # noqa: E731
    assert key(one) == key(two)
    assert len(one.summaries) == 4


def test_cli_generation_and_types(tmp_path: Path, capsys) -> None:
    bad = _write(tmp_path, "[realism.sensors]\nlatency = [0.0, 1.0]")
    assert main(["campaign", "--generation", str(bad), "--count", "1", "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "realism.sensors.latency" in err
    assert main(["campaign", "--types", "head-on,bogus", "--count", "1", "--workers", "1"]) == 2
    assert "--types" in capsys.readouterr().err
    good = _write(tmp_path, 'types = ["head-on", "static"]\n[realism.current]\ndrift_kn = [1.0, 1.0]')
    code = main(["campaign", "--generation", str(good), "--types", "static", "--count", "2",
                 "--navigator", "track-keeping", "--workers", "1"])
    out = capsys.readouterr().out
    assert code in (0, 1) and "static" in out and "head-on" not in out
