"""Failure maps: pass, fail and severity over the encounter geometry.

One panel per (navigator, encounter type): x = the target's initial relative bearing (deg,
[-180, 180), starboard positive), y = its course relative to own course (deg, [-180, 180)).
Every run is a dot coloured by its severity class (passed grey, a failed oracle orange, a near
miss purple, a collision red); searched failures are marked with a black cross, so a random
campaign's map drawn with a search's failures shows where the search looked and what random
sampling missed. Static obstacles have no course and are not drawn (their count is in the title).
A multi-target run puts one dot per target in that target's type panel, with the run's verdict.

Points come from stored output only: a search's trials.parquet, or a campaign's runs table
with its encounters regenerated from the campaign's seed (`campaign_points`).
"""

from __future__ import annotations

import io
import json
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib import rc_context
from matplotlib.figure import Figure

from harness.encounters import COLREG_TYPES
from harness.severity import COLLISION_LABEL, NEAR_MISS_LABEL, PASSED_LABEL
from mvff.scenario import ObstacleSpec
from mvff.sim.traffic import start_course_speed

__all__ = ["MapPoint", "campaign_points", "failure_map_figure", "map_panels", "search_points", "severity_color",
           "write_failure_map", "write_search_map"]

MAP_NAME = "failure_map.svg"
_COLORS = {COLLISION_LABEL: "#c0392b", NEAR_MISS_LABEL: "#8e44ad", PASSED_LABEL: "#bbbbbb"}
_FAILED_COLOR = "#e67e22"
_RC = {"svg.fonttype": "path", "svg.hashsalt": "mvff-failure-map"}


@dataclass(frozen=True)
class MapPoint:
    navigator: str
    type: str
    rel_bearing_deg: float
    rel_course_deg: float | None
    label: str           # severity label (passed, collision, near miss, failed <oracle>)
    searched: bool = False


def _signed(deg: float) -> float:
    return (deg + 180.0) % 360.0 - 180.0


def _color(label: str) -> str:
    return _COLORS.get(label, _FAILED_COLOR)


def points_of_targets(navigator: str, targets: Iterable[dict], label: str, searched: bool) -> list[MapPoint]:
    return [MapPoint(navigator, t["type"], _signed(t["rel_bearing_deg"]),
                     None if t.get("rel_course_deg") is None else _signed(t["rel_course_deg"]), label, searched)
            for t in targets]


def search_points(trials_frame, searched: bool = True) -> list[MapPoint]:
    """Points of a search's trials.parquet (a pandas frame)."""
    out: list[MapPoint] = []
    for row in trials_frame.itertuples(index=False):
        out += points_of_targets(row.navigator, json.loads(row.targets_json), row.severity_label, searched)
    return out


def campaign_points(summaries, encounters: Sequence) -> list[MapPoint]:
    """Points of a campaign's run summaries (RunSummary.index = encounter index)."""
    out: list[MapPoint] = []
    for s in summaries:
        e = encounters[s.index]
        label = s.severity.label if s.severity is not None else PASSED_LABEL
        targets = [{"type": t.intended_type.value, "rel_bearing_deg": t.params.rel_bearing_deg,
                    "rel_course_deg": t.params.rel_course_deg} for t in e.targets]
        out += points_of_targets(s.navigator, targets, label, False)
    return out


def severity_color(label: str) -> str:
    """The colour of a severity label's dots."""
    return _color(label)


def map_panels(points: Sequence[MapPoint], marked: Sequence[MapPoint] = ()) -> tuple[list[str], list[str]]:
    """The map's panel rows (navigators) and columns (encounter types), in drawing order: the
    figure's axes are row-major over them."""
    return sorted({p.navigator for p in points} | {p.navigator for p in marked}), [t.value for t in COLREG_TYPES]


def failure_map_figure(points: Sequence[MapPoint], title: str, marked: Sequence[MapPoint] = (),
                       *, dots: bool = True) -> Figure:
    """The map of `points`, with the failures among `marked` (e.g. a search's) crossed. dots=False
    draws the panels, their titles (with the counts) and the legend without the points, for a
    page that draws them itself (harness.report.failure_maps)."""
    navigators, types = map_panels(points, marked)
    fig = Figure(figsize=(3.0 * len(types), 2.8 * max(1, len(navigators)) + 0.6), layout="constrained")
    axes = fig.subplots(max(1, len(navigators)), len(types), squeeze=False)
    for r, nav in enumerate(navigators):
        for c, typ in enumerate(types):
            ax = axes[r][c]
            here = [p for p in points if p.navigator == nav and p.type == typ and p.rel_course_deg is not None]
            # passed first, so failures are drawn on top
            here.sort(key=lambda p: p.label != PASSED_LABEL)
            if here and dots:
                ax.scatter([p.rel_bearing_deg for p in here], [p.rel_course_deg for p in here],
                           c=[_color(p.label) for p in here], s=7, linewidths=0)
            crosses = [p for p in marked if p.navigator == nav and p.type == typ and p.rel_course_deg is not None
                       and p.label != PASSED_LABEL]
            if crosses and dots:
                ax.scatter([p.rel_bearing_deg for p in crosses], [p.rel_course_deg for p in crosses],
                           marker="x", c="black", s=14, linewidths=0.7)
            n_fail = sum(p.label != PASSED_LABEL for p in here)
            ax.set_title(f"{nav}: {typ}\n{n_fail} of {len(here)} failed, {len(crosses)} searched x", fontsize=7)
            ax.set_xlim(-180, 180)
            ax.set_ylim(-180, 180)
            ax.set_xticks(np.arange(-180, 181, 90))
            ax.set_yticks(np.arange(-180, 181, 90))
            ax.tick_params(labelsize=6)
            ax.set_xlabel("relative bearing (deg)", fontsize=6)
            ax.set_ylabel("relative course (deg)", fontsize=6)
    n_static = sum(p.type == "static" for p in points)
    handles = [ax.scatter([], [], c=col, s=10, label=lab)
               for lab, col in ((PASSED_LABEL, _COLORS[PASSED_LABEL]), ("failed an oracle", _FAILED_COLOR),
                                (NEAR_MISS_LABEL, _COLORS[NEAR_MISS_LABEL]), (COLLISION_LABEL, _COLORS[COLLISION_LABEL]))]
    handles.append(ax.scatter([], [], marker="x", c="black", s=14, label="searched failure"))
    fig.legend(handles=handles, loc="outside lower center", ncols=len(handles), fontsize=7)
    fig.suptitle(f"{title} ({n_static} static-obstacle point(s) not drawn)", fontsize=9)
    return fig


