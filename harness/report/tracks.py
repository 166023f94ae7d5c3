"""Lean inline SVG of one run: its tracks (with a witness's track beside it) and its navigator's
diagnostics as time plots.

Why not matplotlib here: every failed run gets these (hundreds in a nightly), and a matplotlib
figure costs about 0.2 s of CPU and 50-100 kB; a few polylines written directly cost
milliseconds and a few kB (the lines simplified in display pixels, the grid one path). The worst cases keep the paper-style matplotlib figures
(harness.report.figures). Axes are the paper's: x = east, y = north (nm), equal scale.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from harness.report.html import escape
from harness.report.simplify import svg_points

__all__ = ["Track", "diagnostics_svg", "track_svg"]

OWN, WITNESS, FAIL = "#1f77b4", "#2ca02c", "#c0392b"
TARGETS = ("#d62728", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2")
# Lines are drawn from every stored step, simplified to within TOLERANCE_PX display pixels of
# the full-resolution line (harness.report.simplify) and written to DECIMALS decimals (0.05 px):
# a 40-min run at 0.1 min is 400 points a ship, of which a straight leg needs two.
TOLERANCE_PX = 0.5
DECIMALS = 1


@dataclass(frozen=True)
class Track:
    """One run's positions for drawing: own (T,) and targets (M, T), nm; t_min (T,)."""

    t_min: np.ndarray
    own_east_nm: np.ndarray
    own_north_nm: np.ndarray
    target_east_nm: np.ndarray
    target_north_nm: np.ndarray

    @classmethod
    def of(cls, traj: Any, k: int) -> "Track":
        """Run k of a Trajectory, cut at its end and to its real target slots."""
        end = float(traj.end_time_min()[k])
        keep = traj.t_min <= end + 1e-9
        present = np.asarray(traj.target_present[k], dtype=bool)
        return cls(traj.t_min[keep], traj.own_east_nm[k, keep], traj.own_north_nm[k, keep],
                   traj.target_east_nm[k][present][:, keep], traj.target_north_nm[k][present][:, keep])


def _points(xs: np.ndarray, ys: np.ndarray, sx, sy) -> str:
    """The line in display pixels, simplified to TOLERANCE_PX and written to DECIMALS."""
    return svg_points(sx(np.asarray(xs, float)), sy(np.asarray(ys, float)), TOLERANCE_PX, DECIMALS)


def _tick(span: float, most: int = 10) -> float:
    """The grid step: 1, 2 or 5 times a power of ten, at most `most` lines across `span`."""
    base = 10 ** np.floor(np.log10(span / most))
    return float(next(m * base for m in (1, 2, 5, 10) if span / (m * base) <= most))


def _grid(values: np.ndarray, at, line, label, anchor: str) -> str:
    """Grid lines (one path) and their labels (one group sharing the font attributes)."""
    d = "".join(line(at(v)) for v in values)
    texts = "".join(label(at(v), v) for v in values)
    return f'<path stroke="#eee" d="{d}"/><g font-size="8" text-anchor="{anchor}">{texts}</g>'


