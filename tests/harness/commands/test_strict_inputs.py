"""Nothing silently wrong on the input side: strict JSON and TOML, every bad file reported,
stored scenario JSON runs back, inputs that would hang or exhaust memory are refused."""

from __future__ import annotations

import json
import os
import tomllib
from pathlib import Path

import pytest
import tomli_w

from harness.cli import EXIT_BAD_INPUT, EXIT_INTERNAL_ERROR, main

ROOT = Path(__file__).resolve().parents[3]
PAPER = ROOT / "scenarios" / "paper"
FIG23 = PAPER / "paper-c-fig23.toml"
TG = ROOT / "tests" / "data" / "trafficgen"


def _run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(["run", *map(str, argv)])
    out = capsys.readouterr()
    return code, out.out, out.err


def _situation(tmp_path: Path, edit, name="s.json") -> Path:
    data = json.loads((TG / "tg_crossing_give_way.json").read_text())
    edit(data)
    path = tmp_path / name
    path.write_text(json.dumps(data))
    return path


def _scenario(tmp_path: Path, edit, name="s.toml") -> Path:
    data = tomllib.loads(FIG23.read_text())
    edit(data)
    path = tmp_path / name
    path.write_text(tomli_w.dumps(data))
    return path


# --- JSON situations -------------------------------------------------------------------------


def test_misspelt_top_level_key_is_an_error_not_a_pass_without_targets(tmp_path, capsys):
    path = _situation(tmp_path, lambda d: d.__setitem__("targetShip", d.pop("targetShips")))
    code, out, err = _run(capsys, path)
    assert code == EXIT_BAD_INPUT and out == ""
    assert "field 'targetShip'" in err and "unknown field" in err and str(path) in err


def test_misspelt_key_in_one_leg_is_an_error(tmp_path, capsys):
    def edit(d):
        leg = d["targetShips"][0]["waypoints"][1]["leg"]
        leg["sgo"] = leg.pop("sog")
    code, _, err = _run(capsys, _situation(tmp_path, edit))
    assert code == EXIT_BAD_INPUT and "targetShips.0.waypoints.1.leg.sgo" in err


def test_trafficgen_request_file_is_refused_with_what_to_do(capsys):
    code, out, err = _run(capsys, TG / "inputs" / "situations" / "01_head_on.json")
    assert code == EXIT_BAD_INPUT and out == ""
    assert "request" in err and "trafficgen gen-situation" in err


def test_duplicate_json_keys_are_an_error(tmp_path, capsys):
    text = (TG / "tg_head_on.json").read_text()
    dup = tmp_path / "dup.json"
    dup.write_text(text.replace('"title":', '"title": "x", "title":', 1))
    code, _, err = _run(capsys, dup)
    assert code == EXIT_BAD_INPUT and "duplicate" in err and "'title'" in err


def test_implausible_speed_in_json_names_the_path(tmp_path, capsys):
    def edit(d):
        d["targetShips"][0]["waypoints"][0]["leg"]["sog"] = 1400.0
    code, _, err = _run(capsys, _situation(tmp_path, edit))
    assert code == EXIT_BAD_INPUT and "targetShips.0.waypoints.0.leg.sog" in err and "60" in err


# --- TOML types ----------------------------------------------------------------------------------


@pytest.mark.parametrize("edit, field", [
    (lambda d: d["own_ship"].__setitem__("speed_kn", "19.7"), "own_ship.speed_kn"),
    (lambda d: d.__setitem__("duration_min", "10"), "duration_min"),
    (lambda d: d.__setitem__("duration_min", True), "duration_min"),
    (lambda d: d["own_ship"].__setitem__("heading_deg", False), "own_ship.heading_deg"),
    (lambda d: d.__setitem__("seed", -0.0), "seed"),
    (lambda d: d.__setitem__("seed", 3.0), "seed"),
])
def test_toml_types_are_not_converted(tmp_path, capsys, edit, field):
    code, out, err = _run(capsys, _scenario(tmp_path, edit))
    assert code == EXIT_BAD_INPUT and out == ""
    assert f"field '{field}'" in err


def test_seed_beyond_int64_is_an_input_error_before_simulating(tmp_path, capsys):
    path = _scenario(tmp_path, lambda d: d.__setitem__("seed", 2**63))
    code, _, err = _run(capsys, path, "--out", tmp_path / "out")
    assert code == EXIT_BAD_INPUT and "field 'seed'" in err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("edit, field", [
    (lambda d: d["own_ship"].__setitem__("speed_kn", 1400.0), "own_ship.speed_kn"),
    (lambda d: d["own_ship"].__setitem__("north_nm", 1e308), "own_ship.north_nm"),
    (lambda d: d["own_ship"].setdefault("model", {}).__setitem__("a_per_min", 1e308), "own_ship.model.a_per_min"),
    (lambda d: d["obstacles"][0].__setitem__("speed_kn", 1e308), "obstacles.0.speed_kn"),
])
def test_implausible_values_are_rejected_with_the_bound(tmp_path, capsys, edit, field):
    code, _, err = _run(capsys, _scenario(tmp_path, edit))
    assert code == EXIT_BAD_INPUT and f"field '{field}'" in err and "less than or equal to" in err


@pytest.mark.parametrize("dt, duration", [(1e-300, 10.0), (1e-6, 1440.0)])
def test_step_count_is_bounded_at_validation(tmp_path, capsys, dt, duration):
    def edit(d):
        d["dt_min"], d["duration_min"] = dt, duration
    code, _, err = _run(capsys, _scenario(tmp_path, edit))
    assert code == EXIT_BAD_INPUT and "at most 50000" in err and "dt_min" in err


