"""The report's figures: distributions, worst-case trajectories, the history trend.

Trajectory figures follow the paper's (x = east, y = north, nm, equal aspect) through
`harness.plots.plot_run`, fed with trajectories restored from the stored steps. Every function
builds its own `Figure` (no pyplot state) and returns inline SVG.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from harness.plots import plain_text, plot_run, setup_chart_axes, unique_legend
from harness.report.svg import figure_svg
from mvff.sim.trajectory import Trajectory

__all__ = ["histogram_svg", "history_svg", "trajectory_svg"]

FAIL_COLOR = "#c0392b"


def histogram_svg(values: Sequence[float], prefix: str, *, xlabel: str, title: str,
                  lines: Sequence[tuple[float, str]] = (), bins: int = 30) -> str:
    """Histogram of the finite values, with labelled vertical threshold lines."""
    data = np.asarray([v for v in values if v is not None], dtype=float)
    data = data[np.isfinite(data)]
    fig = Figure(figsize=(4.6, 2.9), layout="constrained")
    ax = fig.add_subplot()
    # A range too wide for the bins' float arithmetic (1e308 apart) cannot be binned: say so.
    binnable = data.size and np.isfinite(float(data.max()) - float(data.min()))
    if data.size and binnable:
        lo, hi = float(data.min()), float(data.max())
        # Values a few ulps apart (two ships of one encounter measure the same CPA) leave no
        # room for finite bins: bin them as equal values, over a range of +-0.5 as numpy does.
        equal = hi - lo <= 1e-9 * max(1.0, abs(lo), abs(hi))
        span = (lo - 0.5, hi + 0.5) if equal else None
        ax.hist(data, bins=bins, range=span, color="#4c78a8", edgecolor="white", linewidth=0.5)
    elif data.size:
        ax.text(0.5, 0.5, f"values span {data.min():.3g} to {data.max():.3g}: too wide to bin",
                ha="center", va="center", transform=ax.transAxes, fontsize=8)
    else:
        ax.text(0.5, 0.5, "no values", ha="center", va="center", transform=ax.transAxes)
    for k, (x, label) in enumerate(lines):
        ax.axvline(x, color=FAIL_COLOR, linestyle="--", linewidth=1.0)
        # Staggered downwards: thresholds close together (0.1 and 0.5 nm) keep readable labels.
        ax.annotate(label, (x, 1.0), xycoords=("data", "axes fraction"), xytext=(3, -10 - 10 * k),
                    textcoords="offset points", fontsize=7, color=FAIL_COLOR)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("count")
    ax.set_title(f"{plain_text(title)} (n = {data.size})", fontsize=9)
    ax.grid(True, linewidth=0.4, alpha=0.5)
    return figure_svg(fig, prefix, title=title)


def trajectory_svg(traj: Trajectory, index: int, prefix: str, *, title: str,
                   failures: Sequence[dict[str, Any]] = (), ca_circle: bool = False) -> str:
    """One run as in the paper's figures, with a cross where each failing oracle was decided.

    ca_circle: draw the collision-avoidance circle, for a navigator that declares it
    (Navigator.overlays): never by default, since most navigators have no such circle."""
    fig = Figure(figsize=(5.2, 4.6), layout="constrained")
    ax = fig.add_subplot()
    setup_chart_axes(ax)
    plot_run(ax, traj, index, show_ca_circle=ca_circle, time_tick_min=5.0, time_label_min=10.0)
    t = traj.t_min
    for r in failures:
        t_min = r.get("t_min")
        if t_min is None or not np.isfinite(t_min):
            continue
        k = int(np.clip(np.searchsorted(t, float(t_min) - 1e-9), 0, t.size - 1))
        e, n = traj.own_east_nm[index, k], traj.own_north_nm[index, k]
        ax.plot([e], [n], marker="x", markersize=9, markeredgewidth=2, color=FAIL_COLOR,
                linestyle="none", label="oracle failed here", zorder=8)
        ax.annotate(str(r.get("name")), (e, n), xytext=(5, -10), textcoords="offset points",
                    fontsize=7, color=FAIL_COLOR, zorder=8)
    unique_legend(ax, fontsize=6, loc="best")
    ax.set_title(plain_text(title), fontsize=8)
    return figure_svg(fig, prefix, title=title)


def history_svg(nights: Sequence[str], pass_rate: Sequence[float | None], collisions: Sequence[int],
                worst_margin: Sequence[float | None], prefix: str) -> str:
    """Pass rate, collisions and worst margin per night, oldest left."""
    x = np.arange(len(nights))
    as_float = lambda seq: np.array([np.nan if v is None else float(v) for v in seq])  # noqa: E731
    fig = Figure(figsize=(7.5, 3.0), layout="constrained")
    axes = fig.subplots(1, 3)
    series = ((as_float(pass_rate) * 100.0, "pass rate (%)"), (as_float(collisions), "collisions"),
              (as_float(worst_margin), "worst margin"))
    for ax, (y, label) in zip(axes, series):
        ax.plot(x, y, marker="o", color="#4c78a8")
        ax.set_title(label, fontsize=9)
        ax.set_xticks(x, [n[:8] + "\n" + n[9:15] if len(n) >= 15 else n for n in nights], fontsize=6)
        ax.grid(True, linewidth=0.4, alpha=0.5)
    axes[2].axhline(0.0, color=FAIL_COLOR, linestyle="--", linewidth=1.0)
    return figure_svg(fig, prefix, title="history")
