"""The AIS path end to end on the synthetic files (tests/data/ais, SYNTHETIC): NMEA and both CSV
layouts to tracks, encounters, judged recorded runs and replay scenarios run by mvff and sbmpc."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from harness.ais.csv_layouts import read_ais_csv
from harness.ais.nmea import read_nmea
from harness.cli import main

DATA = Path(__file__).resolve().parents[2] / "data" / "ais"
FILES = ["synthetic.nmea", "synthetic_dma.csv", "synthetic_noaa.csv"]


@pytest.fixture(scope="module")
def extracted(tmp_path_factory):
    out = {}
    for name in FILES:
        d = tmp_path_factory.mktemp(name.replace(".", "_"))
        assert main(["ais", str(DATA / name), "--out", str(d)]) == 0
        out[name] = d
    return out


def test_every_layout_reads_the_same_fixes():
    nmea, dma, noaa = read_nmea(DATA / FILES[0]), read_ais_csv(DATA / FILES[1]), read_ais_csv(DATA / FILES[2])
    assert len(dma.frame) == len(noaa.frame) == len(nmea.frame) == 3 * 241 - 18 + 1
    # pyais carries positions at 1/10000 arc-minute, the CSVs at 1e-6 deg.
    assert (nmea.frame["lat_deg"] - dma.frame["lat_deg"]).abs().max() < 2e-6
    assert any("broken" in n or "checksum" in n for n in nmea.notes)
    assert any("not position reports" in n for n in nmea.notes)


def test_every_layout_finds_the_one_encounter_with_its_repairs_said(extracted, capsys):
    lines = {name: (d / "encounters.csv").read_text().splitlines() for name, d in extracted.items()}
    for name, rows in lines.items():
        assert len(rows) == 3, name                           # header + the encounter seen from each ship
        fields = rows[1].split(",")
        assert fields[1:3] == ["219000001", "219000002"]
        assert float(fields[6]) == pytest.approx(0.62, abs=0.02)    # min range, nm
    main(["ais", str(DATA / FILES[1]), "--out", str(extracted[FILES[1]])])
    err = capsys.readouterr().err
    for said in ("repeating an MMSI's time dropped", "outlier fix(es)", "split tracks into segments", "resampled"):
        assert said in err


def test_encounters_judged_as_recorded_runs(extracted, capsys):
    tracks = sorted(str(p) for d in extracted.values() for p in (d / "tracks").glob("*.csv"))
    assert len(tracks) == 6
    capsys.readouterr()
    assert main(["judge", *tracks, "--json"]) == 0
    judged = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    by_own = {}
    for j in judged:
        by_own.setdefault(j["scenario_id"].rsplit("-own-", 1)[1], []).append(j)
    give_way, stand_on = by_own["219000001"], by_own["219000002"]
    assert {j["targets"][0]["encounter"] for j in give_way} == {"crossing-give-way"}
    assert {j["targets"][0]["first_turn"] for j in give_way} == {"starboard"}
    assert {j["targets"][0]["encounter"] for j in stand_on} == {"crossing-stand-on"}
    assert {j["targets"][0]["first_turn"] for j in stand_on} == {"none"}


@pytest.mark.parametrize("navigator", ["mvff", pytest.param("sbmpc", marks=pytest.mark.slow)])
def test_replay_scenarios_run_with_the_navigator_under_test(extracted, capsys, navigator):
    scenarios = sorted(str(p) for p in (extracted[FILES[0]] / "scenarios").glob("*.toml"))
    assert len(scenarios) == 2
    capsys.readouterr()
    main(["run", *scenarios, "--navigator", navigator, "--json"])
    runs = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [r["navigator"] for r in runs] == [navigator] * 2
    assert all(not r["collision"] for r in runs)
    give_way = next(r for r in runs if "own-219000001" in r["scenario_id"])
    assert give_way["targets"][0]["encounter"] == "crossing-give-way"


def test_replayed_target_is_where_it_was_recorded(extracted):
    import tomllib

    path = next((extracted[FILES[2]] / "scenarios").glob("*own-219000001-replay.toml"))
    sc = tomllib.loads(path.read_text())
    route = sc["obstacles"][0]["route"]
    from harness.tracks.reader import read_recording

    rec = read_recording(next((extracted[FILES[2]] / "tracks").glob("*own-219000001.csv")))
    tgt = rec.ships["219000002"]
    assert route[0]["north_nm"] == pytest.approx(tgt.north_nm[0], abs=1e-9)
    assert route[-1]["east_nm"] == pytest.approx(tgt.east_nm[-1], abs=1e-9)


def test_nmea_without_receive_times_is_an_error(tmp_path, capsys):
    bare = tmp_path / "bare.nmea"
    bare.write_text("\n".join(line.split("\\")[-1] for line in (DATA / FILES[0]).read_text().splitlines()[:20]))
    capsys.readouterr()
    assert main(["ais", str(bare), "--out", str(tmp_path / "o")]) == 2
    assert "receive time" in capsys.readouterr().err


def test_csv_of_neither_layout_is_an_error(tmp_path, capsys):
    bad = tmp_path / "x.csv"
    bad.write_text((DATA / FILES[2]).read_text().replace("TransceiverClass", "Transceiver", 1))
    capsys.readouterr()
    assert main(["ais", str(bad), "--out", str(tmp_path / "o")]) == 2
    assert "unknown column(s) ['Transceiver']" in capsys.readouterr().err


def test_a_target_that_stops_gets_its_recorded_track_but_no_replay(tmp_path, capsys):
    """A stopped target has zero-length route legs, whose timing no leg speed keeps: the
    command says so and writes the recorded track only."""
    import pandas as pd

    rows = []
    for k in range(0, 61):
        t = 1_700_000_000 + 10 * k
        rows.append(("219000011", t, 55.70 + k * 10 * 12 / 3600 / 60, 12.70, 12.0, 0.0, 0))
        # The target crosses west-going at 10 kn, then stops dead half-way.
        east = max(3.0 - 10 / 3600 * 10 * k, 3.0 - 10 / 3600 * 10 * 40)
        rows.append(("219000012", t, 55.70 + 2.0 / 60, 12.70 + east / 60 / 0.5628, 10.0 if k < 40 else 0.0, 270.0, 270))
    header = "MMSI,BaseDateTime,LAT,LON,SOG,COG,Heading,VesselName,IMO,CallSign,VesselType,Status,Length,Width,Draft,Cargo,TransceiverClass"
    text = [header] + [f"{m},{pd.Timestamp(t, unit='s').strftime('%Y-%m-%dT%H:%M:%S')},{lat:.6f},{lon:.6f},{sog},{cog},{h},X,,,70,0,100,20,7,70,A"
                       for m, t, lat, lon, sog, cog, h in rows]
    path = tmp_path / "stop.csv"
    path.write_text("\n".join(text) + "\n")
    capsys.readouterr()
    assert main(["ais", str(path), "--out", str(tmp_path / "o"), "--range-nm", "8", "--dcpa-nm", "2"]) == 0
    captured = capsys.readouterr()
    assert "no replay scenario written: target 219000012 stops over a grid step" in captured.err
    assert len(list((tmp_path / "o" / "tracks").glob("*.csv"))) == 2
