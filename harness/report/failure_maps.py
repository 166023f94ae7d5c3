"""The report's failure-map section: pass, fail and severity over the encounter geometry of the
stored runs (harness.search.failure_map), searched runs' failures crossed. Its own module so the
report builder needs one call."""

from __future__ import annotations

from harness.report.html import escape
from harness.report.svg import figure_svg

__all__ = ["failure_map_section"]


def failure_map_section(stored) -> str:
    from harness.search.failure_map import stored_map_figure

    runs = stored.runs
    note = ("<p class=\"muted\">Each target's initial relative bearing against its course relative to own "
            "course, one panel per navigator and encounter type (classified at the start): grey passed, "
            "orange failed an oracle, purple near miss, red collision; black crosses mark failures found by "
            "<code>mvff search</code> (campaigns named search-...).</p>")
    body = figure_svg(stored_map_figure(runs, "failure map"), "failure-map", title="failure map") \
        if len(runs) else "<p>No runs.</p>"
    return f'<section id="failure-map"><h2>{escape("Failure map")}</h2>{note}<div class="figures">{body}</div></section>'
