"""matplotlib figures as inline SVG for a self-contained HTML page.

Why inline SVG rather than plotly: a figure costs tens of kilobytes instead of plotly's 4.7 MB of
embedded JavaScript (REFERENCE section 6), needs no script at all (nothing to fail in a
browser console), and stays crisp when zoomed or printed. Text is SVG text in DejaVu Sans
(matplotlib's font), falling back to the browser's sans-serif where it is not installed
(svg.fonttype "none"): glyphs embedded as paths ("path") drew the same everywhere but were
half of every figure's bytes, 0.55 MB of a 10,000-run night's page (docs/report.md).

An SVG written as a file carries an XML declaration, a DOCTYPE and namespace declarations, all
with http:// URLs; inside HTML the parser supplies the SVG namespace itself, so they are
removed and the page holds no URL at all. Element ids are prefixed per figure because every
inline SVG shares the page's id space.
"""

from __future__ import annotations

import io
import re

from matplotlib import rc_context

from harness.report.html import escape
from matplotlib.figure import Figure

__all__ = ["figure_svg"]

_ID = re.compile(r'\bid="([^"]+)"')
_REFS = (
    (re.compile(r'href="#([^"]+)"'), 'href="#{p}{id}"'),
    (re.compile(r"url\(#([^)]+)\)"), "url(#{p}{id})"),
)
# Same-content figures get the same ids from matplotlib's hash salt: a fixed salt keeps the
# report byte-stable for the same data.
_RC = {"svg.fonttype": "none", "font.sans-serif": ["DejaVu Sans"], "svg.hashsalt": "mvff-report"}


# matplotlib writes coordinates to 6 decimals of a point, indents every element and names
# every group: a figure of the report was ~65 kB, half of it that. SVG_DECIMALS decimals of a
# point (0.01 pt) is far below a display pixel; ids nothing refers to are dropped.
SVG_DECIMALS = 2
_NUMBER = re.compile(r"-?\d+\.\d+")
_NUMERIC_ATTR = re.compile(r'\b(d|x|y|x1|y1|x2|y2|width|height|transform|points|r|cx|cy)="([^"]*)"')
_PATH_SPACE = re.compile(r"\s*([MLQCZmlqcz])\s*")
_UNUSED_ID = re.compile(r'\s+id="([^"]+)"')


def _round(match: re.Match) -> str:
    text = f"{float(match.group(0)):.{SVG_DECIMALS}f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def _lean_attr(match: re.Match) -> str:
    name, value = match.group(1), match.group(2)
    if name == "transform":
        # Positions and angles only: a glyph's scale(0.015625) is not a coordinate.
        value = re.sub(r"(translate|rotate)\(([^)]*)\)", lambda m: f"{m.group(1)}({_NUMBER.sub(_round, m.group(2))})",
                       value)
    else:
        value = _NUMBER.sub(_round, value)
    if name == "d":
        value = _PATH_SPACE.sub(lambda m: m.group(1), value).strip()
        value = re.sub(r"\s+", " ", value)
    return f'{name}="{value}"'


_TEXT = re.compile(r"(<text\b[^>]*>)([^<]*)(</text>)")


def _quoted(match: re.Match) -> str:
    """A text's content with its quotes escaped too: matplotlib escapes only <, > and &, and a
    label is data (a target id, a title), which the page escapes wholly (harness.report.html)."""
    return match.group(1) + match.group(2).replace('"', "&quot;").replace("'", "&#x27;") + match.group(3)


def _lean(text: str) -> str:
    """The same drawing in fewer bytes: numbers to SVG_DECIMALS, no indentation, no unused ids."""
    text = _TEXT.sub(_quoted, text)
    text = re.sub(r">\s+<", "><", text)
    text = _NUMERIC_ATTR.sub(_lean_attr, text)
    used = set(re.findall(r'href="#([^"]+)"', text)) | set(re.findall(r"url\(#([^)]+)\)", text))
    return _UNUSED_ID.sub(lambda m: m.group(0) if m.group(1) in used else "", text)


def figure_svg(fig: Figure, prefix: str, *, title: str | None = None) -> str:
    """The figure as an <svg> element for inline use, ids prefixed with `prefix`."""
    if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_-]*", prefix):
        raise ValueError(f"SVG id prefix must be an XML name, got {prefix!r}")
    buf = io.StringIO()
    with rc_context(_RC):
        fig.savefig(buf, format="svg", metadata={"Date": None, "Creator": None, "Format": None, "Type": None})
    text = buf.getvalue()
    text = text[text.index("<svg"):]
    text = re.sub(r'\s+xmlns(:\w+)?="[^"]*"', "", text, count=0)
    text = text.replace("xlink:href=", "href=")
    text = re.sub(r"<metadata>.*?</metadata>", "", text, flags=re.S)
    # matplotlib puts each text's string in a comment beside its glyph paths: user strings
    # (ids, titles) have no business in the markup, even inside comments.
    text = re.sub(r"<!--.*?-->", "", text, flags=re.S)
    text = _lean(text)
    text = _ID.sub(lambda m: f'id="{prefix}-{m.group(1)}"', text)
    for pattern, template in _REFS:
        text = pattern.sub(lambda m: template.format(p=f"{prefix}-", id=m.group(1)), text)
    attrs = f' class="figure" role="img" data-figure="{prefix}"'
    text = text.replace("<svg", "<svg" + attrs, 1)
    if title:
        text = text.replace(">", f"><title>{escape(title)}</title>", 1)
    return text.strip()
