"""Build the self-contained HTML report of a run directory (a night, `mvff campaign --out DIR`
or `mvff run --out DIR`).

Reads stored runs only, through harness.storage (the runs table; steps restored for plots),
plus the night's `night.json` and `comparison.json` when present and the manifests of the other
nights under the same root for the history (harness.nightly's file models: the report sits
above the nightly, which never imports it).

By navigator: the headline and the compliance matrix (harness.campaign.matrix, the same
matrix `mvff campaign` prints, from the same rows: `stored_matrix`) have one part per navigator
that ran (the stored navigator column, harness.storage.runs.navigator_of), and a side-by-side
comparison when there are several. The runs table, the failed runs' cards and the inline script
are harness.report.explore's (docs/report.md).

Writes `<out>/index.html` and, for every run the page lists, its scenario as
`<out>/scenarios/<campaign>/<navigator>/<scenario id>.toml` (one encounter run by several
navigators has one file per navigator), so the printed `mvff run` command (absolute paths:
it works from any directory) reproduces that run exactly: the TOML holds the stored canonical scenario,
and the command names the navigator that ran it and, when they are not the defaults, its rule
base and its oracle profile (copied beside the report as `oracles/<name>-<hash>.toml` from the
profile the report was given or the one kept beside the runs, harness.storage.runs).
"""

from __future__ import annotations

import json
from importlib import resources
import re
import shlex
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from pydantic import ValidationError

from harness.atomic_files import write_text_atomic
from harness.campaign.matrix import ALL_COLUMN, Cell, ComplianceMatrix, compliance_matrix
from harness.campaign.summary import is_target_view, matrix_kind, summary_from_row
from harness.nightly.compare import BaselineStatus, ChangeKind, Comparison
from harness.nightly.manifest import MANIFEST_NAME, HistoryEntry, NightManifest, headline_of, list_nights, load_manifest
from harness.oracles import OracleConfig, default_oracle_config
from harness.report import explore, figures
from harness.report.failure_maps import failure_map_section
from harness.report.html import escape, Raw, anchor_id, fmt, page, table
from harness.report.navigators import Navigators
from harness.report.trend import oracle_trend_svgs
from harness.severity import frame_severities
from harness.storage.restore import restore_trajectories, scenario_of_row
from harness.storage.runs import (StoredRuns, finite_or_none, load_stored_runs, navigator_of, navigator_spec_of,
                                  stored_profile, write_profile)
from mvff.errors import InputError
from mvff.fuzzy import DEFAULT_RULE_BASE
from mvff.scenario_io import scenario_to_toml

__all__ = ["ReportConfig", "build_report"]

COMPARISON_NAME = "comparison.json"


@dataclass(frozen=True)
class ReportConfig:
    """worst_n: the 6 most severe runs (harness.severity) drawn in full; regression_plots: up
    to 6 runs with a new failure or drift drawn too; max_listed: at most 200 failed runs listed
    (a nightly of thousands stays a page; the dataset holds the rest), each with a card; max_rows:
    None (every run is in the filterable runs table, harness.report.runs_table) or at most that
    many."""

    worst_n: int = 6
    regression_plots: int = 6
    max_listed: int = 200
    max_rows: int | None = None


def _load_comparison(run_dir: Path) -> Comparison | None:
    path = run_dir / COMPARISON_NAME
    if not path.exists():
        return None
    try:
        return Comparison.model_validate(json.loads(path.read_text(encoding="utf-8")))
    except (OSError, json.JSONDecodeError, ValidationError) as exc:
        raise InputError(str(path), "<file>", "a comparison written by mvff nightly", str(exc)[:200]) from None


def _path_token(text: str) -> str:
    """A navigator name as one path component (a plugin spec may hold '/' or ':')."""
    return re.sub(r"[^A-Za-z0-9._-]+", "_", text).strip("._") or "navigator"


def _absolute_spec(spec: str) -> str:
    """A plugin file spec (`path/to/file.py:Class`) with its path made absolute when it is
    relative and the file is found from here, so the re-run works from any directory. A spec
    that is not found is kept as stored (relative to where the campaign ran), and the command
    shows it as given."""
    target, sep, attr = spec.rpartition(":")
    if not sep or not target.endswith(".py") or Path(target).is_absolute():
        return spec
    path = Path(target)
    return f"{path.resolve()}:{attr}" if path.is_file() else spec


