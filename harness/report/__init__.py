"""Self-contained HTML reports of stored runs (a night, or `mvff run --out DIR`): headline,
regressions against the baseline, compliance matrix, distributions, worst cases drawn like the
paper's figures, history and provenance. Reads stored runs only; opens offline (no URL, no
script; figures are inline SVG)."""

from harness.report.build import ReportConfig, build_report
from harness.report.svg import figure_svg

__all__ = ["ReportConfig", "build_report", "figure_svg"]
