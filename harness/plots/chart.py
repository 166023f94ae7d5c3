"""Draw runs of a Trajectory on a matplotlib Axes as a chart: east to the right, north up.

The paper's figures plot (X, Y) = (east_nm, north_nm); our internal frame is (north, east), so
every plotting call here passes (east, north). Nothing in this module writes files or touches
pyplot's global state: callers pass an Axes (from `matplotlib.figure.Figure`) and save it.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib.axes import Axes
from matplotlib.patches import Circle, Polygon

from harness.trajectory_geometry import ca_circle_entry
from mvff.scenario import Scenario
from mvff.sim.trajectory import Trajectory

AXIS_NOTE = "(X = east, Y = north)"


@dataclass(frozen=True)
class ChartStyle:
    """Colours and sizes of a chart. Defaults are matplotlib's tab10 (own ship blue, targets
    red/orange/...) and pale region fills that stay readable under black tracks."""

    own_color: str = "C0"
    target_colors: tuple[str, ...] = ("C3", "C1", "C4", "C5", "C6")
    track_color: str = "black"
    safe_fill: str = "#e3f2e1"     # pale green: safe region
    danger_fill: str = "#fbe0dc"   # pale red: danger region
    circle_color: str = "0.35"     # collision-avoidance circle
    line_width: float = 1.4
    tick_marker_size: float = 3.0
    label_font_size: float = 7.0


DEFAULT_STYLE = ChartStyle()


_CONTROL = re.compile("[\x00-\x08\x0b-\x1f\x7f\ud800-\udfff]")


def plain_text(text: str) -> str:
    """A user string (an id, a title) as matplotlib text that shows as written: `$` escaped so
    no mathtext is parsed (`$\\frac{$` crashed the report, `$x$` rendered as math), control
    characters replaced by U+FFFD."""
    return _CONTROL.sub("\ufffd", str(text)).replace("$", r"\$")


def setup_chart_axes(ax: Axes, adjustable: str = "datalim") -> None:
    """Axis labels of the paper's figures, equal scale on both axes, a light grid.

    adjustable: "datalim" widens the limits to fill the axes (autoscaled charts); "box" keeps
    limits the caller sets and shrinks the axes box instead.
    """
    ax.set_xlabel("X (nm)")
    ax.set_ylabel("Y (nm)")
    ax.set_aspect("equal", adjustable=adjustable)
    ax.grid(True, linewidth=0.4, alpha=0.5, zorder=1)
    ax.set_axisbelow(True)


def waypoints_east_north(scenario: Scenario) -> np.ndarray:
    """(W, 2) the desired track's waypoints as (east, north)."""
    return np.array([(w.east_nm, w.north_nm) for w in scenario.own_ship.waypoints], dtype=float)


def _band_patches(points_en: np.ndarray, half_width_nm: float, color: str, zorder: float) -> list:
    """The set of points within half_width_nm of the polyline, as rectangles per leg plus a disc
    at every waypoint (their union is the buffer of the polyline; opaque fills make the union
    render without overlap artefacts)."""
    patches = [Circle(tuple(p), half_width_nm, facecolor=color, edgecolor="none", zorder=zorder)
               for p in points_en]
    for a, b in zip(points_en[:-1], points_en[1:]):
        d = b - a
        length = float(np.hypot(*d))
        if length == 0.0:
            continue
        normal = np.array([-d[1], d[0]]) / length * half_width_nm
        corners = [a + normal, b + normal, b - normal, a - normal]
        patches.append(Polygon(corners, closed=True, facecolor=color, edgecolor="none", zorder=zorder))
    return patches


def draw_regions(ax: Axes, scenario: Scenario, style: ChartStyle = DEFAULT_STYLE) -> None:
    """Shade the safe region (within safe_region_width_nm of the desired track) and the danger
    region (the danger_region_width_nm band beyond it), as in the paper's Figs. 9 and 19."""
    nav = scenario.own_ship.navigator
    pts = waypoints_east_north(scenario)
    outer = nav.safe_region_width_nm + nav.danger_region_width_nm
    danger = _band_patches(pts, outer, style.danger_fill, zorder=0.1)
    safe = _band_patches(pts, nav.safe_region_width_nm, style.safe_fill, zorder=0.2)
    for i, p in enumerate(danger):
        if i == 0:
            p.set_label(f"danger region ({nav.danger_region_width_nm:g} nm band)")
        ax.add_patch(p)
    for i, p in enumerate(safe):
        if i == 0:
            p.set_label(f"safe region ({nav.safe_region_width_nm:g} nm each side)")
        ax.add_patch(p)