class _Reruns:
    """Writes each listed run's scenario next to the report, once, and the command that re-runs
    exactly that run (module docstring). `oracles`: the profile the report was given; a run
    judged by another profile than the default gets that profile (the given one, or the one
    kept beside the runs) copied beside the report."""

    def __init__(self, run_dir: Path, out_dir: Path, manifest: NightManifest | None, oracles: OracleConfig,
                 navigators: Navigators):
        self.navigators = navigators      # the specs resolved once for the whole build
        self.run_dir = run_dir
        self.out_dir = out_dir
        self.generated = {c.campaign: c for c in manifest.campaigns if c.kind == "generated"} if manifest else {}
        self.oracles = oracles
        self._done: dict[tuple[str, str], list[str]] = {}
        self._profiles: dict[str, str] = {}

    def _oracles_option(self, row: dict[str, Any]) -> tuple[list[str], str | None]:
        """(`--oracles FILE` or nothing, a note when the profile is not known to the report)."""
        name, digest = row.get("oracles_name"), row.get("oracles_hash")
        if not isinstance(digest, str) or digest == default_oracle_config().hash:
            return [], None
        if digest not in self._profiles:
            profile = self.oracles if digest == self.oracles.hash else stored_profile(self.run_dir, name, digest)
            if profile is None:
                return [], (f"# judged by the oracle profile {name} ({digest}), not kept beside the runs: "
                            "add --oracles FILE naming that profile")
            self._profiles[digest] = str(write_profile(self.out_dir, profile).resolve())
        return ["--oracles", self._profiles[digest]], None

    def argv(self, row: dict[str, Any]) -> list[str]:
        """The `mvff run` command line of one stored run; its paths are absolute, so it works from
        any directory (a report moved away from its files keeps its relative links, not these)."""
        key = (row["campaign"], row["run_id"])
        if key not in self._done:
            scenario = scenario_of_row(row["scenario_json"], f"run {row['run_id']}")
            navigator = navigator_of(row)
            rel = Path("scenarios") / row["campaign"] / _path_token(navigator) / f"{scenario.id}.toml"
            write_text_atomic(self.out_dir / rel, scenario_to_toml(scenario))
            argv = ["mvff", "run", str((self.out_dir / rel).resolve()), "--navigator",
                    _absolute_spec(navigator_spec_of(row))]
            rule_base = row.get("rule_base")
            if isinstance(rule_base, str) and rule_base != DEFAULT_RULE_BASE:
                argv += ["--rule-base", rule_base]
            self._done[key] = argv + self._oracles_option(row)[0]
        return self._done[key]

    def command(self, row: dict[str, Any]) -> Raw:
        lines = [shlex.join(self.argv(row))]
        note = self._oracles_option(row)[1]
        if note:
            lines.append(note)
        gen = self.generated.get(row["campaign"])
        if gen is not None:
            lines.append("# or inside its campaign (which does not judge goal-reached):")
            lines.append(gen.source)
        return Raw("<pre>" + escape("\n".join(lines)) + "</pre>")


def _mcap_link(run_dir: Path, out_dir: Path, row: dict[str, Any]) -> Raw:
    return explore.recording_html(run_dir, out_dir, row)


def _failing(row: dict[str, Any]) -> list[dict[str, Any]]:
    return [r for r in row["oracle_results"] if r.get("applicable", True) is not False and not r["passed"]]


def _rate_class(rate: float | None) -> str:
    if rate is None:
        return ""
    return "m3" if rate >= 0.999 else "m2" if rate >= 0.9 else "m1" if rate >= 0.5 else "m0"


def _section(anchor: str, title: str, *content: str) -> str:
    return f'<section id="{anchor}"><h2>{escape(title)}</h2>{"".join(content)}</section>'


def _cards(items: Sequence[tuple[str, str]]) -> Raw:
    return Raw('<div class="cards">' + "".join(
        f'<div class="card"><div class="v">{escape(v)}</div><div class="k">{escape(k)}</div></div>'
        for k, v in items) + "</div>")


# ------------------------------------------------------------------------------------ sections


def _headline_cards(h) -> list[tuple[str, str]]:
    worst = "\u2013" if h.worst_margin is None else f"{h.worst_margin:.3g} {h.worst_units or ''}".strip()
    return [("runs", str(h.runs)), ("pass rate", "\u2013" if h.pass_rate is None else f"{100 * h.pass_rate:.1f} %"),
            ("failed runs", str(h.failed)), ("collisions", str(h.collisions)),
            (f"most severe: {h.worst_severity or 'n/a'} ({h.worst_oracle or 'n/a'})", worst
             + ("" if h.worst_ratio is None else f" ({h.worst_ratio:+.2f} x threshold)"))]


def _what_ran(stored: StoredRuns, manifest: NightManifest | None) -> str:
    """'night', 'campaign' or 'run': a night has its manifest; `mvff run --out` stores campaign `run`."""
    if manifest is not None:
        return "night"
    campaigns = set(map(str, stored.runs["campaign"])) if len(stored.runs) else set()
    return "run" if campaigns <= {"run"} else "campaign"


