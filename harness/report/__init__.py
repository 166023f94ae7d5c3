"""Self-contained HTML reports of stored runs (a night, a campaign, or `mvff run --out DIR`):
headline, regressions against the baseline, compliance matrix (drilling down to its runs), a
filterable runs table, distributions, worst cases drawn like the paper's figures, a card per
failed run, history with each oracle's trend, and provenance. Reads stored runs only (witness
tracks are re-simulated from their stored scenarios); opens offline: no URL, no request, figures
inline SVG, one inline script of its own (docs/report.md)."""

from harness.report.build import ReportConfig, build_report
from harness.report.svg import figure_svg

__all__ = ["ReportConfig", "build_report", "figure_svg"]
