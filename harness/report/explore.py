"""The report's explorable parts: the runs table (filter, sort, drill-down from the matrix) and
a card per failed run (its tracks with its witness's beside them, its navigator's diagnostics as
time plots, failing oracles with margins, recording or `mvff record` command, re-run command).

Interaction is ~200 lines of plain JavaScript inline in the page (EXPLORE_JS), not a library:
decompressing the page's payloads (harness.report.payload), building the runs table's rows from
their columns (harness.report.runs_table), drawing the failure map's dots, filtering rows by
data attributes, sorting them and opening a <details> card is all the page does, which needs no
dependency to vendor, audit or update, and makes no request. When it is done it sets
`document.body.dataset.ready` to "1" (the browser tests wait for it). Without JavaScript the
page shows its figures, matrix and the cards' summaries; the runs table's rows, the map's dots and
the cards' bodies are payloads the script decodes (a 10,000-run night's rows written as markup
were 7.2 MB of the page; docs/report.md).

Cost: cards are drawn with harness.report.tracks (milliseconds each); the only simulation is a
witness's track (below), one batch for every labelled failed run that gets a card.

Witness tracks are re-simulated from the stored witness scenario (`witness_replay`, written by
the witness step beside the runs) rather than stored by the witness step: storing would add
steps of every candidate's winner to every labelled campaign (the report draws at most
`max_listed` of them), while one simulate() batch of the drawn witnesses costs a fraction of a
second (docs/report.md measures it). A replay file that is missing is named in the card.
"""

from __future__ import annotations

import json
import os
import shlex
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any
from urllib.parse import quote

import numpy as np
import pandas as pd

from harness.campaign.summary import is_target_view, matrix_kind
from harness.report.html import Raw, anchor_id, escape, fmt, table
from harness.report.payload import CARDS_PAYLOAD_ID, payload_element
from harness.report.runs_table import runs_table_section
from harness.report.tracks import Track, diagnostics_svg, track_svg
from harness.severity import row_severity
from harness.storage.restore import restore_trajectories
from harness.storage.runs import finite_or_none, mcap_file, navigator_of
from harness.verdicts import oracle_verdicts

__all__ = ["EXPLORE_JS", "FOXGLOVE_LAYOUT", "RunView", "cards_section", "foxglove_line", "record_command",
           "runs_section", "run_views"]

FOXGLOVE_LAYOUT = "foxglove_layout.json"
FILTERS = (("navigator", "navigator"), ("kind", "encounter type"), ("oracle", "oracle"), ("verdict", "verdict"),
           ("severity", "severity"), ("night", "night"))


@dataclass(frozen=True)
class RunView:
    """What the runs table and a card show of one stored run."""

    row: dict[str, Any]
    navigator: str
    kind: str
    verdict: str                 # "pass" / "fail"
    severity: str
    night: str
    applied: tuple[str, ...]
    failed: tuple[str, ...]

    @property
    def key(self) -> tuple[str, str]:
        return self.row["campaign"], self.row["run_id"]

    @property
    def card_id(self) -> str:
        return anchor_id("card", *self.key)


def run_views(runs: pd.DataFrame, night: str) -> list[RunView]:
    views = []
    for row in sorted(runs.to_dict("records"), key=lambda r: (r["campaign"], r["scenario_id"], navigator_of(r))):
        verdicts = oracle_verdicts(row["oracle_results"])
        kind = (f"{row['encounter']} (target's view)" if is_target_view(row["scenario_json"])
                else matrix_kind(row["scenario_id"], row["encounter"]))
        views.append(RunView(row, navigator_of(row), kind,
                             "pass" if bool(row["passed"]) else "fail", row_severity(row).label,
                             night, tuple(v.name for v in verdicts), tuple(v.name for v in verdicts if not v.passed)))
    return views


def carded_views(views: Sequence[RunView], max_cards: int) -> list[RunView]:
    """The failed runs that get a card: the max_cards most severe (harness.severity), in order."""
    failed = [v for v in views if v.verdict == "fail"]
    failed.sort(key=lambda v: (row_severity(v.row).key, v.row["campaign"], v.row["scenario_id"],
                               v.navigator))
    return failed[:max_cards]


