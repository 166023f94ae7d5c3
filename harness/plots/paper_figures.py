"""Figures in the style of the paper's Figs. 20, 21 and 23-30, as matplotlib Figure objects.

Built on `matplotlib.figure.Figure` (no pyplot, so no global figure registry); the caller saves
them. Captions are passed in: the paper's wording lives with the experiment (harness.paper).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib import colormaps
from matplotlib.figure import Figure

from harness.plots.chart import (
    AXIS_NOTE,
    DEFAULT_STYLE,
    ChartStyle,
    circle_event,
    encounter_limits,
    expand_to_aspect,
    plot_run,
    run_range_nm,
    setup_chart_axes,
    unique_handles,
    unique_legend,
)
from mvff.sim.trajectory import Trajectory

# How long after the closest approach a figure of one encounter keeps drawing: the paper's
# Figs. 23-30 show about 20-25 min of own ship's run after the CPA (e.g. Fig. 30 ends at
# X = 55 nm, 25 min after the CPA at X ~ 48 nm at 0.275 nm/min).
AFTER_CPA_MIN = 25.0
# Sim B panels show the escape and the return to the track past the obstacle (Fig. 21a spans
# X = 5..45 nm): 60 min after the closest approach at 15 kn is 15 nm further on, and at least
# the first 120 min (the escape takes about 60 min, then 15 nm along the track).
STATIC_AFTER_CPA_MIN = 60.0
STATIC_MIN_SHOWN_MIN = 120.0
# Width / height of every Sim B panel (the paper's Fig. 21 panels are about 4:3).
PANEL_SHAPE = 4.0 / 3.0
# Time markers: every 5 min, with the time written every 10 min (readable at the paper's scale).
TICK_MIN = 5.0
LABEL_MIN = 10.0


def _closest_approach_min(trajectory: Trajectory, index: int) -> float:
    """Time of the smallest range to any target over the run's active steps (the run's end
    without targets)."""
    ranges = [run_range_nm(trajectory, index, int(j)) for j in np.flatnonzero(trajectory.target_present[index])]
    if not ranges:
        return float(trajectory.end_time_min()[index])
    return float(trajectory.t_min[int(np.argmin(np.min(ranges, axis=0)))])


RunRef = tuple[Trajectory, int]  # one run: its batch's trajectory and its index in the batch


def figure_simulation_a(runs: Sequence[RunRef], *, caption: str,
                        style: ChartStyle = DEFAULT_STYLE) -> Figure:
    """All runs in one axes, coloured by mode number S, with the regions of the first run."""
    fig = Figure(figsize=(9.0, 7.5), layout="constrained")
    ax = fig.add_subplot()
    setup_chart_axes(ax)

    def nav(run: RunRef):
        return run[0].scenarios[run[1]].own_ship.navigator

    s_max = max((nav(r).mode_max for r in runs), default=1.0)
    cmap = colormaps["viridis"]
    for k, (trajectory, i) in enumerate(sorted(runs, key=lambda r: nav(r).mode_number)):
        s = nav((trajectory, i)).mode_number
        plot_run(ax, trajectory, i, label=f"S = {s:g}", color=cmap(0.9 * s / s_max),
                 show_targets=False, show_regions=k == 0, show_track=k == 0,
                 show_waypoints=k == 0, show_start=k == 0, start_color=style.track_color,
                 style=style)
    ax.autoscale_view()
    unique_legend(ax, loc="upper left", fontsize=8, ncols=2)
    ax.set_title(f"{caption}  {AXIS_NOTE}")
    return fig


def figure_simulation_b(panels: Sequence[tuple[Trajectory, int, str]], *, caption: str,
                        style: ChartStyle = DEFAULT_STYLE) -> Figure:
    """A 2x2 grid of (trajectory, run index, panel title); unused cells stay empty."""
    fig = Figure(figsize=(12.0, 10.5), layout="constrained")
    # Room between the rows for the lower panels' titles (equal-aspect boxes are shrunk after
    # the layout engine has placed the decorations).
    fig.get_layout_engine().set(h_pad=0.12)
    axes = fig.subplots(2, 2).ravel()
    for ax, (trajectory, i, title) in zip(axes, panels):
        setup_chart_axes(ax, adjustable="box")
        plot_run(ax, trajectory, i, show_regions=True, show_ca_circle=True, style=style)
        t_end = max(_closest_approach_min(trajectory, i) + STATIC_AFTER_CPA_MIN, STATIC_MIN_SHOWN_MIN)
        xlim, ylim = expand_to_aspect(*encounter_limits(trajectory, i, t_end_min=t_end, pad_nm=1.0,
                                                        include_circle=True), PANEL_SHAPE)
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
        ax.set_title(title)
    for ax in axes[len(panels):]:
        ax.set_axis_off()
    handles, labels = unique_handles(axes[:len(panels)])
    fig.legend(handles, labels, loc="outside lower center", ncols=4, fontsize=8)
    # The note goes with the caption: an outside legend and supxlabel would share the bottom.
    fig.suptitle(f"{caption}  {AXIS_NOTE}")
    return fig


def figure_moving_obstacle(trajectory: Trajectory, index: int, *, caption: str,
                           style: ChartStyle = DEFAULT_STYLE) -> Figure:
    """One encounter: own and obstacle tracks with simultaneous time markers, start points, where
    the obstacle entered the collision-avoidance circle and the closest approach; limits around
    the encounter."""
    t_end = _closest_approach_min(trajectory, index) + AFTER_CPA_MIN
    xlim, ylim = encounter_limits(trajectory, index, t_end_min=t_end, pad_nm=0.6, min_span_nm=3.0)
    width, height = xlim[1] - xlim[0], ylim[1] - ylim[0]
    # Size the figure to the data's aspect (equal scale): about 8 in of axes width, plus room
    # for the title, the x label and the legend below.
    fig = Figure(figsize=(9.0, float(np.clip(8.0 * height / width + 2.2, 3.6, 10.0))),
                 layout="constrained")
    ax = fig.add_subplot()
    setup_chart_axes(ax, adjustable="box")
    plot_run(ax, trajectory, index, t_end_min=t_end, time_tick_min=TICK_MIN,
             time_label_min=LABEL_MIN, show_cpa=True, style=style)
    for j in np.flatnonzero(trajectory.target_present[index]):
        ev = circle_event(trajectory, index, int(j))
        if ev.entered:
            # Where avoidance can start: own position when the obstacle came inside the circle.
            ax.plot(trajectory.own_east_nm[index, ev.step], trajectory.own_north_nm[index, ev.step],
                    linestyle="none", marker="D", markersize=5, markerfacecolor="none",
                    markeredgecolor="black", zorder=7,
                    label=f"obstacle inside the {ev.radius_nm:g} nm circle from t = {trajectory.t_min[ev.step]:g} min")
    ax.plot([], [], linestyle="none", marker="o", markersize=style.tick_marker_size, color="0.3",
            label=f"every {TICK_MIN:g} min, time in min (same times on both tracks)")
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    handles, labels = unique_handles([ax])
    fig.legend(handles, labels, loc="outside lower center", ncols=2, fontsize=7.5)
    ax.set_title(f"{caption}  {AXIS_NOTE}")
    return fig