def _headline(stored: StoredRuns, comparison: Comparison | None, manifest: NightManifest | None) -> str:
    h = headline_of(stored)
    by_navigator = stored.by_navigator()
    cards: list[tuple[str, str]] = []
    what = _what_ran(stored, manifest)
    if manifest is None and comparison is None:
        # Not a night: no baseline and no exit code to speak of, only the runs' own verdicts.
        failing = h.failed > 0
        verdict = (f"{h.failed} of {h.runs} run(s) failed at least one oracle" if failing
                   else f"every one of the {h.runs} run(s) passed every oracle that applied")
        label = f"{what.upper()}: {'FAILED RUNS' if failing else 'ALL PASSED'}"
    elif comparison is None or comparison.status is BaselineStatus.NO_BASELINE:
        failing = h.failed > 0
        verdict = ("no baseline: the night is judged by its failures alone"
                   + (f" \u2013 {h.failed} failed run(s)" if failing else " \u2013 every run passed"))
    else:
        c = comparison.counts()
        cards += [("new failures", str(c["new-failure"])), ("drifts", str(c["drift"])), ("fixed", str(c["fixed"]))]
        failing = bool(comparison.failing)
        verdict = (f"{c['new-failure']} new failure(s), {c['drift']} metric drift(s) against the baseline"
                   if failing else "no regression against the baseline"
                   ) + f" ({c['new-scenario']} new, {c['missing-scenario']} missing scenario(s))"
    code = manifest.exit_code if manifest is not None else int(failing)
    css = "bad" if code else "ok"
    if manifest is not None or comparison is not None:
        label = f"{'FAIL' if code else 'PASS'} (exit {code})"
    # One block of cards per navigator: pooling navigators would mix a baseline's failures
    # into the navigator under test.
    parts = [f"<h3 id=\"{anchor_id('headline', nav)}\">navigator {escape(nav)}</h3>"
             + _cards(_headline_cards(headline_of(runs))) for nav, runs in by_navigator]
    if not by_navigator:
        parts.append(_cards(_headline_cards(h)))
    if cards:
        parts.append(_cards(cards))
    rows = []
    for (campaign, nav), runs in stored.by_campaign_and_navigator():
        ch = headline_of(runs)
        kind = next((c.kind for c in manifest.campaigns if c.campaign == campaign), "") if manifest else ""
        rows.append((campaign, nav, kind, ch.runs, ch.passed, ch.failed,
                     "\u2013" if ch.pass_rate is None else f"{100 * ch.pass_rate:.1f} %", ch.collisions,
                     ch.worst_severity or "\u2013", fmt(ch.worst_margin, 3, ch.worst_units or ""),
                     ch.worst_oracle or "\u2013"))
    return _section("headline", "Headline", *parts,
                    f'<div class="verdict {css}">{escape(label)}: {escape(verdict)}</div>',
                    table(["campaign", "navigator", "kind", "runs", "passed", "failed", "pass rate", "collisions",
                           "most severe", "its margin", "its oracle"], rows))


def _run_row_index(stored: StoredRuns) -> dict[tuple[str, str], dict[str, Any]]:
    return {(r["campaign"], r["run_id"]): r for r in stored.runs.to_dict("records")}


def _plots(stored: StoredRuns, rows: Sequence[dict[str, Any]], prefix: str,
           navigators: Navigators) -> dict[tuple[str, str], str]:
    """Trajectory SVG per (campaign, run id), from the stored steps."""
    if not rows:
        return {}
    frame = pd.DataFrame(rows)
    out = {}
    for b, batch in enumerate(restore_trajectories(stored.run_dir / "dataset", frame)):
        for k, key in enumerate(batch.keys):
            row = next(r for r in rows if (r["campaign"], r["run_id"]) == key)
            failing = _failing(row)
            names = sorted({r["name"] for r in failing})
            title = f"{row['scenario_id']} ({navigator_of(row)}, {row['encounter']})" + (
                f"\nfailed: {', '.join(names)}" if names else "\npassed")
            out[key] = figures.trajectory_svg(batch.trajectory, k, f"{prefix}{b}-{k}", title=title,
                                              failures=failing,
                                              ca_circle="ca_circle" in navigators.overlays(row))
    return out