# --- one validation pass -------------------------------------------------------------------------


def test_every_bad_file_is_reported_before_anything_runs(tmp_path, capsys):
    bad_json = _situation(tmp_path, lambda d: d.__setitem__("targetShip", d.pop("targetShips")), "a.json")
    bad_toml = _scenario(tmp_path, lambda d: d.__setitem__("duration_min", "10"), "b.toml")
    code, out, err = _run(capsys, bad_json, FIG23, bad_toml)
    assert code == EXIT_BAD_INPUT and out == ""
    assert "2 input errors" in err and str(bad_json) in err and str(bad_toml) in err


def test_every_error_of_one_file_is_reported(tmp_path, capsys):
    def edit(d):
        d["duration_min"] = "10"
        d["own_ship"]["speed_kn"] = True
    code, _, err = _run(capsys, _scenario(tmp_path, edit))
    assert code == EXIT_BAD_INPUT and "'duration_min'" in err and "'own_ship.speed_kn'" in err


def test_echoed_inputs_are_truncated_and_cross_field_errors_name_fields(tmp_path, capsys):
    long_id = "x" * 100_000

    def edit(d):
        d["obstacles"] = [dict(d["obstacles"][0], id=f"t{i}") for i in range(300)] + [dict(d["obstacles"][0], id="t0")]
        d["obstacles"][1]["id"] = long_id
    code, _, err = _run(capsys, _scenario(tmp_path, edit))
    assert code == EXIT_BAD_INPUT
    assert len(err) < 2000 and "characters)" in err and "obstacles.1.id" in err
    dup = _scenario(tmp_path, lambda d: d.__setitem__("obstacles", [d["obstacles"][0]] * 400), "dup.toml")
    code, _, err = _run(capsys, dup)
    assert code == EXIT_BAD_INPUT and len(err) < 2000 and "obstacles.*.id" in err and "<root>" not in err


# --- stored scenario JSON runs back --------------------------------------------------------------


def test_stored_scenario_json_runs_back(tmp_path, capsys):
    from mvff.scenario_io import load_scenario

    path = tmp_path / "fig23.json"
    path.write_text(load_scenario(FIG23).canonical_json())
    code_json, out_json, _ = _run(capsys, path, "--json")
    code_toml, out_toml, _ = _run(capsys, FIG23, "--json")
    # The same results; each names its own input file.
    json_lines, toml_lines = ([json.loads(line) for line in out.splitlines()] for out in (out_json, out_toml))
    assert [s.pop("file") for s in json_lines] == [str(path)] and [s.pop("file") for s in toml_lines] == [str(FIG23)]
    assert code_json == code_toml and json_lines == toml_lines


def test_json_of_neither_form_says_which_forms_are_read(tmp_path, capsys):
    path = tmp_path / "x.json"
    path.write_text('{"own": 1}')
    code, _, err = _run(capsys, path)
    assert code == EXIT_BAD_INPUT and "own_ship or ownShip" in err


# --- files that would hang or exhaust memory -----------------------------------------------------


@pytest.mark.parametrize("suffix", [".toml", ".json"])
def test_fifo_is_refused_not_waited_on(tmp_path, capsys, suffix):
    fifo = tmp_path / f"x{suffix}"
    os.mkfifo(fifo)
    code, _, err = _run(capsys, fifo)
    assert code == EXIT_BAD_INPUT and "regular file" in err and "FIFO" in err


def test_device_is_refused(tmp_path, capsys):
    link = tmp_path / "zero.toml"
    link.symlink_to("/dev/zero")
    code, _, err = _run(capsys, link)
    assert code == EXIT_BAD_INPUT and "character device" in err


def test_oversized_file_is_refused_with_the_cap(tmp_path, capsys):
    from mvff.errors import MAX_INPUT_BYTES

    big = tmp_path / "big.toml"
    with open(big, "wb") as fh:
        fh.truncate(MAX_INPUT_BYTES + 1)
    code, _, err = _run(capsys, big)
    assert code == EXIT_BAD_INPUT and f"at most {MAX_INPUT_BYTES} bytes" in err


# --- parser failures are input errors ------------------------------------------------------------


@pytest.mark.parametrize("name, text", [
    ("deep.toml", "x = " + "[" * 600 + "]" * 600 + "\n"),
    ("deep.json", "[" * 100_000 + "]" * 100_000),
    ("long.toml", "seed = " + "9" * 5000 + "\n"),
    ("long.json", '{"ownShip": ' + "9" * 5000 + "}"),
    ("nan.json", '{"ownShip": NaN}'),
    ("latin1.toml", "title = \"caf\xe9\"\n"),
])
def test_parser_failures_are_exit_2_naming_the_file(tmp_path, capsys, name, text):
    path = tmp_path / name
    path.write_bytes(text.encode("latin-1"))
    code, _, err = _run(capsys, path)
    assert code == EXIT_BAD_INPUT and str(path) in err and "Traceback" not in err


def test_unexpected_exception_is_an_internal_error_not_checks_failed(monkeypatch, capsys):
    import harness.commands.run as run_cmd

    def broken(*args, **kwargs):
        raise ZeroDivisionError("a bug")
    monkeypatch.setattr(run_cmd, "evaluate_scenarios", broken)
    code, _, err = _run(capsys, FIG23)
    assert code == EXIT_INTERNAL_ERROR == 3 and "internal error" in err and "ZeroDivisionError" in err
