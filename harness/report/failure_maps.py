"""The report's failure-map section: pass, fail and severity over the encounter geometry of the
stored runs (harness.search.failure_map), searched runs' failures crossed. Its own module so the
report builder needs one call.

matplotlib draws the frame (panels, their titles with the counts, axes, legend) without the
points; the points go into a payload (harness.report.payload) with each panel's data-to-SVG
transform, and the page's script draws them as one path per severity label, the most severe on
top (explore.EXPLORE_JS).
As matplotlib markers every dot was a `<use>` element of ~90 bytes, 1.8 MB for a 10,000-run
night; as payload columns a dot is a few bytes. Every point stays: its bearing and course are
rounded to whole degrees (`MAP_PRECISION_DEG`; a degree is 0.6 pt of a 216-pt panel, a dot is
2.6 pt across), nothing is merged or dropped.
"""

from __future__ import annotations

import math
from typing import Any

from harness.report.html import escape
from harness.report.payload import payload_element
from harness.report.svg import figure_svg

__all__ = ["MAP_PAYLOAD_ID", "MAP_PRECISION_DEG", "failure_map_section", "map_payload"]

MAP_PAYLOAD_ID = "failure-map-data"
MAP_PRECISION_DEG = 1
# matplotlib's scatter sizes in failure_map_figure (points squared): the dot's and the cross's
# width is their square root.
DOT_AREA_PT2, CROSS_AREA_PT2 = 7.0, 14.0
_LIMIT_DEG = 180.0


def _transform(ax: Any, width_pt: float, height_pt: float) -> list[float]:
    """[x0, x per degree, y0, y per degree] from (bearing, course) in degrees to the SVG's user
    units (matplotlib writes its SVG in points, y down), after the figure's layout ran."""
    pos = ax.get_position()
    span = 2 * _LIMIT_DEG
    return [round(width_pt * (pos.x0 + pos.width / 2), 3), round(width_pt * pos.width / span, 5),
            round(height_pt * (1 - pos.y0 - pos.height / 2), 3), round(-height_pt * pos.height / span, 5)]


def map_payload(fig: Any, points: list, marked: list) -> dict[str, Any]:
    """The points of `fig`'s panels (failure_map_figure(points, ..., marked, dots=False), already
    drawn), as failure_map_figure would place them: dots per panel, passed first so failures lie
    on top; searched failures as crosses."""
    from harness.search.failure_map import map_panels, severity_color
    from harness.severity import COLLISION_LABEL, NEAR_MISS_LABEL, PASSED_LABEL

    navigators, types = map_panels(points, marked)
    width_pt, height_pt = (float(v) * 72 for v in fig.get_size_inches())
    panel_of = {(nav, typ): r * len(types) + c for r, nav in enumerate(navigators) for c, typ in enumerate(types)}
    axes = fig.axes[:len(panel_of)]
    # Drawn by severity, most severe on top: passed, a failed oracle, near miss, collision (the
    # matplotlib figure drew passed first and the rest in stored order, so an orange dot could
    # hide a collision's red one).
    rank = {PASSED_LABEL: 0, NEAR_MISS_LABEL: 2, COLLISION_LABEL: 3}
    # Only the panels' types are drawn (as in failure_map_figure: a target of no COLREG type is not).
    drawn = sorted((p for p in points if p.rel_course_deg is not None and (p.navigator, p.type) in panel_of),
                   key=lambda p: rank.get(p.label, 1))
    labels: dict[str, int] = {}
    cols: dict[str, list] = {"panel": [], "bearing": [], "course": [], "label": []}
    for p in drawn:
        cols["panel"].append(panel_of[(p.navigator, p.type)])
        cols["bearing"].append(round(p.rel_bearing_deg / MAP_PRECISION_DEG) * MAP_PRECISION_DEG)
        cols["course"].append(round(p.rel_course_deg / MAP_PRECISION_DEG) * MAP_PRECISION_DEG)
        cols["label"].append(labels.setdefault(p.label, len(labels)))
    searched: dict[str, list] = {"panel": [], "bearing": [], "course": []}
    for p in marked:
        if p.rel_course_deg is None or p.label == PASSED_LABEL or (p.navigator, p.type) not in panel_of:
            continue
        searched["panel"].append(panel_of[(p.navigator, p.type)])
        searched["bearing"].append(round(p.rel_bearing_deg / MAP_PRECISION_DEG) * MAP_PRECISION_DEG)
        searched["course"].append(round(p.rel_course_deg / MAP_PRECISION_DEG) * MAP_PRECISION_DEG)
    return {"version": 1, "precision_deg": MAP_PRECISION_DEG,
            "panels": [_transform(ax, width_pt, height_pt) for ax in axes],
            "panel_names": [[nav, typ] for nav in navigators for typ in types],
            "labels": list(labels), "colors": [severity_color(label) for label in labels],
            "dot_pt": round(math.sqrt(DOT_AREA_PT2), 3), "cross_pt": round(math.sqrt(CROSS_AREA_PT2), 3),
            "points": cols, "searched": searched}


def failure_map_section(stored) -> str:
    from harness.search.failure_map import failure_map_figure, stored_points

    runs = stored.runs
    note = ("<p class=\"muted\">Each target's initial relative bearing against its course relative to own "
            "course, one panel per navigator and encounter type (classified at the start): grey passed, "
            "orange failed an oracle, purple near miss, red collision; black crosses mark failures found by "
            "<code>mvff search</code> (campaigns named search-...). Every target is a dot, at its bearing and "
            f"course to {MAP_PRECISION_DEG} degree (drawn by the page's script).</p>")
    if not len(runs):
        return (f'<section id="failure-map"><h2>{escape("Failure map")}</h2>{note}<div class="figures">'
                "<p>No runs.</p></div></section>")
    points = stored_points(runs)
    # As harness.search.failure_map.stored_map_figure: a search's own failures are crossed.
    dots = [p for p in points if not p.searched] or points
    marked = [p for p in points if p.searched]
    fig = failure_map_figure(dots, "failure map", marked=marked, dots=False)
    body = figure_svg(fig, "failure-map", title="failure map")      # draws the figure: its layout is final
    data = map_payload(fig, dots, marked)
    return (f'<section id="failure-map"><h2>{escape("Failure map")}</h2>{note}<div class="figures">{body}</div>'
            f"{payload_element(MAP_PAYLOAD_ID, data)}</section>")