def write_failure_map(path: Path, points: Sequence[MapPoint], title: str, marked: Sequence[MapPoint] = ()) -> Path:
    """The map as a standalone file, written atomically: SVG, or PNG (100 dpi) for a path
    ending in .png (docs: a map of thousands of points is ~1 MB as SVG, ~0.1 MB as PNG)."""
    from harness.atomic_files import write_bytes_atomic, write_text_atomic

    if Path(path).suffix == ".png":
        raw = io.BytesIO()
        with rc_context(_RC):
            failure_map_figure(points, title, marked).savefig(raw, format="png", dpi=100,
                                                              metadata={"Software": None})
        return write_bytes_atomic(Path(path), raw.getvalue())
    buf = io.StringIO()
    with rc_context(_RC):
        failure_map_figure(points, title, marked).savefig(
            buf, format="svg", metadata={"Date": None, "Creator": None, "Format": None, "Type": None})
    return write_text_atomic(Path(path), buf.getvalue())


def write_search_map(result) -> Path:
    """DIR/failure_map.svg of a stored search (from its trials.parquet)."""
    import pandas as pd

    from harness.search.runner import TRIALS_PARQUET

    out = result.config.out
    frame = pd.read_parquet(out / TRIALS_PARQUET)
    points = search_points(frame)
    return write_failure_map(out / MAP_NAME, points, f"search {result.config.name} (every point searched)")


def _start(o: dict) -> tuple[float, float, float, float]:
    """A stored obstacle's start (north_nm, east_nm, course_deg, speed_kn) as the simulator reads it
    (mvff.sim.traffic.start_course_speed); no course or speed (a static obstacle) reads as 0."""
    north, east, course, speed = start_course_speed(ObstacleSpec.model_validate(o))
    return float(north), float(east), float(course or 0.0), float(speed or 0.0)


def stored_points(runs) -> list[MapPoint]:
    """Points of stored runs (a runs frame with scenario_json, oracle_results and campaign, as
    `harness.storage.runs.load_stored_runs` gives it): the geometry at the start of each run,
    the type by the classifier, the run's severity label; runs of a `search-` campaign count as
    searched."""
    from harness.encounters import classify, decode_codes, relative_bearings
    from harness.severity import row_severity
    from harness.storage.runs import navigator_labels

    if not len(runs):
        return []
    labels = navigator_labels(runs)
    out: list[MapPoint] = []
    for (_, row), nav in zip(runs.iterrows(), labels):
        data = json.loads(row["scenario_json"])
        own = data["own_ship"]
        obstacles = data.get("obstacles") or []
        if not obstacles:
            continue
        static = np.array([o.get("kind") == "static" for o in obstacles])
        starts = [_start(o) for o in obstacles]
        north = np.array([st[0] for st in starts])
        east = np.array([st[1] for st in starts])
        course = np.array([st[2] for st in starts])
        speed = np.array([st[3] for st in starts])
        codes = classify(own["north_nm"], own["east_nm"], own["heading_deg"], own["speed_kn"],
                         north, east, course, speed, static)
        beta, _ = relative_bearings(own["north_nm"], own["east_nm"], own["heading_deg"], north, east, course)
        label = row_severity(row).label
        searched = str(row["campaign"]).startswith("search-")
        for typ, b, c, s in zip(decode_codes(codes), np.atleast_1d(beta), course, static):
            out.append(MapPoint(str(nav), "static" if s else str(typ), _signed(float(b)),
                                None if s else _signed(float(c) - float(own["heading_deg"])), label, searched))
    return out


def stored_map_figure(runs, title: str) -> Figure:
    """The map of stored runs, searched runs' failures crossed."""
    points = stored_points(runs)
    return failure_map_figure([p for p in points if not p.searched] or points, title,
                              marked=[p for p in points if p.searched])
