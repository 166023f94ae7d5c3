"""Generation profiles (`mvff campaign --generation FILE`, `--types`): validated like scenario
files, realism drawn deterministically per encounter, the same for any worker count."""

from __future__ import annotations

import dataclasses
from importlib import resources
from pathlib import Path

import pytest

from harness.campaign import CampaignConfig, run_campaign
from harness.campaign.generation_profile import (GenerationProfile, Realism, load_generation_profile, narrow_kinds,
                                                 realism_fields)
from harness.campaign.runner import unit_scenarios
from harness.cli import main
from mvff.errors import InputError

pytestmark = pytest.mark.slow  # slow tier: realistic campaigns with one and two workers

EXAMPLE = Path(str(resources.files("harness.data").joinpath("generation_realism.toml")))


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "gen.toml"
    path.write_text(text)
    return path


def _assert_rejected_naming_file_and_field(tmp_path: Path, text: str, field: str) -> None:
    path = _write(tmp_path, text)
    with pytest.raises(InputError) as info:
        load_generation_profile(path)
    assert str(path) in str(info.value) and field in str(info.value), str(info.value)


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
    _assert_rejected_naming_file_and_field(tmp_path, text, field)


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


# --- reactive targets ([realism.reactive]) ---------------------------------------------------


@pytest.mark.parametrize("text, field", [
    ('[realism.reactive]\nnavigator = "mvf"', "realism.reactive.navigator.kind"),
    ("[realism.reactive]\nprobability = 1.5", "realism.reactive.probability"),
    ('[realism.reactive]\nnavigators = "own-ship"', "realism.reactive.navigators"),
    ('[realism.reactive]\nprobability = "0.5"', "realism.reactive.probability"),
    ('[realism.reactive.navigator]\nkind = "mvff"\nca_radius = 3.0', "realism.reactive.navigator.ca_radius"),
    ('[realism.reactive.navigator]\nkind = "sbmpc"\nparams = { no_such_param = 1 }',
     "realism.reactive.navigator.params"),
    ('[realism.reactive.navigator]\nkind = "mvff"\nrule_base = "nope"', "realism.reactive.navigator.rule_base"),
])
def test_bad_reactive_factors_are_errors_naming_file_and_field(tmp_path: Path, text: str, field: str) -> None:
    _assert_rejected_naming_file_and_field(tmp_path, text, field)


def _reactive(tmp_path: Path, body: str) -> GenerationProfile:
    return load_generation_profile(_write(tmp_path, "[realism.reactive]\n" + body))


def _scenarios(config: CampaignConfig) -> list:
    """The campaign's scenarios (its first navigator's) in encounter index order."""
    by_index = {}
    for unit in config.units():
        if unit.navigator == config.navigators[0]:
            by_index.update(zip(unit.indices, unit_scenarios(config, unit)))
    return [by_index[k] for k in sorted(by_index)]


def _navigators(config: CampaignConfig) -> list[list[str | None]]:
    return [[o.navigator.kind if o.navigator else None for o in s.obstacles] for s in _scenarios(config)]


def test_reactive_targets_get_own_ships_navigator_or_the_given_one(tmp_path: Path) -> None:
    own = _reactive(tmp_path, 'navigator = "own-ship"').realism
    given = _reactive(tmp_path, 'navigator = "track-keeping"').realism
    for nav in ("mvff", "sbmpc"):
        for s in _scenarios(CampaignConfig(count=14, workers=1, navigators=(nav,), realism=own)):
            for o in s.obstacles:
                if o.kind.value == "moving":
                    assert o.navigator == s.own_ship.navigator and o.navigator.kind == nav
                else:
                    assert o.navigator is None
        names = _navigators(CampaignConfig(count=14, workers=1, navigators=(nav,), realism=given))
        assert {n for ns in names for n in ns} == {"track-keeping", None}
    table = load_generation_profile(_write(tmp_path, '[realism.reactive.navigator]\nkind = "mvff"\n'
                                                     'rule_base = "ruspini"\nca_radius_nm = 3.0'))
    config = CampaignConfig(count=1, workers=1, navigators=("sbmpc",), realism=table.realism)
    (s,) = unit_scenarios(config, config.units()[0])
    assert s.own_ship.navigator.kind == "sbmpc"
    assert (s.obstacles[0].navigator.kind, s.obstacles[0].navigator.rule_base,
            s.obstacles[0].navigator.ca_radius_nm) == ("mvff", "ruspini", 3.0)


