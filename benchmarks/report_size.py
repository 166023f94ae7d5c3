"""What a report page weighs, by part, and the encodings of its big parts side by side (bytes
and CPU seconds of this process), on one stored night or campaign.

    python -m benchmarks.report_size DIR [--out OUT] [--write docs/report.md]

DIR: a night of `mvff nightly` or a directory written by `--out`. Builds the report into OUT
(default a temporary directory; DIR's own report is not touched) and prints markdown tables:
the page by section; the runs table (every run) as markup rows (the page's form before issue
23's second round), as row objects and as columns with shared dictionaries, each as plain JSON
in an attribute, base64 and gzip+base64 (the page's form now), with the numbers whole and at
the table's precision; the failure map as matplotlib markers and as a frame plus payload; the
failed runs' cards with their bodies in the page and as a payload; card lines thinned to 0.5 min
(before) and simplified to 0.5 px (now). The commit and date are stamped.
"""

from __future__ import annotations

START = "<!-- report-size:start (python -m benchmarks.report_size --write docs/report.md) -->"
END = "<!-- report-size:end -->"
# A stored night to measure (harness.experiments.docs_blocks: `make docs` skips this and says so).
NEEDS = "DIR (a stored night of `mvff nightly --profile nightly`; the nightly-time generator writes this block from its mvff night)"

import argparse
import base64
import gzip
import html as html_lib
import json
import re
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path

import numpy as np
import pandas as pd

from harness.experiments.readme_block import print_or_write, stamp
from harness.report import build_report
from harness.report import explore
from harness.report.failure_maps import failure_map_section
from harness.report.html import escape, fmt
from harness.report.payload import encode_payload, page_payloads
from harness.report.runs_table import runs_payload
from harness.report.simplify import svg_points
from harness.report.svg import figure_svg
from harness.report.tracks import TOLERANCE_PX, Track
from harness.storage.restore import restore_trajectories
from harness.storage.runs import finite_or_none, load_stored_runs

KB = 1e3


def _cpu() -> float:
    return time.process_time()


def _timed(fn):
    t0 = _cpu()
    out = fn()
    return out, _cpu() - t0


def _markup_rows(views, card_ids) -> str:
    """The runs table's rows as the page wrote them before: one <tr> per run, its keys as data
    attributes, its cells as text (numbers whole in the attributes)."""
    body = []
    for v in views:
        r = v.row
        margin, dist = finite_or_none(r.get("worst_margin")), finite_or_none(r.get("min_dist_nm"))
        data = {"navigator": v.navigator, "kind": v.kind, "scenario": r["scenario_id"], "verdict": v.verdict,
                "severity": v.severity, "night": v.night, "applied": " ".join(v.applied),
                "failed": " ".join(v.failed), "margin": "" if margin is None else repr(margin),
                "mindist": "" if dist is None else repr(dist), "run": r["run_id"]}
        attrs = " ".join(f'data-{k}="{escape(x)}"' for k, x in data.items())
        name = (f'<a href="#{card_ids[v.key]}" data-open="{card_ids[v.key]}">{escape(r["scenario_id"])}</a>'
                if v.key in card_ids else escape(r["scenario_id"]))
        cells = [escape(v.navigator), escape(v.kind), name, escape(v.verdict), escape(v.severity),
                 escape(", ".join(v.failed) or "\u2013"), escape(fmt(margin, 3)), escape(fmt(dist, 3)),
                 escape(v.night)]
        body.append(f'<tr class="{"bad" if v.verdict == "fail" else ""}" {attrs}>'
                    + "".join(f"<td>{c}</td>" for c in cells) + "</tr>")
    return "".join(body)


def _row_objects(views, whole: bool) -> list[dict]:
    out = []
    for v in views:
        r = v.row
        num = (lambda x: finite_or_none(x)) if whole else (lambda x: None if finite_or_none(x) is None
                                                            else float(fmt(float(x), 3)))
        out.append({"navigator": v.navigator, "kind": v.kind, "scenario": r["scenario_id"], "verdict": v.verdict,
                    "severity": v.severity, "night": v.night, "applied": list(v.applied), "failed": list(v.failed),
                    "margin": num(r.get("worst_margin")), "mindist": num(r.get("min_dist_nm")), "run": r["run_id"]})
    return out


def _forms(data) -> dict[str, int]:
    text = json.dumps(data, separators=(",", ":"), ensure_ascii=False, allow_nan=False)
    return {"JSON in an attribute (escaped)": len(escape(text).encode()),
            "base64 JSON": len(base64.b64encode(text.encode())),
            "gzip+base64": len(encode_payload(data))}