def record_command(run_dir: Path, row: dict[str, Any]) -> str:
    """The command that writes a run's MCAP recording (re-simulated, checked against its digest)."""
    return shlex.join(["mvff", "record", str(run_dir.resolve()), "--campaign", row["campaign"],
                       "--run-id", row["run_id"]])


def recording_html(run_dir: Path, out_dir: Path, row: dict[str, Any],
                   parents: Sequence[dict[str, Any]] = ()) -> Raw:
    """A link to the run's recording (relative, so the report and runs move together; the
    absolute path in its tooltip), or the `mvff record` command that writes it.

    A navigating target's own run (`parents`: own ship's runs of its scenario) is recorded in
    own ship's recording, which holds the whole traffic: re-simulating the target's view alone
    is not the run (its digest differs), so the link or command is own ship's."""
    if parents:
        return Raw("in own ship's recording: " + ", ".join(recording_html(run_dir, out_dir, p) for p in parents))
    path = mcap_file(run_dir, row["campaign"], row["run_id"])
    if path.exists():
        rel = Path(os.path.relpath(path, out_dir)).as_posix()
        return Raw(f'<a class="mcap" href="{escape(quote(rel))}" title="{escape(str(path.resolve()))}">'
                   f"{escape(path.name)}</a>")
    return Raw(f'<span class="muted">not recorded; write it with</span><pre class="record">'
               f"{escape(record_command(run_dir, row))}</pre>")


def parents_of(row: dict[str, Any], index: dict[tuple[str, str], list[dict[str, Any]]]) -> list[dict[str, Any]]:
    """Own ship's runs a navigating target's run belongs to (the one of the same navigator when
    there is one; else every own-ship run of that scenario); [] for own ship's runs."""
    view = json.loads(row["scenario_json"]).get("view_of")
    if view is None:
        return []
    given = index.get((row["campaign"], str(view.get("scenario_id"))), [])
    same = [p for p in given if navigator_of(p) == navigator_of(row)]
    return same or given


def foxglove_line(has_recordings: bool) -> str:
    what = "the recordings linked below" if has_recordings else "a recording written by <code>mvff record</code>"
    return (f'<p class="foxglove">Open {what} in Foxglove (or Lichtblick): File &rarr; Open local file, '
            f'or drop the <code>.mcap</code> on its window; then Layout &rarr; Import from file: '
            f'<a href="{FOXGLOVE_LAYOUT}">{FOXGLOVE_LAYOUT}</a> beside this report (the packaged '
            "<code>harness/data/foxglove_layout.json</code>).</p>")


def runs_section(views: Sequence[RunView], max_rows: int | None, max_cards: int) -> str:
    """Every run (or the first max_rows) in the runs table (harness.report.runs_table: its rows
    are built in the browser from a columnar payload); a failed run with a card (the first
    max_cards, as `cards_section`) links to it."""
    shown = list(views) if max_rows is None else list(views)[:max_rows]
    card_ids = {v.key: v.card_id for v in carded_views(views, max_cards)}
    section = runs_table_section(shown, card_ids, degenerate_label)
    more = len(views) - len(shown)
    if more > 0:
        section = section.replace("</section>", f'<p class="muted">{more} more run(s) are in the dataset only '
                                  "(<code>mvff query DIR/dataset ...</code>; ReportConfig.max_rows).</p></section>")
    return section