def draw_desired_track(ax: Axes, scenario: Scenario, style: ChartStyle = DEFAULT_STYLE,
                       waypoints: bool = True) -> None:
    """The desired track (dashed) and its waypoints as small open circles."""
    pts = waypoints_east_north(scenario)
    ax.plot(pts[:, 0], pts[:, 1], linestyle="--", color=style.track_color, linewidth=0.8,
            label="desired track", zorder=2)
    if waypoints:
        ax.plot(pts[:, 0], pts[:, 1], linestyle="none", marker="o", markersize=5,
                markerfacecolor="white", markeredgecolor=style.track_color, label="waypoints",
                zorder=5)


@dataclass(frozen=True)
class CircleEvent:
    """Where the collision-avoidance circle is drawn for one target: at the first step the
    target was inside it (entered) or, if it never was, at the closest approach."""

    step: int
    entered: bool
    radius_nm: float


def run_range_nm(trajectory: Trajectory, index: int, target: int) -> np.ndarray:
    """(T,) range from own ship to one target of one run; inf after the run ended (so minima
    and first entries only see the run's active steps) and for a padding slot."""
    if not trajectory.target_present[index, target]:
        return np.full(trajectory.n_steps, np.inf)
    dist = np.hypot(trajectory.target_north_nm[index, target] - trajectory.own_north_nm[index],
                    trajectory.target_east_nm[index, target] - trajectory.own_east_nm[index])
    active = trajectory.t_min <= trajectory.end_time_min()[index] + 1e-9
    return np.where(active, dist, np.inf)


def circle_event(trajectory: Trajectory, index: int, target: int) -> CircleEvent:
    """Entry into the navigator's circle by the one rule for it,
    harness.oracles.analysis.ca_circle_entry (the first active step with range <= the
    scenario's ca_radius_nm); the closest approach when the target never entered."""
    one = trajectory.select([index])
    entered, step = ca_circle_entry(one)
    radius = trajectory.scenarios[index].own_ship.navigator.ca_radius_nm
    if entered[0, target]:
        return CircleEvent(int(step[0, target]), True, radius)
    return CircleEvent(int(np.argmin(run_range_nm(trajectory, index, target))), False, radius)


def closest_approach_step(trajectory: Trajectory, index: int, target: int) -> int:
    """First step of the smallest range to the target over the run's active steps."""
    return int(np.argmin(run_range_nm(trajectory, index, target)))


def _end_step(trajectory: Trajectory, index: int, t_end_min: float | None) -> int:
    """Last step to draw: the run's end, or t_end_min if earlier."""
    end = float(trajectory.end_time_min()[index])
    if t_end_min is not None:
        end = min(end, t_end_min)
    return int(np.searchsorted(trajectory.t_min, end + 1e-9, side="right"))


def _time_ticks(ax: Axes, t_min: np.ndarray, east: np.ndarray, north: np.ndarray, color: str,
                tick_min: float, label_min: float | None, style: ChartStyle, zorder: float,
                label_below: bool = False) -> None:
    # Markers at the same clock times on every track: equal labels show simultaneous positions.
    ticks = np.arange(0.0, t_min[-1] + 1e-9, tick_min)
    idx = np.clip(np.searchsorted(t_min, ticks - 1e-9), 0, t_min.size - 1)
    ax.plot(east[idx], north[idx], linestyle="none", marker="o", markersize=style.tick_marker_size,
            color=color, zorder=zorder)
    if label_min:
        for t, i in zip(ticks, idx):
            if t > 0 and abs(t / label_min - round(t / label_min)) < 1e-9:
                # Own labels above, targets' below: tracks on one line stay readable (Fig. 30).
                ax.annotate(f"{t:g}", (east[i], north[i]), xytext=(3, -10 if label_below else 3),
                            textcoords="offset points",
                            fontsize=style.label_font_size, color=color, zorder=zorder + 0.1)