def track_svg(track: Track, *, witness: Track | None = None, failures: Sequence[dict[str, Any]] = (),
              circle_nm: float | None = None, title: str = "", size_px: int = 340) -> str:
    """The run's tracks (own blue, targets red/orange...), the witness's own track (green,
    dashed) when given, crosses where oracles failed and, when the navigator declares it, its
    collision-avoidance circle at the closest approach."""
    xs = [track.own_east_nm, *track.target_east_nm] + ([witness.own_east_nm] if witness else [])
    ys = [track.own_north_nm, *track.target_north_nm] + ([witness.own_north_nm] if witness else [])
    allx = np.concatenate([np.asarray(x, float) for x in xs])
    ally = np.concatenate([np.asarray(y, float) for y in ys])
    allx, ally = allx[np.isfinite(allx)], ally[np.isfinite(ally)]
    if not allx.size:
        return '<p class="muted">no positions stored</p>'
    lo_x, hi_x, lo_y, hi_y = allx.min(), allx.max(), ally.min(), ally.max()
    span = max(hi_x - lo_x, hi_y - lo_y, 0.5) * 1.08
    cx, cy = (lo_x + hi_x) / 2, (lo_y + hi_y) / 2
    pad, inner = 26, size_px - 34
    scale = inner / span
    sx = lambda x: pad + (x - cx + span / 2) * scale           # noqa: E731
    sy = lambda y: 8 + (cy + span / 2 - y) * scale              # noqa: E731
    parts = [f'<rect x="{pad}" y="8" width="{inner}" height="{inner}" fill="#fff" stroke="#ccd"/>']
    tick = _tick(span)
    xv = np.arange(np.ceil((cx - span / 2) / tick) * tick, cx + span / 2, tick)
    yv = np.arange(np.ceil((cy - span / 2) / tick) * tick, cy + span / 2, tick)
    parts.append(_grid(xv, sx, lambda x: f"M{x:.1f} 8V{8 + inner}",
                       lambda x, v: f'<text x="{x:.1f}" y="{size_px - 12}">{v + 0.0:g}</text>', "middle"))
    parts.append(_grid(yv, sy, lambda y: f"M{pad} {y:.1f}H{pad + inner}",
                       lambda y, v: f'<text x="{pad - 3}" y="{y + 3:.1f}">{v + 0.0:g}</text>', "end"))
    if circle_nm is not None and track.target_east_nm.size:
        rng = np.hypot(track.target_east_nm - track.own_east_nm, track.target_north_nm - track.own_north_nm)
        k = int(np.unravel_index(np.nanargmin(rng), rng.shape)[1])
        parts.append(f'<circle class="overlay" cx="{sx(track.own_east_nm[k]):.1f}" cy="{sy(track.own_north_nm[k]):.1f}" '
                     f'r="{circle_nm * scale:.1f}" fill="none" stroke="#777" stroke-dasharray="3 2">'
                     f'<title>collision-avoidance circle, {circle_nm:g} nm (declared by the navigator)</title></circle>')
    for m in range(track.target_east_nm.shape[0]):
        color = TARGETS[m % len(TARGETS)]
        parts.append(f'<polyline fill="none" stroke="{color}" stroke-width="1.3" '
                     f'points="{_points(track.target_east_nm[m], track.target_north_nm[m], sx, sy)}"/>')
    if witness is not None:
        parts.append(f'<polyline class="witness-track" fill="none" stroke="{WITNESS}" stroke-width="1.5" '
                     f'stroke-dasharray="5 3" points="{_points(witness.own_east_nm, witness.own_north_nm, sx, sy)}">'
                     "<title>witness: own ship under the witness manoeuvre</title></polyline>")
    parts.append(f'<polyline class="own-track" fill="none" stroke="{OWN}" stroke-width="1.6" '
                 f'points="{_points(track.own_east_nm, track.own_north_nm, sx, sy)}"/>')
    x0, y0 = sx(track.own_east_nm[0]), sy(track.own_north_nm[0])
    parts.append(f'<rect x="{x0 - 3:.1f}" y="{y0 - 3:.1f}" width="6" height="6" fill="{OWN}"/>')
    for r in failures:
        t = r.get("t_min")
        if t is None or not np.isfinite(t):
            continue
        k = int(np.clip(np.searchsorted(track.t_min, float(t) - 1e-9), 0, track.t_min.size - 1))
        x, y = sx(track.own_east_nm[k]), sy(track.own_north_nm[k])
        parts.append(f'<path d="M{x - 4:.1f},{y - 4:.1f}L{x + 4:.1f},{y + 4:.1f}M{x - 4:.1f},{y + 4:.1f}L{x + 4:.1f},{y - 4:.1f}" '
                     f'stroke="{FAIL}" stroke-width="2"><title>{escape(str(r.get("name")))} failed here '
                     f'(t = {float(t):.1f} min)</title></path>')
    legend = [(OWN, "own ship", ""), ("#d62728", "targets", "")]
    if witness is not None:
        legend.append((WITNESS, "witness", ' stroke-dasharray="5 3"'))
    for i, (color, text, dash) in enumerate(legend):
        y = 16 + 11 * i
        parts.append(f'<line x1="{pad + 6}" y1="{y}" x2="{pad + 20}" y2="{y}" stroke="{color}" stroke-width="1.6"{dash}/>'
                     f'<text x="{pad + 23}" y="{y + 3}" font-size="8">{text}</text>')
    parts.append(f'<text x="{pad + inner / 2:.0f}" y="{size_px - 2}" font-size="8" text-anchor="middle">'
                 "X = east (nm), Y = north</text>")
    return (f'<svg class="track" role="img" width="{size_px}" height="{size_px}" viewBox="0 0 {size_px} {size_px}">'
            f"<title>{escape(title)}</title>{''.join(parts)}</svg>")


def diagnostics_svg(t_min: np.ndarray, series: Mapping[str, np.ndarray], *, title: str = "",
                    width_px: int = 340, row_px: int = 70) -> str:
    """One small time plot per series, in the given order (all-NaN series left out)."""
    names = [n for n in series if np.isfinite(np.asarray(series[n], float)).any()]
    if not names or t_min.size < 2:
        return '<p class="muted">no diagnostics stored for this run</p>'
    t0, t1 = float(np.nanmin(t_min)), float(np.nanmax(t_min))
    left, right = 46, width_px - 6
    sx = lambda t: left + (t - t0) / max(t1 - t0, 1e-9) * (right - left)   # noqa: E731
    parts = []
    for i, name in enumerate(names):
        y = np.asarray(series[name], float)
        ok = np.isfinite(y)
        lo, hi = float(y[ok].min()), float(y[ok].max())
        if hi - lo < 1e-12:
            lo, hi = lo - 0.5, hi + 0.5
        top = 6 + i * row_px
        h = row_px - 22
        sy = lambda v: top + (hi - v) / (hi - lo) * h                       # noqa: E731
        pts = svg_points(sx(np.asarray(t_min, float)), sy(y), TOLERANCE_PX, DECIMALS)
        parts.append(f'<rect x="{left}" y="{top}" width="{right - left}" height="{h}" fill="#fff" stroke="#ccd"/>'
                     f'<polyline fill="none" stroke="{OWN}" stroke-width="1.2" points="{pts}"/>'
                     f'<text x="{left - 3}" y="{top + 8}" font-size="8" text-anchor="end">{hi:.3g}</text>'
                     f'<text x="{left - 3}" y="{top + h}" font-size="8" text-anchor="end">{lo:.3g}</text>'
                     f'<text x="{left + 4}" y="{top + h + 11}" font-size="9">{escape(name)}</text>')
    height = 6 + len(names) * row_px + 12
    parts.append(f'<text x="{right}" y="{height - 4}" font-size="8" text-anchor="end">t (min) {t0:.0f} .. {t1:.0f}</text>')
    return (f'<svg class="diagnostics" role="img" width="{width_px}" height="{height}" '
            f'viewBox="0 0 {width_px} {height}"><title>{escape(title)}</title>{"".join(parts)}</svg>')
