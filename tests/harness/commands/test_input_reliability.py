"""Issue 25's input reproducers: exit 2 (never 3) naming the file and field for oracle profiles,
situations and generation profiles; every input's errors in one pass; the size bound counts
navigating targets; ids from files never reach the terminal raw; exact step counts."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from harness.cli import EXIT_BAD_INPUT, main

ROOT = Path(__file__).resolve().parents[3]
FIG23 = ROOT / "scenarios" / "paper" / "paper-c-fig23.toml"
HEAD_ON = ROOT / "tests" / "data" / "trafficgen" / "tg_head_on.json"
ORACLES = ROOT / "harness" / "data" / "oracles_default.toml"


def _run(args, capsys) -> tuple[int, str, str]:
    code = main(args)
    out = capsys.readouterr()
    return code, out.out, out.err


def _short(tmp_path: Path, name="short.toml", extra: str = "") -> Path:
    path = tmp_path / name
    path.write_text(FIG23.read_text().replace("duration_min = 150.0", "duration_min = 3.0") + extra)
    return path


# --- item 9: the oracle profile goes through the one input reader ------------------------------


@pytest.mark.parametrize("extra, words", [
    ("\ndeep = " + "[" * 500 + "]" * 500 + "\n", "nested less deeply"),
    ("\nhuge = " + "7" * 5000 + "\n", "valid TOML numbers"),
])
def test_oracle_profile_parser_failures_are_exit_2(tmp_path, capsys, extra, words):
    """Before: RecursionError and ValueError, exit 3."""
    profile = tmp_path / "oracles.toml"
    profile.write_text(ORACLES.read_text() + extra)
    code, _, err = _run(["run", str(_short(tmp_path)), "--oracles", str(profile)], capsys)
    assert code == EXIT_BAD_INPUT
    assert str(profile) in err and words in err and "Traceback" not in err


def _slow_situation(tmp_path: Path) -> Path:
    data = json.loads(HEAD_ON.read_text())
    data["ownShip"]["initial"]["sog"] = 1e-308
    for point in data["ownShip"]["waypoints"]:
        if "leg" in point:
            point["leg"]["sog"] = 1e-308
    path = tmp_path / "slow.json"
    path.write_text(json.dumps(data))
    return path


def test_a_crawling_own_ship_situation_is_not_an_overflow(tmp_path, capsys):
    """Before: OverflowError in situation_to_scenario's duration, via run and import (exit 3)."""
    from harness.interop import load_situation

    situation = _slow_situation(tmp_path)
    scenario = load_situation(situation)
    assert scenario.duration_min == 240.0          # the import cap, not infinity
    code, _, err = _run(["import", str(situation), "-o", str(tmp_path / "s.toml")], capsys)
    assert code == 0, err


@pytest.mark.parametrize("ranges, field", [
    ("own_speed_kn = [1e20, 1e20]", "ranges.own_speed_kn"),
    ("tcpa_min = [1e-9, 1e-9]", "ranges.tcpa_min"),
    ("own_speed_kn = [40.0, 45.0]", "ranges.own_speed_kn"),      # item 11: valid-looking, invalid encounters
    ("own_speed_kn = [30.06, 30.09]", "ranges.own_speed_kn"),
])
def test_generation_ranges_are_checked_against_what_they_produce(tmp_path, capsys, ranges, field):
    """Before: `high is out of bounds`, `low > high` (exit 3), and for [40, 45] an error from
    encounter_to_scenario naming neither the file nor ranges.*."""
    profile = tmp_path / "gen.toml"
    profile.write_text(f"[ranges]\n{ranges}\n")
    code, _, err = _run(["campaign", "--count", "3", "--workers", "1", "--generation", str(profile)], capsys)
    assert code == EXIT_BAD_INPUT
    assert str(profile) in err and f"field '{field}'" in err and "Traceback" not in err


def test_the_highest_own_speed_allowed_generates_valid_encounters():
    from harness.campaign.generate import generate_encounters
    from harness.encounters import GenerationConfig
    from harness.encounters.situation import encounter_to_scenario

    config = GenerationConfig(own_speed_kn=(29.0, 30.0))
    kinds = ("head-on", "crossing-give-way", "crossing-stand-on", "overtaking-give-way", "overtaking-stand-on")
    for enc in generate_encounters(40, 3, types=kinds, config=config):
        encounter_to_scenario(enc)                     # raises if a target is faster than 60 kn