def _case(row: dict[str, Any], svg: str | None, run_dir: Path, out_dir: Path, reruns: _Reruns,
          extra: str = "") -> str:
    failing = _failing(row)
    oracle_rows = [(r.get("rule") or "", r["name"], r.get("target") or "own ship", r.get("t_min"),
                    f"{fmt(finite_or_none(r.get('actual')), 4)} {r.get('units') or ''}", r.get("expected") or "",
                    fmt(finite_or_none(r.get("margin")), 4)) for r in failing]
    info = [f"<h3 id=\"{anchor_id('run', row['campaign'], row['run_id'])}\">{escape(row['scenario_id'])}</h3>",
            table(["campaign", "run id", "navigator", "encounter", "passed", "min distance (nm)",
                   "DCPA at action (nm)", "max course change (deg)", "COLREG score", "worst margin"],
                  [(row["campaign"], row["run_id"], navigator_of(row), row["encounter"], bool(row["passed"]),
                    finite_or_none(row.get("min_dist_nm")), finite_or_none(row.get("min_dcpa_at_action_nm")),
                    finite_or_none(row.get("max_course_change_deg")), finite_or_none(row.get("colregs_score")),
                    finite_or_none(row.get("worst_margin")))]),
            extra]
    if oracle_rows:
        info.append(table(["rule", "oracle", "target", "t (min)", "actual", "expected", "margin"], oracle_rows,
                          css="failures"))
    info.append(Raw(_witness_html(row, run_dir)))
    info.append(Raw(f"<div>recording: {_mcap_link(run_dir, out_dir, row)}</div><div>re-run:</div>"))
    info.append(reruns.command(row))
    return f'<div class="case">{svg or ""}<div class="info">{"".join(info)}</div></div>'


def _worst_rows(stored: StoredRuns, n: int) -> list[dict[str, Any]]:
    """The n most severe runs (harness.severity: collision, near miss, each oracle kind, then
    the margin normalised by its oracle's threshold); ties by campaign and scenario."""
    runs = stored.runs
    keys = [sev.key for sev in frame_severities(runs)]
    key = runs.assign(_r=[k[0] for k in keys], _m=[k[1] for k in keys])
    order = key.sort_values(["_r", "_m", "campaign", "scenario_id"]).head(n)
    return order.drop(columns=["_r", "_m"]).to_dict("records")


def _worst_section(stored: StoredRuns, run_dir: Path, out_dir: Path, reruns: _Reruns, config: ReportConfig) -> str:
    """The `worst_n` most severe runs of each navigator (a baseline's collisions would otherwise
    crowd out the navigator under test)."""
    by_navigator = [(nav, _worst_rows(sub, config.worst_n)) for nav, sub in stored.by_navigator()]
    plots = _plots(stored, [r for _, rows in by_navigator for r in rows], "worst", reruns.navigators)
    note = ("<p class=\"muted\">Per navigator: collisions first, then near misses, then failed runs by "
            "oracle kind, each by its margin relative to the oracle's threshold (harness.severity). "
            "Tracks: x = east, y = north (nm), equal scale; squares mark the starts, dots "
            "every 5 min (labelled every 10), crosses where an oracle failed. Re-run commands are "
            "relative to this report's directory and name the navigator that ran the case.</p>")
    parts = [note]
    for nav, rows in by_navigator:
        parts.append(f"<h3 id=\"{anchor_id('worst', nav)}\">navigator {escape(nav)} ({len(rows)})</h3>")
        parts += [_case(r, plots.get((r["campaign"], r["run_id"])), run_dir, out_dir, reruns) for r in rows]
    return _section("worst", f"Worst cases ({sum(len(rows) for _, rows in by_navigator)})", *parts)


def _change_rows(changes: Sequence, index: dict, run_anchor: set) -> list[tuple]:
    rows = []
    for c in changes:
        link = (Raw(f'<a href="#{anchor_id("run", c.campaign, c.run_id)}">{escape(c.scenario_id)}</a>')
                if (c.campaign, c.run_id) in run_anchor else c.scenario_id)
        before, after = c.before, c.after
        if c.kind in (ChangeKind.NEW_FAILURE, ChangeKind.FIXED):
            word = {None: "not applicable", True: "pass", False: "fail"}
            before, after = word[before], word[after]
        elif c.kind in (ChangeKind.NEW_SCENARIO, ChangeKind.MISSING_SCENARIO):
            word = {None: "\u2013", True: "passed", False: "failed"}
            before, after = word[before], word[after]
        rows.append((c.kind.value, c.key.split("/", 1)[0], link, c.item or "\u2013", before, after,
                     c.tolerance))
    return rows


