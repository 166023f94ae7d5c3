"""harness.plots.chart: chart orientation, simultaneous time markers, regions, circle events."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

from harness.plots import (
    circle_event,
    closest_approach_step,
    draw_regions,
    encounter_limits,
    expand_to_aspect,
    plot_run,
    setup_chart_axes,
)
from mvff.scenario_io import load_scenario
from mvff.sim import SimContext, simulate

ROOT = Path(__file__).resolve().parents[3]
FIG23 = ROOT / "scenarios" / "paper" / "paper-c-fig23.toml"


@pytest.fixture(scope="module")
def traj():
    # Fig. 23 (head-on, obstacle 3 nm ahead) shortened to 20 min, and the same without obstacle.
    base = load_scenario(FIG23).model_copy(update={"duration_min": 20.0})
    lone = base.model_copy(update={"id": "lone", "obstacles": []})
    return simulate([base, lone], SimContext.default())


def _axes():
    ax = Figure().add_subplot()
    setup_chart_axes(ax)
    return ax


def _line(ax, label):
    return next(line for line in ax.get_lines() if line.get_label() == label)


def test_own_track_is_drawn_east_right_north_up(traj):
    ax = _axes()
    plot_run(ax, traj, 0)
    line = _line(ax, "own ship")
    stop = line.get_xdata().size
    np.testing.assert_allclose(line.get_xdata(), traj.own_east_nm[0, :stop])
    np.testing.assert_allclose(line.get_ydata(), traj.own_north_nm[0, :stop])
    # Heading 090 on a track along Y = 10: x grows, y stays near 10 (paper's Fig. 23 layout).
    assert line.get_xdata()[-1] > line.get_xdata()[0] + 3.0
    assert ax.get_xlabel() == "X (nm)" and ax.get_ylabel() == "Y (nm)"
    target = _line(ax, "obstacle")
    np.testing.assert_allclose(target.get_xdata()[:1], [40.0])   # paper (40, 10): east 40
    np.testing.assert_allclose(target.get_ydata()[:1], [10.0])


def test_time_markers_mark_the_same_times_on_both_tracks(traj):
    ax = _axes()
    plot_run(ax, traj, 0, show_track=False, show_waypoints=False, time_tick_min=5.0, time_label_min=10.0)
    markers = [line for line in ax.get_lines()
               if line.get_linestyle() == "None" and line.get_marker() == "o" and line.get_xdata().size > 1]
    assert len(markers) == 2                       # own ship and obstacle
    steps = np.searchsorted(traj.t_min, [0.0, 5.0, 10.0, 15.0, 20.0])
    own, tgt = markers
    np.testing.assert_allclose(own.get_xdata(), traj.own_east_nm[0, steps])
    np.testing.assert_allclose(tgt.get_xdata(), traj.target_east_nm[0, 0, steps])
    labels = sorted(t.get_text() for t in ax.texts)
    assert labels == ["10", "10", "20", "20"]      # every 10 min on both tracks


def test_regions_shade_safe_and_danger_bands():
    scenario = load_scenario(FIG23)                # track along north = 10 nm, 10 / 5 nm bands
    ax = _axes()
    draw_regions(ax, scenario)

    def fills_at(east, north):
        return {p.get_facecolor() for p in ax.patches
                if p.get_path().transformed(p.get_patch_transform()).contains_point((east, north))}

    safe, danger = ax.patches[-1].get_facecolor(), ax.patches[0].get_facecolor()
    assert safe in fills_at(30.0, 10.0 + 9.5) and safe in fills_at(30.0, 10.0 - 9.5)
    assert fills_at(30.0, 10.0 + 12.0) == {danger}
    assert fills_at(30.0, 10.0 - 14.5) == {danger}
    assert fills_at(30.0, 10.0 + 15.5) == set()


def test_circle_event_is_entry_or_closest_approach(traj):
    ev = circle_event(traj, 0, 0)
    assert ev.entered and ev.step == 0 and ev.radius_nm == 4.0     # obstacle starts 3 nm ahead
    k = closest_approach_step(traj, 0, 0)
    dist = np.hypot(traj.target_north_nm[0, 0] - traj.own_north_nm[0],
                    traj.target_east_nm[0, 0] - traj.own_east_nm[0])
    assert dist[k] == pytest.approx(dist.min())


def test_limits_enclose_tracks_and_keep_the_requested_shape(traj):
    xlim, ylim = encounter_limits(traj, 0, t_end_min=20.0, pad_nm=0.5, min_span_nm=3.0)
    assert xlim[0] <= traj.own_east_nm[0].min() - 0.5 and xlim[1] >= traj.target_east_nm[0, 0, 0]
    assert ylim[1] - ylim[0] >= 3.0
    x2, y2 = expand_to_aspect(xlim, ylim, 4.0 / 3.0)
    assert (x2[1] - x2[0]) / (y2[1] - y2[0]) == pytest.approx(4.0 / 3.0)
    assert x2[0] <= xlim[0] and x2[1] >= xlim[1] and y2[0] <= ylim[0] and y2[1] >= ylim[1]


def test_a_run_without_targets_draws_only_own_ship(traj):
    ax = _axes()
    plot_run(ax, traj, 1, show_ca_circle=True, show_cpa=True, time_tick_min=5.0)
    labels = {line.get_label() for line in ax.get_lines()}
    assert "own ship" in labels and "obstacle" not in labels
    assert not [p for p in ax.patches]