# --- item 12: every input's errors in one pass ------------------------------------------------


def test_a_bad_oracle_profile_does_not_hide_bad_scenario_files(tmp_path, capsys):
    profile = tmp_path / "oracles.toml"
    profile.write_text(ORACLES.read_text() + "\nno_such_threshold = 1\n")
    files = [_short(tmp_path, f"bad{i}.toml", f"\nunknown_{i} = 1\n") for i in range(3)]
    code, _, err = _run(["run", *map(str, files), "--oracles", str(profile)], capsys)
    assert code == EXIT_BAD_INPUT
    assert "no_such_threshold" in err
    for i, f in enumerate(files):
        assert str(f) in err and f"unknown_{i}" in err


def test_generation_errors_do_not_hide_oracle_errors(tmp_path, capsys):
    profile = tmp_path / "oracles.toml"
    profile.write_text(ORACLES.read_text() + "\nno_such_threshold = 1\n")
    gen = tmp_path / "gen.toml"
    gen.write_text("[ranges]\nno_such_range = [1, 2]\n")
    code, _, err = _run(["campaign", "--count", "1", "--generation", str(gen), "--oracles", str(profile)], capsys)
    assert code == EXIT_BAD_INPUT
    assert "no_such_range" in err and "no_such_threshold" in err


# --- item 6: navigating targets count in the size bound ---------------------------------------


def test_navigating_targets_count_in_the_size_bound(tmp_path, capsys):
    """Before: 200 navigating obstacles passed the 2,000,000-cell bound; the run reached 3.6 GB
    and exited 3 with `Unable to allocate 60.6 GiB`."""
    obstacles = "".join(
        f'\n[[obstacles]]\nid = "t{j}"\nkind = "moving"\nnorth_nm = {10 + j * 0.1}\neast_nm = 5.0\n'
        f'course_deg = 180.0\nspeed_kn = 10.0\n[obstacles.navigator]\nkind = "track-keeping"\n'
        for j in range(200))
    text = FIG23.read_text()
    text = text[:text.index("[[obstacles]]")] + obstacles
    path = tmp_path / "crowd.toml"
    path.write_text(text)
    code, _, err = _run(["run", str(path)], capsys)
    assert code == EXIT_BAD_INPUT
    assert "x (1 + navigating obstacles)" in err and "1500 x 201 x 201" in err


def test_the_same_count_scripted_stays_within_the_bound():
    from mvff.scenario_io import load_scenario

    text = FIG23.read_text()
    scripted = "".join(
        f'\n[[obstacles]]\nid = "t{j}"\nkind = "moving"\nnorth_nm = {10 + j * 0.1}\neast_nm = 5.0\n'
        f'course_deg = 180.0\nspeed_kn = 10.0\n' for j in range(200))
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "s.toml"
        path.write_text(text[:text.index("[[obstacles]]")] + scripted)
        assert len(load_scenario(path).obstacles) == 200


# --- items 15 and 16 ---------------------------------------------------------------------------


def test_obstacle_ids_are_escaped_in_the_run_summary(tmp_path, capsys):
    """Before: escape sequences, NUL and right-to-left marks reached the terminal raw."""
    nasty = "a\x1b[2Jb\u202ec"
    path = _short(tmp_path)
    path.write_text(path.read_text().replace('id = "obstacle"', f'id = {json.dumps(nasty)}'))
    code, out, err = _run(["run", str(path)], capsys)
    assert code in (0, 1), err
    assert "\x1b" not in out and "\u202e" not in out
    assert repr(nasty) in out


def test_the_step_limit_message_gives_the_exact_count(tmp_path, capsys):
    path = tmp_path / "long.toml"
    path.write_text(FIG23.read_text().replace("duration_min = 150.0", "duration_min = 500.01")
                    .replace("dt_min = 0.1", "dt_min = 0.01"))
    code, _, err = _run(["run", str(path)], capsys)
    assert code == EXIT_BAD_INPUT
    assert "50001 time steps; at most 50000" in err and "e+04" not in err