def _sections(page: str) -> list[tuple[str, int]]:
    starts = [(m.start(), m.group(1)) for m in re.finditer(r'<section id="([^"]+)">', page)]
    out = [("head, navigation, script", (starts[0][0] if starts else len(page)))]
    for i, (s, name) in enumerate(starts):
        e = starts[i + 1][0] if i + 1 < len(starts) else page.index("</main>")
        out.append((name, e - s))
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dir", type=Path)
    parser.add_argument("--out", type=Path, help="where to build the report (default: a temporary directory)")
    parser.add_argument("--write", type=Path, metavar="FILE", help="replace the marked block in FILE")
    args = parser.parse_args(argv)
    stored = load_stored_runs(args.dir)
    command = f"python -m benchmarks.report_size <{args.dir.name}>" + (f" --write {args.write}" if args.write else "")
    lines = [START, "", stamp(command), "", f"Report size of {stored.n_runs:,} runs.", ""]
    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or Path(tmp) / "report"
        path, build_cpu = _timed(lambda: build_report(args.dir, out))
        page = path.read_text(encoding="utf-8")
    lines += [f"The page: **{len(page.encode()) / 1e6:.2f} MB**, built in {build_cpu:.1f} CPU s (`build_report`, "
              "this process).", "", "| part of the page | kB |", "|---|---:|"]
    lines += [f"| {name} | {n / KB:,.1f} |" for name, n in _sections(page)]
    payloads = page_payloads(page)
    lines += [f"| of it, payload `{k}` (gzip+base64) | {len(encode_payload(v)) / KB:,.1f} |" for k, v in payloads.items()]

    views = explore.run_views(stored.runs, "night")
    card_ids = {v.key: v.card_id for v in explore.carded_views(views, 200)}
    markup, t_markup = _timed(lambda: _markup_rows(views, card_ids))
    columns, t_cols = _timed(lambda: runs_payload(views, card_ids, explore.degenerate_label))
    encoded, t_enc = _timed(lambda: encode_payload(columns))
    objects = _row_objects(views, whole=True)
    objects_shown = _row_objects(views, whole=False)
    cols_whole = dict(columns, margin=[finite_or_none(r.get("worst_margin")) for r in (v.row for v in views)],
                      mindist=[finite_or_none(r.get("min_dist_nm")) for r in (v.row for v in views)])
    lines += ["", f"The runs table, all {len(views):,} runs (build CPU s: markup rows {t_markup:.2f}; columns "
              f"{t_cols:.2f} + gzip+base64 {t_enc:.2f}):", "",
              "| form | kB | bytes a run |", "|---|---:|---:|",
              f"| markup rows (before: one `<tr>` with data attributes per run) | {len(markup.encode()) / KB:,.1f} | "
              f"{len(markup.encode()) / max(1, len(views)):.0f} |"]
    for label, data in (("row objects, numbers whole", objects), ("row objects, numbers as shown", objects_shown),
                        ("columns + dictionaries, numbers whole", cols_whole),
                        ("columns + dictionaries, numbers as shown (3 significant digits)", columns)):
        for form, n in _forms(data).items():
            now = " **(now)**" if data is columns and form == "gzip+base64" else ""
            lines.append(f"| {label}, {form}{now} | {n / KB:,.1f} | {n / max(1, len(views)):.1f} |")

    from harness.search.failure_map import failure_map_figure, stored_points

    points, t_points = _timed(lambda: stored_points(stored.runs))
    dots = [p for p in points if not p.searched] or points
    marked = [p for p in points if p.searched]
    markers, t_markers = _timed(lambda: figure_svg(failure_map_figure(dots, "failure map", marked=marked),
                                                   "failure-map", title="failure map"))
    section, t_section = _timed(lambda: failure_map_section(stored))
    lines += ["", f"The failure map, {len([p for p in dots if p.rel_course_deg is not None]):,} dots (reading the "
              f"points: {t_points:.1f} CPU s, in both):", "", "| form | kB | CPU s |", "|---|---:|---:|",
              f"| matplotlib markers (before; this page's lean SVG) | {len(markers.encode()) / KB:,.1f} | {t_markers:.2f} |",
              f"| frame + points payload (now, with the points read again) | {len(section.encode()) / KB:,.1f} | "
              f"{t_section:.2f} |"]

    failed_section = page[page.index('<section id="failed">'):page.index('<section id="failure-map">')]
    bodies = payloads.get(explore.CARDS_PAYLOAD_ID, {}).get("bodies", {})
    raw = sum(len(b.encode()) for b in bodies.values())
    lines += ["", f"The failed runs' cards ({len(bodies)}):", "", "| form | kB |", "|---|---:|",
              f"| card bodies in the page | {raw / KB:,.1f} |",
              f"| card bodies as a gzip+base64 payload (now) | {len(encode_payload({'version': 1, 'bodies': bodies})) / KB:,.1f} |",
              f"| the section now (summaries, notes, payload) | {len(failed_section.encode()) / KB:,.1f} |"]
    shown = explore.carded_views(views, 200)
    kept = [v for v in shown if bool(v.row.get("steps_kept", True))]
    tracks = {}
    if kept:
        for batch in restore_trajectories(args.dir / "dataset", pd.DataFrame([v.row for v in kept])):
            for k, key in enumerate(batch.keys):
                tracks[key] = Track.of(batch.trajectory, k)
    thin_b = rdp_b = 0
    for tr in tracks.values():
        xs, ys = [tr.own_east_nm, *tr.target_east_nm], [tr.own_north_nm, *tr.target_north_nm]
        allx, ally = np.concatenate(xs), np.concatenate(ys)
        span = max(np.nanmax(allx) - np.nanmin(allx), np.nanmax(ally) - np.nanmin(ally), 0.5) * 1.08
        scale = 306 / span
        dt = float(np.median(np.diff(tr.t_min))) if tr.t_min.size > 2 else 0.5
        idx = np.arange(0, tr.t_min.size, max(1, int(round(0.5 / (dt or 0.5)))))
        for x, y in zip(xs, ys):
            px, py = x * scale, -y * scale
            ok = np.isfinite(px[idx]) & np.isfinite(py[idx])
            thin_b += len(" ".join(f"{a:.1f},{b:.1f}" for a, b in zip(px[idx][ok], py[idx][ok])))
            rdp_b += len(svg_points(px, py, TOLERANCE_PX, 1))
    lines += ["", f"Track lines of the {len(tracks)} cards with stored steps: every 0.5 min at 0.1 px (before) "
              f"{thin_b / KB:,.1f} kB; every step simplified to {TOLERANCE_PX} px, 0.1 px (now) {rdp_b / KB:,.1f} kB.",
              "", END]
    return print_or_write("\n".join(lines), args.write, START, END)


if __name__ == "__main__":
    raise SystemExit(main())
