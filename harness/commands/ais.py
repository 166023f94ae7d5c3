"""`mvff ais FILES... --out DIR`: AIS files to tracks, encounters, recorded-track files and replay scenarios."""

from __future__ import annotations

import sys
from pathlib import Path


def register(sub) -> None:
    p = sub.add_parser(
        "ais", help="find encounters in AIS files and write them as recorded tracks and replay scenarios",
        description="Read AIS as users get it (NMEA AIVDM sentences with tag-block times: .nmea / .txt / .log; the "
                    "DMA and NOAA MarineCadastre CSV exports: .csv), build tracks per MMSI (gaps split, outliers "
                    "dropped, resampled), find encounters (range, TCPA, DCPA) and write each one, with each ship as "
                    "own ship, as DIR/tracks/<id>.csv (judge with `mvff judge`) and DIR/scenarios/<id>-replay.toml "
                    "(run with `mvff run ... --navigator NAME`). Every repair is printed.")
    p.add_argument("files", nargs="+", metavar="FILE")
    p.add_argument("--out", type=Path, required=True, metavar="DIR")
    p.add_argument("--dt-s", type=float, default=10.0, help="resampling step, s (default 10)")
    p.add_argument("--max-gap-s", type=float, default=120.0, help="a longer gap splits a track (default 120 s)")
    p.add_argument("--max-speed-kn", type=float, default=60.0, help="a faster implied move is an outlier (default 60)")
    p.add_argument("--range-nm", type=float, default=6.0, help="encounter range (default 6 nm)")
    p.add_argument("--dcpa-nm", type=float, default=1.0, help="DCPA at most (default 1 nm)")
    p.add_argument("--tcpa-min", type=float, default=20.0, help="TCPA at most (default 20 min)")
    p.add_argument("--min-speed-kn", type=float, default=1.0, help="both ships at least this fast (default 1 kn)")
    p.set_defaults(handler=main)


def _positive(args) -> None:
    from mvff.errors import InputError

    for name in ("dt_s", "max_gap_s", "max_speed_kn", "range_nm", "dcpa_nm", "tcpa_min"):
        value = getattr(args, name)
        if not value > 0 or value != value or value == float("inf"):
            raise InputError("mvff ais", "--" + name.replace("_", "-"), "a positive finite number", value)


def read_fixes(paths):
    import pandas as pd

    from harness.ais.csv_layouts import read_ais_csv
    from harness.ais.nmea import read_nmea
    from mvff.errors import InputError, raise_all

    frames, notes, errors = [], [], []
    for name in paths:
        path = Path(name)
        try:
            fixes = read_ais_csv(path) if path.suffix.lower() == ".csv" else (
                read_nmea(path) if path.suffix.lower() in (".nmea", ".txt", ".log", ".ais") else None)
            if fixes is None:
                raise InputError(name, "<file>", "an AIS file: .csv (DMA or NOAA layout) or .nmea/.txt/.log/.ais (NMEA)",
                                 path.name)
            frames.append(fixes.frame)
            notes += fixes.notes
        except InputError as exc:
            errors.append(exc)
    raise_all(errors)
    return pd.concat(frames, ignore_index=True), notes


def main(args) -> int:
    from harness.ais.encounters import EncounterCriteria, find_encounters
    from harness.ais.export import ReplayNotPossible, encounter_views, recorded_tracks, replay_scenario, view_id
    from harness.ais.tracks import TrackConfig, build_tracks
    from harness.atomic_files import check_output_dir, write_text_atomic
    from harness.tracks.writer import write_tracks
    from mvff.errors import InputError
    from mvff.scenario_io import scenario_to_toml

    _positive(args)
    check_output_dir(args.out)
    fixes, notes = read_fixes(args.files)
    if fixes.empty:
        raise InputError(", ".join(args.files)[:200], "<fixes>", "at least one valid position report", "none")
    tracks = build_tracks(fixes, TrackConfig(args.dt_s, args.max_gap_s, args.max_speed_kn), notes)
    for note in tracks.notes:
        print(f"mvff ais: {note}", file=sys.stderr)
    encounters = find_encounters(tracks, EncounterCriteria(args.range_nm, args.dcpa_nm, args.tcpa_min, args.min_speed_kn))
    lines = ["encounter,own_mmsi,target_mmsi,t_start_s,t_end_s,t_cpa_s,min_range_nm,dcpa_nm,tcpa_min,track,scenario"]
    # Everything is built (and validated) before the first file is written: a failure leaves
    # no partial output; each file is written atomically.
    outputs = []
    for enc in encounters:
        for own, target in encounter_views(enc):
            vid = view_id(tracks, enc, own)
            track = args.out / "tracks" / f"{vid}.csv"
            scenario = args.out / "scenarios" / f"{vid}-replay.toml"
            try:
                toml = scenario_to_toml(replay_scenario(tracks, enc, own, target))
            except ReplayNotPossible as exc:
                print(f"mvff ais: {vid}: no replay scenario written: {exc}", file=sys.stderr)
                toml = None
            outputs.append((track, recorded_tracks(tracks, enc, own, target), scenario, toml))
            lines.append(f"{enc.id(tracks)},{tracks.mmsi[own]},{tracks.mmsi[target]},{tracks.t_s[enc.i_start]:.0f},"
                         f"{tracks.t_s[enc.i_end]:.0f},{tracks.t_s[enc.i_cpa]:.0f},{enc.min_range_nm:.4f},"
                         f"{enc.dcpa_nm:.4f},{enc.tcpa_min:.3f},tracks/{track.name},"
                         + (f"scenarios/{scenario.name}" if toml is not None else ""))
    for track, (frame, meta), scenario, toml in outputs:
        write_tracks(frame, meta, track)
        if toml is not None:
            write_text_atomic(scenario, toml)
    write_text_atomic(args.out / "encounters.csv", "\n".join(lines) + "\n")
    print(f"{len(encounters)} encounter(s) in {len(tracks.segment_ids)} track segment(s); wrote {len(outputs)} "
          f"recorded-track file(s) and {sum(o[3] is not None for o in outputs)} replay scenario(s) under {args.out} "
          "(files of the same encounter are rewritten with the same content)")
    return 0