def _regressions_section(stored: StoredRuns, comparison: Comparison | None, run_dir: Path, out_dir: Path,
                         reruns: _Reruns, config: ReportConfig) -> str:
    if comparison is None:
        return _section("regressions", "Regressions against the baseline",
                        "<p>No comparison in this directory (only <code>mvff nightly</code> compares).</p>")
    if comparison.status is BaselineStatus.NO_BASELINE:
        return _section("regressions", "Regressions against the baseline",
                        f"<p>No baseline: {escape(str(comparison.baseline_path))} does not exist. Accept "
                        "tonight's results with <code>mvff baseline update --from NIGHT_DIR</code>.</p>")
    index = _run_row_index(stored)
    failing = comparison.failing
    keys = []
    for c in failing:
        if (c.campaign, c.run_id) in index and (c.campaign, c.run_id) not in keys:
            keys.append((c.campaign, c.run_id))
    plot_rows = [index[k] for k in keys[: config.regression_plots]]
    plots = _plots(stored, plot_rows, "reg", reruns.navigators)
    anchors = {(r["campaign"], r["run_id"]) for r in plot_rows}
    headers = ["change", "group", "scenario", "oracle / metric", "baseline", "tonight", "tolerance"]
    head = (f"<p>Baseline {escape(str(comparison.baseline_path))} (from {escape(str(comparison.baseline_source))}, "
            f"{escape(str(comparison.baseline_created_utc))}); {comparison.n_compared} scenario(s) compared.</p>")
    parts = [head]
    if failing:
        parts.append("<h3>New failures and drifts (these fail the night)</h3>")
        parts.append(table(headers, _change_rows(failing, index, anchors), row_classes=["bad"] * len(failing)))
    else:
        parts.append('<div class="verdict ok">No new failure and no metric beyond its tolerance.</div>')
    fixed = comparison.of_kind(ChangeKind.FIXED)
    if fixed:
        parts.append("<h3>Fixed</h3>")
        parts.append(table(headers, _change_rows(fixed, index, anchors), row_classes=["good"] * len(fixed)))
    for kind, title in ((ChangeKind.NEW_SCENARIO, "New scenarios (not in the baseline)"),
                        (ChangeKind.MISSING_SCENARIO, "Missing scenarios (in the baseline, not run tonight)")):
        items = comparison.of_kind(kind)
        if items:
            parts.append(f"<details><summary>{escape(title)}: {len(items)}</summary>"
                         + table(headers, _change_rows(items[: config.max_listed], index, anchors)) + "</details>")
    for key in keys[: config.regression_plots]:
        row = index[key]
        mine = [c for c in failing if (c.campaign, c.run_id) == key]
        extra = table(["change", "before", "after"], [(c.kind.value, *c.describe().split(" -> ", 1))
                                                      if " -> " in c.describe() else (c.kind.value, "", c.describe())
                                                      for c in mine])
        parts.append(_case(row, plots.get(key), run_dir, out_dir, reruns, extra=extra))
    return _section("regressions", "Regressions against the baseline", *parts)


def stored_matrix(stored: StoredRuns) -> ComplianceMatrix:
    """The compliance matrix (harness.campaign.matrix) of stored runs, one table per navigator.

    Rows of a table are the campaign's own (harness.campaign.summary.matrix_kind: a generated
    run's kind, else its stored encounter type), from the same rows through the same
    constructor as `mvff campaign`'s matrix; navigating targets' own runs (harness.campaign.summary.
    is_target_view) are left out, as the campaign leaves them out."""
    rows = [row for row in stored.runs.to_dict("records") if not is_target_view(row["scenario_json"])]
    summaries = [summary_from_row(row, index=k, kind=matrix_kind(row["scenario_id"], row["encounter"]),
                                  encounter=row["encounter"],
                                  navigator=navigator_of(row), scenario_id=row["scenario_id"])
                 for k, row in enumerate(rows)]
    return compliance_matrix(summaries)


_COUNT_DRILLS = {"runs": {}, "runs passing every oracle": {"verdict": "pass"},
                 "collisions": {"severity": "collision"}}


def _drill(navigator: str, kind: str, label: str) -> dict[str, str] | None:
    """The runs-table filters of one matrix cell (explore.EXPLORE_JS sets them on a click)."""
    base = {"navigator": navigator, **({} if kind == ALL_COLUMN else {"kind": kind})}
    if label in _COUNT_DRILLS:
        return base | _COUNT_DRILLS[label]
    return base | {"oracle": f"applied:{label.split(' [', 1)[0]}"}


def _drill_link(text: str, drill: dict[str, str] | None) -> str:
    if drill is None:
        return text
    return f'<a href="#runs" class="drill" data-drill="{escape(json.dumps(drill))}">{text}</a>'


