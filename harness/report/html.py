"""Small HTML building blocks: every value is escaped here, so no caller writes raw markup
from data. The only script is the report's own inline one (harness.report.explore): nothing to
load, no request."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
import html
import re
from typing import Any

__all__ = ["PAGE_CSS", "Raw", "anchor_id", "cell", "fmt", "page", "table"]


class Raw(str):
    """Markup built by this module (or an inline SVG): inserted as is."""


# C0 controls other than tab, newline and carriage return, DEL, and lone surrogates: not
# allowed in HTML text (a NUL in an id would reach the page raw).
_NOT_HTML_TEXT = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\x7f\ud800-\udfff]")


def escape(text: str) -> str:
    """HTML-escape `text` (quotes too, for attributes) and replace characters HTML cannot carry
    with U+FFFD. Every string that reaches the page goes through here."""
    return html.escape(_NOT_HTML_TEXT.sub("\ufffd", str(text)), quote=True)


def fmt(value: Any, digits: int = 3, units: str = "") -> str:
    if value is None:
        return "\u2013"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        if not math.isfinite(value):
            return "\u2013"
        text = f"{value:.{digits}g}" if abs(value) < 10 ** digits else f"{value:.0f}"
        return f"{text} {units}".strip()
    return f"{value} {units}".strip()


def cell(value: Any) -> str:
    return value if isinstance(value, Raw) else escape(fmt(value) if not isinstance(value, str) else value)


def table(headers: Sequence[str], rows: Iterable[Sequence[Any]], *, css: str = "",
          row_classes: Sequence[str] | None = None) -> Raw:
    head = "".join(f"<th>{escape(h)}</th>" for h in headers)
    body = []
    for k, row in enumerate(rows):
        cls = f' class="{escape(row_classes[k])}"' if row_classes and row_classes[k] else ""
        body.append(f"<tr{cls}>" + "".join(f"<td>{cell(v)}</td>" for v in row) + "</tr>")
    klass = f' class="{escape(css)}"' if css else ""
    return Raw(f"<table{klass}><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>")


def anchor_id(*parts: str) -> str:
    """An id usable in a fragment link (letters, digits, '-', '_', '.')."""
    text = "-".join(parts)
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in text)


PAGE_CSS = """
body{font-family:system-ui,-apple-system,"Segoe UI",Roboto,"DejaVu Sans",sans-serif;margin:0;color:#222;background:#fafafa}
header{background:#1f3b57;color:#fff;padding:14px 24px}
header h1{margin:0;font-size:20px} header p{margin:4px 0 0;font-size:13px;opacity:.85}
nav{background:#eef2f6;padding:6px 24px;font-size:13px;border-bottom:1px solid #d5dde5}
nav a{margin-right:14px;color:#1f3b57}
main{padding:8px 24px 40px;max-width:1400px}
section{margin-top:22px} h2{font-size:17px;border-bottom:1px solid #ccd;padding-bottom:3px}
h3{font-size:14px;margin:14px 0 6px}
.cards{display:flex;flex-wrap:wrap;gap:10px}
.card{background:#fff;border:1px solid #d5dde5;border-radius:6px;padding:10px 14px;min-width:150px}
.card .v{font-size:22px;font-weight:600} .card .k{font-size:12px;color:#555}
.verdict{padding:8px 14px;border-radius:6px;font-weight:600;margin:10px 0}
.verdict.ok{background:#e3f4e1;color:#1e6b1e} .verdict.bad{background:#fbe0dc;color:#8f1d12}
.verdict.info{background:#eef2f6;color:#1f3b57}
table{border-collapse:collapse;font-size:12px;background:#fff;margin:6px 0}
th,td{border:1px solid #d5dde5;padding:3px 7px;text-align:left;vertical-align:top}
th{background:#eef2f6} tr.bad td{background:#fdf0ee} tr.good td{background:#f0f8ef}
td.rate{text-align:right}
table.failed td:nth-child(4){min-width:420px}
code,pre{font-family:"DejaVu Sans Mono",Menlo,Consolas,monospace;font-size:12px}
pre{background:#f1f3f5;padding:6px 8px;border-radius:4px;overflow-x:auto;margin:4px 0}
.figures{display:flex;flex-wrap:wrap;gap:12px;align-items:flex-start}
.figure{background:#fff;border:1px solid #d5dde5;max-width:100%;height:auto}
.case{background:#fff;border:1px solid #d5dde5;border-radius:6px;padding:10px;margin:10px 0;
 display:flex;flex-wrap:wrap;gap:14px}
.case .info{flex:1;min-width:360px;font-size:12px}
.muted{color:#666;font-size:12px}
.filters{display:flex;flex-wrap:wrap;gap:10px;align-items:center;font-size:12px;margin:6px 0}
table.runs th[data-key]{cursor:pointer} table.runs th[data-dir=asc]:after{content:" \\25b2"}
table.runs th[data-dir=desc]:after{content:" \\25bc"}
details.run-card{background:#fff;border:1px solid #d5dde5;border-radius:6px;margin:6px 0;padding:4px 8px}
details.run-card summary{cursor:pointer;font-size:13px} details.run-card .case{border:none;margin:4px 0}
.case .plots{display:flex;flex-direction:column;gap:6px} svg.track,svg.diagnostics{background:#fafafa}
td pre,.case pre{white-space:pre;overflow-x:auto;max-width:900px}
.m0{background:#fbe0dc}.m1{background:#fdeede}.m2{background:#fbf6dc}.m3{background:#e3f4e1}
"""


def page(title: str, subtitle: str, nav: Sequence[tuple[str, str]], body: Sequence[str], *,
         script: str = "") -> str:
    """The whole document; `script`: inline JavaScript of this package (never data), run at the end."""
    if "</script" in script.lower():
        raise ValueError("an inline script must not contain '</script'")
    links = "".join(f'<a href="#{escape(a)}">{escape(t)}</a>' for a, t in nav)
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">"
            f"<title>{escape(title)}</title><style>{PAGE_CSS}</style></head><body>"
            f"<header><h1>{escape(title)}</h1><p>{escape(subtitle)}</p></header>"
            f"<nav>{links}</nav><main>{''.join(body)}</main>"
            + (f"<script>{script}</script>" if script else "") + "</body></html>\n")