def _diagnostics(run_dir: Path, keys: Sequence[tuple[str, str]]) -> dict[tuple[str, str], tuple[np.ndarray, dict]]:
    """The navigator's stored commands and diagnostics of the given runs: (t_min, name -> series)."""
    if not keys:
        return {}
    from harness.storage import connect

    con = connect(run_dir / "dataset")
    try:
        con.register("_card_keys", pd.DataFrame(keys, columns=["campaign", "run_id"]))
        frame = con.execute("SELECT s.campaign, s.run_id, s.t_min, s.psi_ca_deg, s.speed_cmd_kn, s.diagnostics "
                            "FROM steps AS s JOIN _card_keys AS k "
                            "ON s.campaign = k.campaign AND s.run_id = k.run_id ORDER BY s.campaign, s.run_id, s.step").df()
    finally:
        con.close()
    out = {}
    for key, group in frame.groupby(["campaign", "run_id"], sort=False, observed=True):
        names: dict[str, list[float]] = {}
        maps = list(group["diagnostics"])
        for i, m in enumerate(maps):
            items = m.items() if isinstance(m, dict) else (zip(m["key"], m["value"]) if m is not None else ())
            for name, value in items:
                names.setdefault(name, [np.nan] * len(maps))[i] = np.nan if value is None else float(value)
        # The navigator's commands beside its own diagnostics: its collision-avoidance offset
        # (psi_ca_deg) and commanded speed (all NaN, so left out, for a navigator that commands none).
        series = {"psi_ca_deg (command offset)": group["psi_ca_deg"].to_numpy(float),
                  "speed_cmd_kn": group["speed_cmd_kn"].to_numpy(float)}
        series |= {n: np.asarray(v) for n, v in names.items()}
        out[(str(key[0]), str(key[1]))] = (group["t_min"].to_numpy(float), series)
    return out


def _witness_tracks(run_dir: Path, rows: Sequence[dict[str, Any]]) -> tuple[dict[str, Track], dict[str, str]]:
    """Own ship's track under each drawn witness (replay path -> Track), re-simulated in one batch
    per rule base; and replay path -> why it could not be drawn."""
    from harness.pipeline import HarnessContext
    from mvff.errors import InputError
    from mvff.scenario_io import load_scenario
    from mvff.sim import simulate
    from mvff.sim.batch import group_for_batching

    by_rules: dict[str | None, list[tuple[str, Any]]] = {}
    problems: dict[str, str] = {}
    for row in rows:
        replay = row.get("witness_replay")
        if not isinstance(replay, str) or replay in problems or any(replay == p for g in by_rules.values() for p, _ in g):
            continue
        path = run_dir / replay
        try:
            scenario = load_scenario(path)
        except (InputError, OSError) as exc:
            problems[replay] = f"witness scenario {path} does not load: {exc}"
            continue
        rules = row.get("rule_base") if isinstance(row.get("rule_base"), str) else None
        by_rules.setdefault(rules, []).append((replay, scenario))
    out: dict[str, Track] = {}
    for rules, items in by_rules.items():
        ctx = HarnessContext.for_rule_base(rules).sim
        # One simulate() per time step: the witnesses of different suites may not share dt_min.
        for idx in group_for_batching([s for _, s in items]):
            traj = simulate([items[i][1] for i in idx], ctx)
            for k, i in enumerate(idx):
                out[items[i][0]] = Track.of(traj, k)
    return out, problems


def _resimulated_tracks(run_dir: Path, views: Sequence[RunView]
                        ) -> tuple[dict[tuple[str, str], tuple[Track, tuple[np.ndarray, dict]]], dict[str, str]]:
    """Track and diagnostics of each run simulated again (harness.storage.record.resimulate_stored:
    the run's identity and trajectory digest checked); and run id -> why a run is not drawn."""
    if not views:
        return {}, {}
    from harness.storage.record import resimulate_stored

    done, problems = resimulate_stored(run_dir, [v.row for v in views])
    out = {}
    for run in done:
        traj, k = run.result.trajectory, run.index
        track = Track.of(traj, k)
        keep = traj.t_min <= float(traj.end_time_min()[k]) + 1e-9
        series = {"psi_ca_deg (command offset)": traj.psi_ca_deg[k, keep],
                  "speed_cmd_kn": (traj.speed_cmd_kn[k, keep] if traj.speed_cmd_kn is not None
                                   else np.full(int(keep.sum()), np.nan))}
        series |= {name: np.asarray(v[k, keep], dtype=float) for name, v in traj.diagnostics.items()
                   if np.isfinite(np.asarray(v[k, keep], dtype=float)).any()}
        out[(str(run.row["campaign"]), str(run.row["run_id"]))] = (track, (traj.t_min[keep], series))
    return out, {run_id: str(err) for run_id, err in problems.items()}