def _matrix_table(columns: Sequence[str], rows: Sequence[tuple[str, Sequence[Any]]], corner: str,
                  drill: Callable[[str, str], dict[str, str] | None] = lambda column, label: None) -> str:
    head = "".join(f"<th>{escape(c)}</th>" for c in columns)
    body = []
    for label, values in rows:
        cells = []
        for column, v in zip(columns, values):
            if v is None:
                cells.append('<td class="muted">\u2013</td>')
            elif isinstance(v, Cell):
                pct = "" if v.rate is None else f"<br>{100 * v.rate:.0f} %"
                cells.append(f'<td class="rate {_rate_class(v.rate)}">'
                             f"{_drill_link(escape(str(v)) + pct, drill(column, label))}</td>")
            else:
                cells.append(f"<td>{_drill_link(escape(str(v)), drill(column, label))}</td>")
        body.append(f"<tr><th>{escape(label)}</th>{''.join(cells)}</tr>")
    return (f"<table><thead><tr><th>{escape(corner)}</th>{head}</tr></thead>"
            f"<tbody>{''.join(body)}</tbody></table>")


def _matrix_section(matrix: ComplianceMatrix) -> str:
    """Per navigator: runs where each oracle applied, how many passed, the worst margin."""
    note = ("<p class=\"muted\">Per navigator, per encounter type: passed / runs the oracle applied to "
            "(worst margin in the oracle's units; negative = violated by that much). A run's verdict on a "
            "per-target oracle covers all its targets (harness.verdicts). The same matrix as "
            "<code>mvff campaign</code> prints: the same function over the same rows, grouped by the "
            "campaign's encounter kinds (harness.campaign.summary.matrix_kind). A cell shows its runs in "
            "the runs table. Navigating targets' own runs are not in it (as in the campaign's); the runs "
            "table lists them as <i>(target's view)</i>.</p>")
    parts = [note]
    for nav in matrix.navigators:
        columns, rows = matrix.grid(nav)
        parts.append(f"<h3 id=\"{anchor_id('matrix', nav)}\">navigator {escape(nav)}</h3>")
        parts.append(_matrix_table(columns, rows, "oracle [units]",
                                   lambda column, label, nav=nav: _drill(nav, column, label)))
    if not matrix.navigators:
        parts.append("<p>No runs.</p>")
    return _section("matrix", "Compliance matrix", *parts)


def _comparison_section(matrix: ComplianceMatrix) -> str:
    """The navigators side by side (all encounter types), when there are several."""
    navigators, rows = matrix.comparison()
    note = ("<p class=\"muted\">Each navigator's <code>all</code> column of its compliance matrix: "
            "passed / runs the oracle applied to (worst margin).</p>")
    return _section("comparison", f"Navigators compared ({len(navigators)})", note,
                    _matrix_table(navigators, rows, "oracle [units]",
                                  lambda column, label: _drill(column, ALL_COLUMN, label)))


def _distributions_section(stored: StoredRuns, oracles: OracleConfig) -> str:
    t = stored.targets
    svgs = [
        figures.histogram_svg(list(stored.runs["min_dist_nm"]), "dist-min", xlabel="minimum distance (nm)",
                              title="minimum distance per run",
                              lines=[(oracles.collision_dist_nm, "collision"),
                                     (oracles.min_passing_dist_nm, "min passing")]),
        figures.histogram_svg(list(t["dcpa_at_first_action_nm"]), "dist-dcpa", xlabel="DCPA at first action (nm)",
                              title="DCPA at first action per target",
                              lines=[(oracles.min_passing_dist_nm, "min passing")]),
        figures.histogram_svg(list(t["max_heading_change_deg"]), "dist-course", xlabel="max course change (deg)",
                              title="max course change per target",
                              lines=[(oracles.readily_apparent_deg, "readily apparent")]),
    ]
    note = ("<p class=\"muted\">Course change: largest course alteration (own heading minus the heading "
            "of the same scenario run without avoidance) from when the encounter first posed a risk up "
            "to the closest approach (harness.metrics); DCPA at first action: the predicted miss distance "
            f"when own ship first altered course by more than {oracles.action_detect_deg:g} deg. Threshold "
            f"lines: oracle profile '{escape(oracles.name)}' ({oracles.hash}); collision rule: {escape(oracles.collision.describe(oracles.collision_dist_nm))}.</p>")
    return _section("distributions", "Distributions", note, '<div class="figures">' + "".join(svgs) + "</div>")


def _witness_html(row: dict[str, Any], run_dir: Path) -> str:
    """The run's witness label (harness.witness), its manoeuvre and the command replaying it."""
    label = row.get("witness_label")
    if not isinstance(label, str):
        return ""
    replay = row.get("witness_replay")
    command = shlex.join(["mvff", "run", str((Path(run_dir) / replay).resolve())]) if isinstance(replay, str) else ""
    what = (f"{escape(str(row.get('witness_spec')))} passes every oracle" if label == "avoidable" else
            f"no manoeuvre passes; closest {escape(str(row.get('witness_spec')))} fails "
            f"{escape(str(row.get('witness_failed_oracles')))}")
    return (f'<div class="witness">witness: <b>{escape(label)}</b>: {what}'
            + (f"<br>replay: <code>{escape(command)}</code>" if command else "") + "</div>")


