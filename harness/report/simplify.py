"""Polylines as few points as a figure can show: Ramer-Douglas-Peucker simplification in display
pixels, and point lists written to a stated number of decimals (harness.report.tracks).

A track or time series drawn 340 px wide cannot show detail finer than a pixel, but a run
stores a point per simulation step (hundreds per ship, mostly on straight legs). Keeping only
the points that move the drawn line by more than `tol_px` keeps the picture within that
tolerance of the full-resolution line everywhere, and ends and corners are always kept.
"""

from __future__ import annotations

import numpy as np

__all__ = ["simplified_indices", "svg_points"]


def simplified_indices(px: np.ndarray, py: np.ndarray, tol_px: float) -> np.ndarray:
    """Indices of the points kept (ascending, first and last always): every dropped point lies
    within tol_px of the segment between the kept points around it."""
    n = px.size
    if n <= 2 or tol_px <= 0:
        return np.arange(n)
    keep = np.zeros(n, dtype=bool)
    keep[0] = keep[-1] = True
    stack = [(0, n - 1)]
    while stack:
        a, b = stack.pop()
        if b - a < 2:
            continue
        x0, y0, x1, y1 = px[a], py[a], px[b], py[b]
        xs, ys = px[a + 1:b], py[a + 1:b]
        dx, dy = x1 - x0, y1 - y0
        length = float(np.hypot(dx, dy))
        if length == 0.0:
            dist = np.hypot(xs - x0, ys - y0)
        else:
            # Distance to the segment (not the infinite line): a track that turns back on itself
            # keeps its turning point.
            t = np.clip(((xs - x0) * dx + (ys - y0) * dy) / (length * length), 0.0, 1.0)
            dist = np.hypot(xs - (x0 + t * dx), ys - (y0 + t * dy))
        k = int(np.argmax(dist))
        if dist[k] > tol_px:
            m = a + 1 + k
            keep[m] = True
            stack += [(a, m), (m, b)]
    return np.flatnonzero(keep)


def _number(value: float, decimals: int) -> str:
    text = f"{value:.{decimals}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text == "-0" else text


def svg_points(px: np.ndarray, py: np.ndarray, tol_px: float, decimals: int) -> str:
    """An SVG `points` list of the finite points, simplified to tol_px and written to `decimals`
    (trailing zeros dropped)."""
    px, py = np.asarray(px, float), np.asarray(py, float)
    ok = np.isfinite(px) & np.isfinite(py)
    px, py = px[ok], py[ok]
    idx = simplified_indices(px, py, tol_px)
    return " ".join(f"{_number(x, decimals)},{_number(y, decimals)}" for x, y in zip(px[idx], py[idx]))