def plot_run(ax: Axes, trajectory: Trajectory, index: int, *,
             t_end_min: float | None = None,
             label: str | None = "own ship",
             color: str | None = None,
             show_targets: bool = True,
             show_track: bool = True,
             show_waypoints: bool = True,
             show_regions: bool = False,
             show_start: bool = True,
             show_ca_circle: bool = False,
             time_tick_min: float | None = None,
             time_label_min: float | None = None,
             start_color: str | None = None,
             show_cpa: bool = False,
             style: ChartStyle = DEFAULT_STYLE) -> None:
    """Draw run `index` of `trajectory` on `ax` (east on x, north on y).

    t_end_min: draw tracks up to this time (default: the run's end).
    show_regions: shade the safe/danger regions of the scenario's navigator.
    show_ca_circle: for each target, the collision-avoidance circle around own ship where the
        target first entered it (or at the closest approach, dashed lighter, if it never did).
    time_tick_min / time_label_min: markers every tick on own and target tracks at the same
        times, and the time in minutes written every label interval.
    start_color: colour of own ship's start marker (default: its track colour).
    show_cpa: join own ship and each target at their closest approach (labelled with range/time).
    Artists carry labels for `ax.legend()`; see `unique_legend` to drop repeats.
    """
    scenario = trajectory.scenarios[index]
    own_color = color or style.own_color
    stop = _end_step(trajectory, index, t_end_min)
    t = trajectory.t_min[:stop]
    east = trajectory.own_east_nm[index, :stop]
    north = trajectory.own_north_nm[index, :stop]

    if show_regions:
        draw_regions(ax, scenario, style)
    if show_track:
        draw_desired_track(ax, scenario, style, waypoints=show_waypoints)
    elif show_waypoints:
        pts = waypoints_east_north(scenario)
        ax.plot(pts[:, 0], pts[:, 1], linestyle="none", marker="o", markersize=5,
                markerfacecolor="white", markeredgecolor=style.track_color, label="waypoints", zorder=5)

    ax.plot(east, north, color=own_color, linewidth=style.line_width, label=label, zorder=4)
    if show_start:
        ax.plot(east[:1], north[:1], linestyle="none", marker="s", markersize=6,
                color=start_color or own_color, label="start", zorder=6)
    if time_tick_min:
        _time_ticks(ax, t, east, north, own_color, time_tick_min, time_label_min, style, zorder=4.5)

    if not show_targets:
        return
    static = trajectory.target_static()[index]
    for j, obstacle in enumerate(scenario.obstacles):
        tcolor = style.target_colors[j % len(style.target_colors)]
        te = trajectory.target_east_nm[index, j, :stop]
        tn = trajectory.target_north_nm[index, j, :stop]
        name = plain_text(obstacle.id)
        if static[j]:
            ax.plot(te[:1], tn[:1], linestyle="none", marker="X", markersize=9, color=tcolor,
                    markeredgecolor="black", label=f"{name} (static)", zorder=7)
        else:
            ax.plot(te, tn, color=tcolor, linewidth=style.line_width, label=name, zorder=4)
            ax.plot(te[:1], tn[:1], linestyle="none", marker="s", markersize=6, color=tcolor, zorder=6)
            if time_tick_min:
                _time_ticks(ax, t, te, tn, tcolor, time_tick_min, time_label_min, style, zorder=4.5,
                            label_below=True)
        if show_cpa:
            k = closest_approach_step(trajectory, index, j)
            d = float(run_range_nm(trajectory, index, j)[k])
            ax.plot([trajectory.own_east_nm[index, k], trajectory.target_east_nm[index, j, k]],
                    [trajectory.own_north_nm[index, k], trajectory.target_north_nm[index, j, k]],
                    color="black", linestyle=":", linewidth=1.2, marker="|", markersize=8, zorder=8,
                    label=f"closest approach to {name}: {d:.2f} nm at t = {trajectory.t_min[k]:g} min")
        if show_ca_circle:
            ev = circle_event(trajectory, index, j)
            centre = (trajectory.own_east_nm[index, ev.step], trajectory.own_north_nm[index, ev.step])
            text = (f"{ev.radius_nm:g} nm CA circle when the obstacle entered it" if ev.entered else
                    f"{ev.radius_nm:g} nm CA circle at closest approach (obstacle never inside)")
            ax.add_patch(Circle(centre, ev.radius_nm, fill=False, edgecolor=style.circle_color,
                                linestyle="-" if ev.entered else ":", linewidth=1.0, label=text,
                                zorder=3))
            ax.annotate(f"t = {trajectory.t_min[ev.step]:g} min", (centre[0], centre[1] + ev.radius_nm),
                        xytext=(0, 3), textcoords="offset points", ha="center",
                        fontsize=style.label_font_size, color=style.circle_color, zorder=6)
            ax.plot(*centre, linestyle="none", marker="+", markersize=8, color=style.circle_color, zorder=6)
            ax.plot(trajectory.target_east_nm[index, j, ev.step],
                    trajectory.target_north_nm[index, j, ev.step], linestyle="none", marker="o",
                    markersize=4, markerfacecolor="none", markeredgecolor=style.circle_color, zorder=6)