def _history_section(history: Sequence[HistoryEntry], current: str | None) -> str:
    good = [h for h in history if h.manifest is not None]
    rows = []
    for h in history:
        m = h.manifest
        if m is None:
            rows.append((h.night_id, "unreadable", "", "", "", "", "", "", h.problem or ""))
            continue
        hl = m.headline
        rows.append((Raw(f"<b>{escape(h.night_id)}</b>") if h.night_id == current else h.night_id, m.profile,
                     hl.runs, "\u2013" if hl.pass_rate is None else f"{100 * hl.pass_rate:.1f} %", hl.collisions,
                     fmt(hl.worst_margin, 3, hl.worst_units or ""), m.changes.get("new-failure", 0) if m.baseline_status == "compared" else "\u2013",
                     m.changes.get("drift", 0) if m.baseline_status == "compared" else "\u2013",
                     f"exit {m.exit_code}, rules {m.rule_base_hash[:8]}"))
    parts = [table(["night", "profile", "runs", "pass rate", "collisions", "worst margin", "new failures",
                    "drifts", "result"], rows)]
    if len(good) >= 2:
        parts.insert(0, '<div class="figures">' + figures.history_svg(
            [h.night_id for h in good], [h.manifest.headline.pass_rate for h in good],
            [h.manifest.headline.collisions for h in good], [h.manifest.headline.worst_margin for h in good],
            "history") + "</div>")
    trends = oracle_trend_svgs(history)
    if trends:
        parts.append("<h3>Pass rate of each oracle per night, by navigator</h3>"
                     '<div class="figures">' + "".join(trends) + "</div>")
    else:
        parts.append('<p class="muted">Per-oracle trend: needs two or more nights whose manifest holds '
                     "oracle_rates (nights written since it was added).</p>")
    return _section("history", f"History ({len(history)} night(s) under this root)", *parts)


def _provenance_section(stored: StoredRuns, manifest: NightManifest | None, comparison: Comparison | None,
                        navigators: Navigators) -> str:
    runs = stored.runs
    items: list[tuple[str, Any]] = []
    if manifest is not None:
        items += [("night", manifest.night_id), ("command line", Raw(f"<code>{escape(manifest.command_line)}</code>")),
                  ("profile", manifest.profile), ("generated campaign seed", manifest.seed),
                  ("navigator override", manifest.navigator or "none (each scenario's own)"),
                  ("started (UTC)", manifest.started_utc), ("finished (UTC)", manifest.finished_utc),
                  ("wall time (runs and judging)", f"{manifest.wall_time_s:.1f} s"),
                  ("code version", manifest.code_version), ("rule-base hash", manifest.rule_base_hash)]
        items += [(f"version: {k}", v) for k, v in sorted(manifest.versions.items())]
        for c in manifest.campaigns:
            items.append((f"campaign {c.campaign} ({c.kind})", Raw(f"<code>{escape(c.source)}</code>, "
                                                                   f"{c.n_scenarios} scenario(s)")))
    items += [("navigators in the runs", ", ".join(f"{nav}: {sub.n_runs} run(s)" for nav, sub in stored.by_navigator())
               or "\u2013"),
              ("oracle profiles in the runs", _profiles_in(runs)),
              ("code versions in the runs", ", ".join(sorted(set(map(str, runs.get("code_version", [])))))),
              ("rule-base hashes in the runs", ", ".join(sorted(set(map(str, runs.get("rule_base_hash", [])))))),
              ("scenario seeds", _seed_summary(runs.get("seed", [])))]
    if comparison is not None and comparison.status is BaselineStatus.COMPARED:
        items += [("baseline", f"{comparison.baseline_path} (from {comparison.baseline_source}, "
                               f"{comparison.baseline_created_utc})"),
                  ("baseline rule-base hashes", ", ".join(comparison.baseline_rule_base_hashes))]
    per_navigator = table(["navigator", "spec", "version", "package (as installed now)", "params hash", "runs"],
                          navigators.provenance(runs))
    return _section("provenance", "Provenance", "<h3>Navigators</h3>", per_navigator,
                    "<h3>Runs</h3>", table(["item", "value"], items))


