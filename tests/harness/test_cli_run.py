"""`mvff run`: JSON lines, exit codes, bad input leaves nothing behind."""

import json
from pathlib import Path

import pytest

from harness.cli import main

PAPER = Path(__file__).resolve().parents[2] / "scenarios" / "paper"
FIG23 = str(PAPER / "paper-c-fig23.toml")


def test_json_lines_have_the_documented_fields(capsys):
    code = main(["run", FIG23, "--json"])
    line = capsys.readouterr().out.strip().splitlines()
    assert len(line) == 1
    rec = json.loads(line[0])
    for key in ("scenario_id", "navigator", "collision", "min_distance_nm", "goal_reached",
                "final_time_min", "targets", "oracles", "passed"):
        assert key in rec
    assert rec["scenario_id"] == "paper-c-fig23" and rec["navigator"] == "mvff"
    target = rec["targets"][0]
    assert target["id"] == "obstacle" and target["encounter"] == "head-on"
    assert target["first_turn"] in ("starboard", "port", "none")
    for oracle in rec["oracles"]:
        assert set(oracle) >= {"name", "rule", "passed", "expected", "actual", "units", "margin", "t_min", "target"}
    assert code == (0 if rec["passed"] else 1)


def test_no_avoidance_baseline_collides_head_on_and_exits_1(capsys):
    code = main(["run", FIG23, "--json", "--navigator", "track-keeping"])
    rec = json.loads(capsys.readouterr().out)
    assert code == 1 and rec["collision"] and rec["navigator"] == "track-keeping"
    failed = {o["name"] for o in rec["oracles"] if not o["passed"]}
    assert {"no-collision", "give-way-starboard-first"} <= failed


def test_bad_file_among_good_exits_2_and_writes_nothing(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text((PAPER / "paper-c-fig24.toml").read_text().replace("speed_kn = 16.5", "speed_kn = -1.0"))
    out = tmp_path / "out"
    code = main(["run", FIG23, str(bad), "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and "bad.toml" in err and "own_ship.speed_kn" in err
    assert not out.exists()


def test_unknown_navigator_is_exit_2_with_the_files_errors(tmp_path, capsys):
    """Issue 25 item 12: a bad --navigator no longer stops everything before the files are read."""
    bad = tmp_path / "bad.toml"
    bad.write_text(Path(FIG23).read_text().replace("[own_ship]", "[own_ship]\nspeed_knots = 3", 1))
    assert main(["run", FIG23, str(bad), "--navigator", "magic"]) == 2
    err = capsys.readouterr().err
    assert "'magic'" in err and "bad.toml" in err and "speed_knots" in err


def test_out_stores_queryable_runs_and_mcap(tmp_path, capsys):
    out = tmp_path / "out"
    # The first rule base, under which Fig. 30 collides: a stored collision to query.
    assert main(["run", FIG23, str(PAPER / "paper-c-fig30.toml"), "--out", str(out), "--rule-base", "ruspini"]) == 1
    capsys.readouterr()
    assert main(["query", str(out), "select scenario_id, collision from runs order by scenario_id", "--csv"]) == 0
    rows = capsys.readouterr().out.strip().splitlines()
    assert rows[1:] == ["paper-c-fig23,False", "paper-c-fig30,True"]
    assert len(list((out / "mcap" / "run").glob("*.mcap"))) == 2  # both fail an oracle


def test_worst_selection_records_a_bounded_number_failures_first():
    from harness.pipeline import HarnessContext, evaluate_batch
    from harness.storage.store import McapSelection, select_for_mcap
    from mvff.scenario_io import load_scenario

    files = sorted(PAPER.glob("paper-c-*.toml"))
    result = evaluate_batch([load_scenario(f) for f in files], HarnessContext.default())
    chosen = select_for_mcap(result, McapSelection.WORST, 2)
    assert len(chosen) == 2
    assert all(not result.passed[i] for i in chosen)
    fig30 = [p.stem for p in files].index("paper-c-fig30")
    assert fig30 in chosen  # the collision has the most negative margin of all
    assert len(select_for_mcap(result, McapSelection.FAILURES_AND_WORST, 2)) == sum(not p for p in result.passed)


@pytest.mark.slow
def test_storing_twice_says_the_runs_were_skipped(tmp_path, capsys):
    """Before: the second run printed "stored 1 run(s)" and wrote nothing."""
    assert main(["run", FIG23, "--out", str(tmp_path)]) in (0, 1)
    first = capsys.readouterr().err
    assert "stored 1 new run(s)" in first and "skipped" not in first
    main(["run", FIG23, "--out", str(tmp_path)])
    again = capsys.readouterr().err
    assert "stored 0 new run(s)" in again and "skipped 1 run(s) already stored" in again


def _profile(tmp_path, name: str, **changes) -> Path:
    from importlib import resources

    text = resources.files("harness.data").joinpath("oracles_default.toml").read_text()
    text = text.replace('name = "default"', f'name = "{name}"')
    for key, value in changes.items():
        lines = [f"{key} = {value}" if line.split("=")[0].strip() == key else line for line in text.splitlines()]
        text = "\n".join(lines) + "\n"
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    return path


def test_oracles_option_sets_the_thresholds_and_is_stored(tmp_path, capsys):
    import duckdb

    # Fig. 23 passes at 0.627 nm (default rule base `identified`): a 0.7 nm minimum passing
    # distance fails it
    strict = _profile(tmp_path, "strict", min_passing_dist_nm="0.7")
    assert main(["run", FIG23, "--json", "--oracles", str(strict), "--out", str(tmp_path / "out"),
                 "--mcap", "none"]) == 1
    rec = json.loads(capsys.readouterr().out)
    (mpd,) = [o for o in rec["oracles"] if o["name"] == "min-passing-distance"]
    assert not mpd["passed"] and mpd["threshold"] == 0.7
    con = duckdb.connect()
    name, digest = con.execute(
        f"SELECT oracles_name, oracles_hash FROM read_parquet('{tmp_path}/out/dataset/runs/**/*.parquet', "
        "hive_partitioning = true)").fetchone()
    from harness.oracles import load_oracle_profile
    assert (name, digest) == ("strict", load_oracle_profile(strict).hash)


def test_bad_oracle_profile_exits_2_naming_file_and_field(tmp_path, capsys):
    bad = _profile(tmp_path, "bad", readily_apparent_deg="-30.0")
    assert main(["run", FIG23, "--oracles", str(bad)]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and "readily_apparent_deg" in err
    typo = tmp_path / "typo.toml"
    typo.write_text(bad.read_text().replace("readily_apparent_deg = -30.0", "readily_apparent_dg = 30.0"))
    assert main(["run", FIG23, "--oracles", str(typo)]) == 2
    assert "readily_apparent_dg" in capsys.readouterr().err