def test_reactive_share_is_drawn_per_moving_target_reproducibly(tmp_path: Path) -> None:
    half = _reactive(tmp_path, "probability = 0.5").realism
    config = CampaignConfig(count=210, workers=1, navigators=("mvff",), kinds=("multi",), realism=half)
    first = _navigators(config)
    assert first == _navigators(config)          # the same for the same seed
    assert first != _navigators(dataclasses.replace(config, seed=1))
    # Per encounter, not per campaign: encounter 5 of a campaign of 210 is encounter 5 of one of 7.
    assert _navigators(dataclasses.replace(config, count=7, batch_size=3)) == first[:7]
    moving = [(k, j) for k, s in enumerate(_scenarios(dataclasses.replace(config, realism=None)))
              for j, o in enumerate(s.obstacles) if o.kind.value == "moving"]
    navigating = sum(first[k][j] is not None for k, j in moving)
    # 210 multi encounters hold ~400 moving targets: a share of 0.5 lies within 0.40-0.60 unless
    # the draws are broken (5 standard deviations).
    assert 0.40 * len(moving) < navigating < 0.60 * len(moving), (navigating, len(moving))
    assert all(first[k][j] is None for k, ns in enumerate(first) for j, _ in enumerate(ns) if (k, j) not in moving)
    none = _reactive(tmp_path, "probability = 0.0").realism
    assert all(n is None for ns in _navigators(dataclasses.replace(config, realism=none)) for n in ns)


def test_reactive_leaves_geometry_and_the_other_factors_draws(tmp_path: Path) -> None:
    base = load_generation_profile(EXAMPLE).realism
    without = base.model_copy(update={"reactive": None})
    a = CampaignConfig(count=7, workers=1, navigators=("mvff",), realism=without)
    b = dataclasses.replace(a, realism=base)
    for s, r in zip(unit_scenarios(a, a.units()[0]), unit_scenarios(b, b.units()[0]), strict=True):
        assert (s.environment, s.sensors) == (r.environment, r.sensors)
        assert s.own_ship == r.own_ship
        for o, p in zip(s.obstacles, r.obstacles, strict=True):
            assert o.model_dump(exclude={"navigator"}) == p.model_dump(exclude={"navigator"})
            assert o.navigator is None and (p.navigator is not None) == (p.kind.value == "moving")
        assert (s.id == r.id) == all(o.navigator is None for o in r.obstacles)
    assert a.name != b.name


def test_a_profile_without_reactive_keeps_its_campaign_names() -> None:
    # The names the README's realism matrix quotes for its current / sensor rows.
    realism = load_generation_profile(EXAMPLE).realism
    current = Realism(current=realism.current)
    assert "reactive" not in current.model_dump(mode="json")
    assert CampaignConfig(profile="ci", count=70, navigators=("mvff",), realism=current).name == "ci-s0-n70-g9fa57804"


def test_cli_reports_a_bad_reactive_navigator(tmp_path: Path, capsys) -> None:
    bad = _write(tmp_path, '[realism.reactive]\nnavigator = "no.such.module:Navigator"')
    assert main(["campaign", "--generation", str(bad), "--count", "1", "--workers", "1"]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "realism.reactive.navigator.kind" in err


def test_reactive_campaign_is_identical_with_one_and_two_workers_and_stores_every_ship(tmp_path: Path) -> None:
    from harness.storage import query

    profile = load_generation_profile(_write(tmp_path, """
types = ["head-on", "crossing-stand-on", "multi"]
[realism.reactive]
probability = 0.7
"""))
    base = CampaignConfig(count=3, batch_size=2, navigators=("mvff",), kinds=profile.kinds(),
                          realism=profile.realism, workers=1, out=tmp_path / "one", mcap="none")
    one = run_campaign(base)
    two = run_campaign(dataclasses.replace(base, workers=2, out=tmp_path / "two"))
    key = lambda r: sorted((s.index, s.run_id, s.passed, s.min_dist_nm, s.colregs_score) for s in r.summaries)  # noqa: E731
    assert key(one) == key(two) and len(one.summaries) == 3
    sql = "SELECT run_id, scenario_id, passed, min_dist_nm FROM runs ORDER BY run_id"
    stored = [query(tmp_path / d / "dataset", sql).to_dict("records") for d in ("one", "two")]
    assert stored[0] == stored[1]
    navigating = sum(o.navigator is not None for s in _scenarios(base) for o in s.obstacles)
    assert navigating > 0
    # Own ship's run of each encounter and one run per navigating target (its view).
    assert len(stored[0]) == 3 + navigating
    assert sum("." in r["scenario_id"] for r in stored[0]) == navigating


def test_cli_campaign_with_reactive_targets(tmp_path: Path, capsys) -> None:
    from harness.storage import query

    good = _write(tmp_path, 'types = ["head-on"]\n[realism.reactive]\nnavigator = "track-keeping"')
    code = main(["campaign", "--generation", str(good), "--count", "1", "--navigator", "mvff", "--workers", "1",
                 "--out", str(tmp_path / "out"), "--mcap", "none"])
    captured = capsys.readouterr()
    assert code in (0, 1) and "head-on" in captured.out and "stored 2 new run(s)" in captured.err, captured.err
    runs = query(tmp_path / "out" / "dataset", "SELECT scenario_id, navigator FROM runs ORDER BY scenario_id")
    own, target = runs.to_dict("records")
    assert own["navigator"] == "mvff" and target["navigator"] == "track-keeping"
    assert target["scenario_id"] == own["scenario_id"] + ".t1"