def _profiles_in(runs: Any) -> str:
    """'name (hash)' of every oracle profile that judged the stored runs, with run counts."""
    if "oracles_name" not in runs or not len(runs):
        return "\u2013"
    counts = runs.groupby(["oracles_name", "oracles_hash"], dropna=False).size()
    return ", ".join(f"{name} ({digest}): {n} run(s)" for (name, digest), n in counts.items())


def _seed_summary(seeds: Any) -> str:
    values = sorted({int(s) for s in seeds if s is not None and not (isinstance(s, float) and np.isnan(s))})
    if not values:
        return "\u2013"
    if len(values) <= 12:
        return ", ".join(map(str, values))
    return f"{len(values)} distinct, {values[0]} .. {values[-1]}"


# ------------------------------------------------------------------------------------ entry point


def _profile_of(stored: StoredRuns) -> OracleConfig | None:
    """The one oracle profile that judged every stored run, when it is known (module docstring)."""
    runs = stored.runs
    if "oracles_hash" not in runs or not len(runs):
        return None
    pairs = set(zip(runs["oracles_name"], runs["oracles_hash"]))
    return stored_profile(stored.run_dir, *pairs.pop()) if len(pairs) == 1 else None


def build_report(run_dir: str | Path, out_dir: str | Path | None = None, *, stored: StoredRuns | None = None,
                 config: ReportConfig = ReportConfig(), oracles: OracleConfig | None = None) -> Path:
    """Write the report of run_dir to out_dir (default run_dir/report); returns index.html's path.

    oracles: the profile whose thresholds the distributions draw (default: the one profile that
    judged the stored runs when it is known, else the packaged default)."""
    run_dir = Path(run_dir)
    out_dir = Path(out_dir) if out_dir is not None else run_dir / "report"
    manifest_path = run_dir / MANIFEST_NAME
    manifest = load_manifest(manifest_path) if manifest_path.exists() else None
    comparison = _load_comparison(run_dir)
    stored = stored if stored is not None else load_stored_runs(run_dir)
    oracles = oracles or _profile_of(stored) or default_oracle_config()
    history = list_nights(run_dir.parent) if manifest is not None else []
    out_dir.mkdir(parents=True, exist_ok=True)
    navigators = Navigators()
    reruns = _Reruns(run_dir, out_dir, manifest, oracles, navigators)
    matrix = stored_matrix(stored)
    several = len(matrix.navigators) > 1
    what = _what_ran(stored, manifest)
    views = explore.run_views(stored.runs, manifest.night_id if manifest is not None else "\u2013")
    has_recordings = (run_dir / "mcap").is_dir() and any((run_dir / "mcap").rglob("*.mcap"))
    # The layout the Foxglove line names, beside the report (copied once; kept when present).
    layout = out_dir / explore.FOXGLOVE_LAYOUT
    if not layout.exists():
        write_text_atomic(layout, resources.files("harness.data").joinpath("foxglove_layout.json")
                          .read_text(encoding="utf-8"))

    body = [
        _headline(stored, comparison, manifest),
        _regressions_section(stored, comparison, run_dir, out_dir, reruns, config),
        _matrix_section(matrix),
        *([_comparison_section(matrix)] if several else []),
        explore.runs_section(views, config.max_rows, config.max_listed),
        _distributions_section(stored, oracles),
        _worst_section(stored, run_dir, out_dir, reruns, config),
        explore.cards_section(views, run_dir, out_dir, reruns.command, navigators.circle_nm, config.max_listed,
                              has_recordings),
        failure_map_section(stored),  # harness.search's failure map (issue 28), a section of its own
    ]
    if manifest is not None:
        body.append(_history_section(history, manifest.night_id))
    body.append(_provenance_section(stored, manifest, comparison, navigators))
    nav = [("headline", "Headline"), ("regressions", "Regressions"), ("matrix", "Compliance"),
           *([("comparison", "Navigators compared")] if several else []), ("runs", "Runs"),
           ("distributions", "Distributions"), ("worst", "Worst cases"), ("failed", "Failed runs")]
    if manifest is not None:
        nav.append(("history", "History"))
    nav.append(("provenance", "Provenance"))
    names = ", ".join(matrix.navigators) or "none"
    if manifest is not None:
        title = f"mvff nightly {manifest.night_id}"
    elif what == "campaign":
        title = f"mvff campaign {', '.join(sorted(set(map(str, stored.runs['campaign']))))}"
    else:
        title = f"mvff runs in {run_dir.name}"
    subtitle = (f"{stored.n_runs} runs of {len(matrix.navigators)} navigator(s): {names}; judged against the "
                "COLREGs by the harness's oracles; every figure is drawn from stored runs")
    return write_text_atomic(out_dir / "index.html", page(title, subtitle, nav, body, script=explore.EXPLORE_JS))
