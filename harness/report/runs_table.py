"""The report's runs table: every run, filterable and sortable, its rows built in the browser
from a compact columnar payload (harness.report.payload).

The payload (`runs_payload`, version 1) holds one array per column, in the table's row order:
strings that repeat (navigator, encounter type, severity, night, oracle names, the sets of
applied and failed oracles) are indices into shared dictionaries; the scenario id is stored
once and the run id as what follows the scenario id in it (`<scenario id>~<hash>`), whole
when it does not start with it; the two numeric columns are rounded to what the table shows,
3 significant digits (`SHOWN_DIGITS`, the same `fmt` as every other table of the report; an
integer from 1000 on), so sorting orders what is displayed. The cards' ids and the degenerate
labels are sparse maps from row index.

The script (harness.report.explore) turns it into one <tr> per run carrying the same data
attributes as before (navigator, kind, scenario, verdict, severity, night, applied, failed,
margin, mindist, run), so filtering, sorting and the matrix drill-down work on rows as they
did when the rows were written into the page.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from harness.report.html import escape, fmt
from harness.report.payload import payload_element
from harness.storage.runs import finite_or_none

__all__ = ["RUNS_PAYLOAD_ID", "SHOWN_DIGITS", "runs_payload", "runs_table_section", "shown_number"]

RUNS_PAYLOAD_ID = "runs-data"
SHOWN_DIGITS = 3
PAYLOAD_VERSION = 1
COLUMNS = (("navigator", "text", "navigator"), ("kind", "text", "encounter type"), ("scenario", "text", "scenario"),
           ("verdict", "text", "verdict"), ("severity", "text", "severity"), ("failed", "text", "failed oracles"),
           ("margin", "num", "worst margin"), ("mindist", "num", "min distance (nm)"), ("night", "text", "night"))


def shown_number(value: Any) -> float | None:
    """A number as the table shows it (SHOWN_DIGITS significant digits); None when absent."""
    x = finite_or_none(value)
    return None if x is None else float(fmt(float(x), SHOWN_DIGITS))


class _Dictionary:
    """Distinct values in first-seen order; `index` adds a value once."""

    def __init__(self) -> None:
        self.values: list[Any] = []
        self._at: dict[Any, int] = {}

    def index(self, value: Any) -> int:
        if value not in self._at:
            self._at[value] = len(self.values)
            self.values.append(value)
        return self._at[value]


def runs_payload(views: Sequence[Any], card_ids: dict[tuple[str, str], str],
                 degenerate: Callable[[dict[str, Any]], str | None]) -> dict[str, Any]:
    """The columnar payload of `views` (explore.RunView, in row order); card_ids: the carded
    runs' card element ids by (campaign, run id)."""
    dicts = {name: _Dictionary() for name in ("navigator", "kind", "severity", "night", "oracle")}
    sets = _Dictionary()
    cols: dict[str, list[Any]] = {name: [] for name in ("navigator", "kind", "severity", "night", "pass", "applied",
                                                         "failed", "scenario", "run", "margin", "mindist")}
    whole_run: list[int] = []
    cards: dict[str, str] = {}
    labels: dict[str, str] = {}
    for i, v in enumerate(views):
        r = v.row
        for name in ("navigator", "kind", "severity", "night"):
            cols[name].append(dicts[name].index(getattr(v, name)))
        cols["pass"].append(0 if v.verdict == "fail" else 1)
        for name in ("applied", "failed"):
            cols[name].append(sets.index(tuple(dicts["oracle"].index(o) for o in getattr(v, name))))
        scenario, run = str(r["scenario_id"]), str(r["run_id"])
        cols["scenario"].append(scenario)
        if run.startswith(scenario):
            cols["run"].append(run[len(scenario):])
        else:
            cols["run"].append(run)
            whole_run.append(i)
        cols["margin"].append(shown_number(r.get("worst_margin")))
        cols["mindist"].append(shown_number(r.get("min_dist_nm")))
        if v.key in card_ids:
            cards[str(i)] = card_ids[v.key]
        label = degenerate(r)
        if label:
            labels[str(i)] = label
    return {"version": PAYLOAD_VERSION, "n": len(views), **{f"{k}_values": d.values for k, d in dicts.items()},
            "oracle_sets": [list(s) for s in sets.values], **cols, "whole_run": whole_run, "cards": cards,
            "degenerate": labels}


def _select(name: str, label: str, values: Sequence[tuple[str, str]]) -> str:
    options = '<option value="">any</option>' + "".join(
        f'<option value="{escape(v)}">{escape(t)}</option>' for v, t in values)
    return f'<label>{escape(label)} <select name="{name}" data-filter="{name}">{options}</select></label>'


def runs_table_section(views: Sequence[Any], card_ids: dict[tuple[str, str], str],
                       degenerate: Callable[[dict[str, Any]], str | None]) -> str:
    """The runs section: filters, the table's head, an empty body the script fills from the
    payload of every run, and what to do without a script."""

    def distinct(get: Callable[[Any], Sequence[str] | str]) -> list[str]:
        out: dict[str, None] = {}
        for v in views:
            vals = get(v)
            out.update(dict.fromkeys([vals] if isinstance(vals, str) else vals))
        return list(out)

    oracles = sorted(distinct(lambda v: v.applied))
    filters = [
        _select("navigator", "navigator", [(x, x) for x in distinct(lambda v: v.navigator)]),
        _select("kind", "encounter type", [(x, x) for x in distinct(lambda v: v.kind)]),
        _select("oracle", "oracle", [(f"failed:{o}", f"{o} failed") for o in oracles]
                + [(f"applied:{o}", f"{o} applied") for o in oracles]),
        _select("verdict", "verdict", [("fail", "failed"), ("pass", "passed")]),
        _select("severity", "severity", [(x, x) for x in distinct(lambda v: v.severity)]),
        _select("night", "night", [(x, x) for x in distinct(lambda v: v.night)]),
    ]
    head = "".join(f'<th data-key="{k}" data-type="{t}" title="sort">{escape(label)}</th>' for k, t, label in COLUMNS)
    note = ('<p class="muted">Filter, then sort by a column header (again to reverse); a matrix cell '
            "drills down to its runs here, a failed run's scenario opens its card below. The oracle "
            f"filter: runs an oracle applied to, or failed. Margins and distances to {SHOWN_DIGITS} significant "
            "digits (the dataset holds them whole).</p>")
    fallback = ('<p class="muted" id="runs-fallback">The rows are drawn by the page\'s script, which needs a '
                "browser with DecompressionStream (Chromium 80, Firefox 113, Safari 16.4 or later); every run is "
                "in the dataset: <code>mvff query DIR/dataset \"SELECT * FROM runs\"</code>.</p>")
    return (f'<section id="runs"><h2>Runs ({len(views)})</h2>{note}<div id="runs-filters" class="filters">'
            f'{"".join(filters)} <button type="button" id="runs-reset">reset</button> '
            f'<span id="runs-count" class="muted">0 of {len(views)} runs shown</span></div>{fallback}'
            f'<table id="runs-table" class="runs"><thead><tr>{head}</tr></thead><tbody></tbody></table>'
            f"{payload_element(RUNS_PAYLOAD_ID, runs_payload(views, card_ids, degenerate))}</section>")