def unique_handles(axes: Sequence[Axes]) -> tuple[list, list[str]]:
    """(handles, labels) with one entry per label over the axes, in drawing order (repeated
    calls of plot_run repeat labels)."""
    seen: dict[str, object] = {}
    for ax in axes:
        handles, labels = ax.get_legend_handles_labels()
        for h, lab in zip(handles, labels):
            if lab and not lab.startswith("_") and lab not in seen:
                seen[lab] = h
    return list(seen.values()), list(seen.keys())


def unique_legend(ax: Axes, **kwargs) -> None:
    """A legend of `ax` with one entry per label."""
    handles, labels = unique_handles([ax])
    ax.legend(handles, labels, **kwargs)


def encounter_limits(trajectory: Trajectory, index: int, *, t_end_min: float,
                     pad_nm: float = 0.5, min_span_nm: float = 2.0,
                     include_circle: bool = False) -> tuple[tuple[float, float], tuple[float, float]]:
    """((x_lo, x_hi), (y_lo, y_hi)) enclosing own and target tracks up to t_end_min, padded, each
    span at least min_span_nm (the paper zooms on the encounter, Figs. 21 and 23-30)."""
    stop = _end_step(trajectory, index, t_end_min)
    xs = [trajectory.own_east_nm[index, :stop]]
    ys = [trajectory.own_north_nm[index, :stop]]
    present = trajectory.target_present[index]
    for j in np.flatnonzero(present):
        xs.append(trajectory.target_east_nm[index, j, :stop])
        ys.append(trajectory.target_north_nm[index, j, :stop])
        if include_circle:
            ev = circle_event(trajectory, index, int(j))
            cx, cy = trajectory.own_east_nm[index, ev.step], trajectory.own_north_nm[index, ev.step]
            xs.append(np.array([cx - ev.radius_nm, cx + ev.radius_nm]))
            ys.append(np.array([cy - ev.radius_nm, cy + ev.radius_nm]))
    x = np.concatenate(xs)
    y = np.concatenate(ys)

    def span(v: np.ndarray) -> tuple[float, float]:
        lo, hi = float(np.nanmin(v)) - pad_nm, float(np.nanmax(v)) + pad_nm
        if hi - lo < min_span_nm:
            mid = 0.5 * (lo + hi)
            lo, hi = mid - 0.5 * min_span_nm, mid + 0.5 * min_span_nm
        return lo, hi

    return span(x), span(y)


def expand_to_aspect(xlim: tuple[float, float], ylim: tuple[float, float],
                     width_over_height: float) -> tuple[tuple[float, float], tuple[float, float]]:
    """Widen the narrower of the two ranges (about its middle) so that, drawn at equal scale,
    the axes have the given shape: panels of one figure then share one box shape."""
    w, h = xlim[1] - xlim[0], ylim[1] - ylim[0]
    if w / h < width_over_height:
        mid, w = 0.5 * (xlim[0] + xlim[1]), h * width_over_height
        xlim = (mid - 0.5 * w, mid + 0.5 * w)
    else:
        mid, h = 0.5 * (ylim[0] + ylim[1]), w / width_over_height
        ylim = (mid - 0.5 * h, mid + 0.5 * h)
    return xlim, ylim