def cards_section(views: Sequence[RunView], run_dir: Path, out_dir: Path, rerun: Callable[[dict], Raw],
                  overlay_radius: Callable[[dict], float | None], max_cards: int, has_recordings: bool) -> str:
    """A closed <details> card per failed run (the max_cards most severe), from its stored steps."""
    failed = [v for v in views if v.verdict == "fail"]
    shown = carded_views(views, max_cards)
    kept = [v for v in shown if bool(v.row.get("steps_kept", True))]
    tracks: dict[tuple[str, str], Track] = {}
    if kept:
        frame = pd.DataFrame([v.row for v in kept])
        for batch in restore_trajectories(run_dir / "dataset", frame):
            for k, key in enumerate(batch.keys):
                tracks[key] = Track.of(batch.trajectory, k)
    diags = _diagnostics(run_dir, [v.key for v in kept])
    # A run whose steps were not kept (campaign --steps) is drawn from a re-simulation, as
    # `mvff record` writes its recording: only where the present code reproduces its stored
    # trajectory digest; otherwise its card says why it is not drawn.
    redrawn, not_drawn = _resimulated_tracks(run_dir, [v for v in shown if not bool(v.row.get("steps_kept", True))])
    tracks |= {key: track for key, (track, _) in redrawn.items()}
    diags |= {key: diag for key, (_, diag) in redrawn.items()}
    witnesses, problems = _witness_tracks(run_dir, [v.row for v in shown])
    by_scenario: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for v in views:
        by_scenario.setdefault((v.row["campaign"], v.row["scenario_id"]), []).append(v.row)
    cards: list[str] = []
    bodies: dict[str, str] = {}
    for v in shown:
        r = v.row
        failing = [x for x in r["oracle_results"] if x.get("applicable", True) is not False and not x["passed"]]
        replay = r.get("witness_replay") if isinstance(r.get("witness_replay"), str) else None
        witness = witnesses.get(replay) if replay else None
        if v.key in tracks:
            plot = track_svg(tracks[v.key], witness=witness, failures=failing, circle_nm=overlay_radius(r),
                             title=f"{r['scenario_id']} ({v.navigator})")
            t, series = diags.get(v.key, (np.zeros(0), {}))
            diag = diagnostics_svg(t, series, title=f"diagnostics of {v.navigator}")
        else:
            why = not_drawn.get(r["run_id"])
            plot = ('<p class="muted">steps not stored for this run (campaign --steps), and its re-simulation '
                    f"is not drawn: {escape(str(why) if why else 'not re-simulated')}.</p>")
            diag = ""
        oracle_rows = [(x.get("rule") or "", x["name"], x.get("target") or "own ship", x.get("t_min"),
                        f"{fmt(finite_or_none(x.get('actual')), 4)} {x.get('units') or ''}", x.get("expected") or "",
                        fmt(finite_or_none(x.get("margin")), 4)) for x in failing]
        info = [table(["rule", "oracle", "target", "t (min)", "actual", "expected", "margin"], oracle_rows,
                      css="failures"),
                _witness_block(r, run_dir, witness is not None, problems.get(replay or "")),
                f"<div>recording: {recording_html(run_dir, out_dir, r, parents_of(r, by_scenario))}</div>"
                "<div>re-run (from any directory):</div>",
                rerun(r)]
        # The card's summary is in the page; its body (plots, oracles, commands: ~5 kB a card) in the
        # cards payload, put back into the card by the page's script (harness.report.payload).
        cards.append(f'<details class="run-card" id="{v.card_id}"><summary><b>{escape(r["scenario_id"])}</b> '
                     f'{escape(v.navigator)}, {escape(v.kind)}: {escape(", ".join(v.failed))} '
                     f'<span class="muted">({escape(r["campaign"])} / {escape(r["run_id"])}; {escape(v.severity)})'
                     f'</span>{degenerate_note(r)}</summary></details>')
        bodies[v.card_id] = (f'<div class="case"><div class="plots">{plot}{diag}</div>'
                             f'<div class="info">{"".join(info)}</div></div>')
    more = len(failed) - len(shown)
    extra = (f'<p class="muted">{more} more failed run(s) have no card (ReportConfig.max_listed); each is in the '
             "runs table and the dataset: <code>mvff query DIR/dataset \"SELECT * FROM runs WHERE NOT passed\""
             "</code>.</p>") if more > 0 else ""
    if not failed:
        return '<section id="failed"><h2>Failed runs</h2><p>None.</p></section>'
    note = ('<p class="muted">Each card: own ship (blue) and targets, the witness\'s own track (green, dashed) '
            "when the run is labelled, crosses where oracles failed, the navigator's diagnostics against time; "
            "a circle only where the navigator declares one (Navigator.overlays).</p>")
    return (f'<section id="failed"><h2>Failed runs ({len(failed)})</h2>{foxglove_line(has_recordings)}{note}'
            f'{"".join(cards)}{extra}{payload_element(CARDS_PAYLOAD_ID, {"version": 1, "bodies": bodies})}</section>')


