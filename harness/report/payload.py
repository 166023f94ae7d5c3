"""Data embedded in the report page: the runs table's columns and the failure map's points, as
compact JSON, gzip-compressed and base64-encoded in a hidden element's `data-payload`
attribute, decompressed in the browser with the standard DecompressionStream API.

Why this form (docs/report.md measures the alternatives on a 10,000-run night,
`python -m benchmarks.report_size`): one row of markup per run with its filter keys as
attributes was ~780 bytes a run; the same columns as JSON arrays with shared dictionaries are
~60, and gzip takes them to ~15. Base64 keeps the payload inert markup (its alphabet has no
`<`, `&` or quote, so no data can reach the page as markup, whatever the scenario ids hold) at
4/3 of the compressed bytes, and the page still makes no request: the page's own inline
script (harness.report.explore) decodes it.

The failed runs' card bodies are a payload too (id CARDS_PAYLOAD_ID: card id -> its markup,
escaped as every other part of the page, harness.report.html): the script puts each back into
its <details> when the page loads. `decode_payload` is the same decoding in Python, and
`expanded_html` the page with the card bodies put back, as the browser's DOM holds it (tests
and benchmarks read pages with them).
"""

from __future__ import annotations

import base64
import gzip
import json
import re
from typing import Any

from harness.report.html import escape

__all__ = ["CARDS_PAYLOAD_ID", "ENCODING", "decode_payload", "encode_payload", "expanded_html", "page_payloads",
           "payload_element"]

ENCODING = "gzip+base64"
CARDS_PAYLOAD_ID = "cards-data"
# gzip's level 9 on these payloads is a few per cent smaller than 6 for a few ms more; mtime=0
# keeps the page byte-stable for the same runs.
_LEVEL = 9


def encode_payload(data: Any) -> str:
    """data as compact JSON (no NaN: absent values are null), gzip'd, base64 text."""
    text = json.dumps(data, separators=(",", ":"), ensure_ascii=False, allow_nan=False)
    return base64.b64encode(gzip.compress(text.encode("utf-8"), compresslevel=_LEVEL, mtime=0)).decode("ascii")


def decode_payload(text: str) -> Any:
    return json.loads(gzip.decompress(base64.b64decode(text, validate=True)).decode("utf-8"))


def payload_element(element_id: str, data: Any) -> str:
    """A hidden element holding `data` (the page's script reads it by id)."""
    return (f'<div hidden class="payload" id="{escape(element_id)}" data-encoding="{ENCODING}" '
            f'data-payload="{encode_payload(data)}"></div>')


_ELEMENT = re.compile(r'<div hidden class="payload" id="([^"]+)" data-encoding="' + re.escape(ENCODING)
                      + r'" data-payload="([A-Za-z0-9+/=]*)"></div>')


def page_payloads(html: str) -> dict[str, Any]:
    """Every payload of a report page, decoded: element id -> data."""
    return {m.group(1): decode_payload(m.group(2)) for m in _ELEMENT.finditer(html)}


_CARD = re.compile(r'(<details class="run-card" id="([^"]+)"><summary>.*?</summary>)(</details>)', re.S)


def expanded_html(html: str) -> str:
    """The page with every card's body (the cards payload) back inside its <details>."""
    bodies = page_payloads(html).get(CARDS_PAYLOAD_ID, {}).get("bodies", {})
    return _CARD.sub(lambda m: m.group(1) + bodies.get(m.group(2), "") + m.group(3), html)