def degenerate_label(row: dict[str, Any]) -> str | None:
    """The run's `degenerate` label (harness.degenerate), when it has one."""
    label = row.get("degenerate")
    return label if isinstance(label, str) and label else None


def degenerate_note(row: dict[str, Any]) -> str:
    """A card's note of the run's `degenerate` label, when it has one (the runs table's rows
    carry the same words, written by the script: DEGENERATE_NOTE)."""
    label = degenerate_label(row)
    if label is None:
        return ""
    return (f"<br><span class=\"degenerate\">DEGENERATE start: {escape(label)} (a target starts inside the "
            "collision or passing distance: not the navigator's failure)</span>")


def _witness_block(row: dict[str, Any], run_dir: Path, drawn: bool, problem: str | None) -> str:
    label = row.get("witness_label")
    if not isinstance(label, str):
        return '<div class="muted">witness: not labelled (<code>mvff witness --campaign DIR</code>)</div>'
    spec = escape(str(row.get("witness_spec")))
    what = (f"{spec} passes every oracle" if label == "avoidable" else
            f"no manoeuvre passes; closest {spec} fails {escape(str(row.get('witness_failed_oracles')))}")
    replay = row.get("witness_replay")
    command = shlex.join(["mvff", "run", str((run_dir / replay).resolve())]) if isinstance(replay, str) else ""
    margins = row.get("witness_margins_json")
    try:
        margins_text = ", ".join(f"{k} {fmt(finite_or_none(v), 3)}" for k, v in json.loads(margins).items()) \
            if isinstance(margins, str) else ""
    except (ValueError, AttributeError):
        margins_text = str(margins)
    return (f'<div class="witness">witness: <b>{escape(label)}</b>: {what}'
            + (f"<br>margins: {escape(margins_text)}" if margins_text else "")
            + ("<br>track drawn in green" if drawn else f"<br>{escape(problem)}" if problem else "")
            + (f"<br>replay: <code>{escape(command)}</code>" if command else "") + "</div>")


EXPLORE_JS = """
(function () {
  /* Payloads (harness.report.payload): gzip'd JSON in base64, decompressed by the browser. */
  function payload(id) {
    var el = document.getElementById(id);
    if (!el) return Promise.resolve(null);
    var bin = atob(el.getAttribute('data-payload')), bytes = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    var stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream('gzip'));
    return new Response(stream).text().then(JSON.parse);
  }
  /* A number as harness.report.html.fmt(value, 3) writes it. */
  function fmt3(v) {
    if (v === null) return '\\u2013';
    if (Math.abs(v) >= 1000) return v.toFixed(0);
    var s = (v !== 0 && Math.abs(v) < 1e-4) ? v.toExponential(2) : v.toPrecision(3);
    var parts = s.split('e'), mant = parts[0];
    if (mant.indexOf('.') >= 0) mant = mant.replace(/0+$/, '').replace(/\\.$/, '');
    if (parts.length > 1) {
      var e = parseInt(parts[1], 10), a = Math.abs(e);
      mant += 'e' + (e < 0 ? '-' : '+') + (a < 10 ? '0' : '') + a;
    }
    return mant;
  }
  function td(tr, text) {
    var c = document.createElement('td');
    if (text !== null) c.textContent = text;
    tr.appendChild(c);
    return c;
  }
  /* One row per run, with the filter and sort keys as data attributes (harness.report.runs_table). */
  function buildRuns(d, body) {
    var frag = document.createDocumentFragment(), whole = {};
    d.whole_run.forEach(function (i) { whole[i] = true; });
    function names(k) { return d.oracle_sets[k].map(function (o) { return d.oracle_values[o]; }); }
    for (var i = 0; i < d.n; i++) {
      var tr = document.createElement('tr'), ds = tr.dataset;
      var scenario = d.scenario[i], failed = names(d.failed[i]), pass = d.pass[i] === 1;
      ds.navigator = d.navigator_values[d.navigator[i]];
      ds.kind = d.kind_values[d.kind[i]];
      ds.scenario = scenario;
      ds.verdict = pass ? 'pass' : 'fail';
      ds.severity = d.severity_values[d.severity[i]];
      ds.night = d.night_values[d.night[i]];
      ds.applied = names(d.applied[i]).join(' ');
      ds.failed = failed.join(' ');
      ds.margin = d.margin[i] === null ? '' : String(d.margin[i]);
      ds.mindist = d.mindist[i] === null ? '' : String(d.mindist[i]);
      ds.run = whole[i] ? d.run[i] : scenario + d.run[i];
      if (!pass) tr.className = 'bad';
      td(tr, ds.navigator); td(tr, ds.kind);
      var name = td(tr, null), card = d.cards[i], label = d.degenerate[i];
      if (card) {
        var a = document.createElement('a');
        a.href = '#' + card; a.dataset.open = card; a.textContent = scenario;
        name.appendChild(a);
      } else {
        name.textContent = scenario;
      }
      if (label) {
        var note = document.createElement('span');
        note.className = 'degenerate';
        note.textContent = 'DEGENERATE start: ' + label + ' (a target starts inside the collision or passing ' +
          "distance: not the navigator's failure)";
        name.appendChild(document.createElement('br'));
        name.appendChild(note);
      }
      td(tr, ds.verdict); td(tr, ds.severity); td(tr, failed.join(', ') || '\\u2013');
      td(tr, fmt3(d.margin[i])); td(tr, fmt3(d.mindist[i])); td(tr, ds.night);
      frag.appendChild(tr);
    }
    body.appendChild(frag);
  }
  /* The failure map's dots (harness.report.failure_maps): one path per severity label (in the payload's
     order, passed first, collisions last and on top), each dot a
     round-capped zero-length stroke at the panel's data-to-SVG transform. */
  function drawMap(d, svg) {
    function xy(p, b, c) { var t = d.panels[p]; return (t[0] + t[1] * b).toFixed(1) + ' ' + (t[2] + t[3] * c).toFixed(1); }
    function add(attrs, dpath) {
      var el = document.createElementNS(svg.namespaceURI, 'path');
      Object.keys(attrs).forEach(function (k) { el.setAttribute(k, attrs[k]); });
      el.setAttribute('d', dpath);
      el.style.strokeLinecap = 'round';   /* matplotlib's own <style> sets every element's cap to butt */
      svg.appendChild(el);
    }
    var pts = d.points, byLabel = d.labels.map(function () { return []; });
    for (var i = 0; i < pts.panel.length; i++) {
      byLabel[pts.label[i]].push('M' + xy(pts.panel[i], pts.bearing[i], pts.course[i]) + 'h0');
    }
    byLabel.forEach(function (dots, k) {
      if (dots.length) add({'class': 'map-dots', 'data-label': d.labels[k], 'data-count': dots.length,
        fill: 'none', stroke: d.colors[k], 'stroke-width': d.dot_pt}, dots.join(''));
    });
    var s = d.searched, r = d.cross_pt / 2, crosses = [];
    for (var j = 0; j < s.panel.length; j++) {
      var c = xy(s.panel[j], s.bearing[j], s.course[j]).split(' '), x = +c[0], y = +c[1];
      crosses.push('M' + (x - r).toFixed(1) + ' ' + (y - r).toFixed(1) + 'l' + 2 * r + ' ' + 2 * r +
                   'm0 ' + (-2 * r) + 'l' + (-2 * r) + ' ' + 2 * r);
    }
    if (crosses.length) add({'class': 'map-crosses', 'data-count': crosses.length, fill: 'none', stroke: '#000',
                             'stroke-width': 0.7}, crosses.join(''));
  }
  function explore(table) {
    var body = table.tBodies[0], rows = Array.prototype.slice.call(body.rows);
    var selects = Array.prototype.slice.call(document.querySelectorAll('#runs-filters select'));
    function keep(tr) {
      return selects.every(function (s) {
        if (!s.value) return true;
        if (s.name === 'oracle') {
          var p = s.value.split(':'), list = (tr.dataset[p[0]] || '').split(' ');
          return list.indexOf(p[1]) >= 0;
        }
        return tr.dataset[s.name] === s.value;
      });
    }
    function apply() {
      var n = 0;
      rows.forEach(function (tr) { var ok = keep(tr); tr.hidden = !ok; if (ok) n++; });
      document.getElementById('runs-count').textContent = n + ' of ' + rows.length + ' runs shown';
    }
    selects.forEach(function (s) { s.addEventListener('change', apply); });
    document.getElementById('runs-reset').addEventListener('click', function () {
      selects.forEach(function (s) { s.value = ''; }); apply();
    });
    Array.prototype.forEach.call(table.tHead.querySelectorAll('th[data-key]'), function (th) {
      th.addEventListener('click', function () {
        var key = th.dataset.key, num = th.dataset.type === 'num', dir = th.dataset.dir === 'asc' ? 'desc' : 'asc';
        Array.prototype.forEach.call(table.tHead.querySelectorAll('th'), function (h) { delete h.dataset.dir; });
        th.dataset.dir = dir;
        function val(tr) { var v = tr.dataset[key] || ''; return num ? (v === '' ? null : parseFloat(v)) : v; }
        rows.sort(function (a, b) {
          var x = val(a), y = val(b);
          if (x === null || y === null) return (x === null) - (y === null);   /* missing values last */
          var c = num ? x - y : x.localeCompare(y);
          return dir === 'asc' ? c : -c;
        });
        var frag = document.createDocumentFragment();
        rows.forEach(function (tr) { frag.appendChild(tr); });
        body.appendChild(frag);
      });
    });
    Array.prototype.forEach.call(document.querySelectorAll('a[data-drill]'), function (a) {
      a.addEventListener('click', function () {
        var d = JSON.parse(a.dataset.drill);
        selects.forEach(function (s) { s.value = d[s.name] || ''; });
        apply();
      });
    });
    apply();
  }
  document.addEventListener('click', function (e) {
    var a = e.target.closest ? e.target.closest('a[data-open]') : null;
    if (a) { var c = document.getElementById(a.dataset.open); if (c) c.open = true; }
  });
  var table = document.getElementById('runs-table'), map = document.querySelector('#failure-map svg.figure');
  if (typeof DecompressionStream === 'undefined') { document.body.dataset.ready = 'unsupported'; return; }
  Promise.all([table ? payload('runs-data') : null, map ? payload('failure-map-data') : null,
               payload('cards-data')]).then(function (d) {
    if (d[2]) {
      Object.keys(d[2].bodies).forEach(function (id) {
        var card = document.getElementById(id);
        if (card) card.insertAdjacentHTML('beforeend', d[2].bodies[id]);
      });
    }
    if (table && d[0]) {
      buildRuns(d[0], table.tBodies[0]);
      var fallback = document.getElementById('runs-fallback');
      if (fallback) fallback.hidden = true;
      explore(table);
    }
    if (map && d[1]) drawMap(d[1], map);
    /* The rows moved what a fragment (#provenance) had scrolled to: scroll to it again. */
    var target = location.hash ? document.getElementById(decodeURIComponent(location.hash.slice(1))) : null;
    if (target && target.tagName !== 'DETAILS') target.scrollIntoView();
    document.body.dataset.ready = '1';
  }).catch(function (err) {
    document.body.dataset.ready = 'error';
    console.error('report: a payload could not be read: ' + err);
  });
})();
"""
