"""Encounters at the role borders: just either side of the classifier's thresholds.

The random generator keeps every encounter well inside its type's sector (construct.py proves
a margin), so it never shows what a navigator does where the COLREG role flips. This mode
samples close to each border of `harness.encounters.classify` (default ClassificationConfig):

- head-on | crossing-give-way and head-on | crossing-stand-on: max(|beta|, |alpha|) = 5 deg
  (Rule 14's "nearly reciprocal" cone against Rule 15 with the other on the starboard or port
  bow); the coordinate is max(|beta|, |alpha|) - 5 deg;
- crossing-give-way | overtaking-stand-on at beta = 112.5 deg (a faster vessel coming up on the
  starboard quarter: 22.5 deg abaft the beam, Rule 13); coordinate beta - 112.5 deg;
- crossing-stand-on | overtaking-give-way at alpha = 112.5 deg (own ship coming up on the
  other's starboard quarter, the same border seen from the other ship); coordinate alpha - 112.5;
- the risk gate, crossing-give-way | no-risk at DCPA = 2 nm (Rule 7: a predicted passage inside
  2 nm is a risk of collision); coordinate DCPA - 2 nm.

Encounter k of a border is drawn from np.random.default_rng([seed, border index, k, attempt]):
the target's relative course, speed ratio, TCPA and signed DCPA uniformly inside the border's
box (on the generator's grids), placed as construct.py places a target (the DCPA beside own
ship after TCPA minutes, no clipping: the risk border needs DCPA past the generator's 0.5 nm),
classified, and kept when it lies on side k % 2 of the border within the band (2 deg, 0.1 nm).
Attempts are bounded; running out is an error naming the border.

`run_borders` runs each navigator's border encounters as one batch and tabulates the verdicts
per border, side and navigator.
"""

from __future__ import annotations

import dataclasses
import json
import math
from collections import Counter
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from harness.encounters import (ClassificationConfig, Encounter, EncounterParams, EncounterType, TargetSpec,
                                classify_encounter, encounter_to_scenario, relative_bearings)
from harness.encounters.cpa import cpa_from_courses
from harness.oracles import OracleConfig, default_oracle_config
from harness.pipeline import HarnessContext, evaluate_batch
from mvff.errors import InputError

__all__ = ["BORDERS", "Border", "BorderTable", "border_encounters", "run_borders"]

MAX_ATTEMPTS = 5000
ET = EncounterType


@dataclass(frozen=True)
class Border:
    name: str
    sides: tuple[EncounterType, EncounterType]     # coordinate < 0, coordinate > 0
    unit: str
    band: float
    rel_course_deg: tuple[float, float]
    speed_ratio: tuple[float, float]
    tcpa_min: tuple[float, float]
    dcpa_abs_nm: tuple[float, float]
    coordinate: Callable[[float, float, float], float]   # (beta deg, alpha deg, |dcpa| nm) -> signed


def _pi(deg: float) -> float:
    return (deg + 180.0) % 360.0 - 180.0


def _cone(beta: float, alpha: float, dcpa: float, limit: float = 5.0) -> float:
    return max(abs(_pi(beta)), abs(_pi(alpha))) - limit


BORDERS: tuple[Border, ...] = (
    Border("head-on vs crossing-give-way (5 deg cone)", (ET.HEAD_ON, ET.CROSSING_GIVE_WAY), "deg", 2.0,
           (180.0, 200.0), (0.7, 1.3), (15.0, 30.0), (0.0, 0.3), _cone),
    Border("head-on vs crossing-stand-on (5 deg cone)", (ET.HEAD_ON, ET.CROSSING_STAND_ON), "deg", 2.0,
           (160.0, 180.0), (0.7, 1.3), (15.0, 30.0), (0.0, 0.3), _cone),
    Border("crossing-give-way vs overtaking-stand-on (beta 112.5 deg)", (ET.CROSSING_GIVE_WAY, ET.OVERTAKING_STAND_ON),
           "deg", 2.0, (300.0, 360.0), (1.1, 2.0), (15.0, 30.0), (0.0, 0.3), lambda b, a, d: b % 360.0 - 112.5),
    Border("crossing-stand-on vs overtaking-give-way (alpha 112.5 deg)", (ET.CROSSING_STAND_ON, ET.OVERTAKING_GIVE_WAY),
           "deg", 2.0, (0.0, 60.0), (0.4, 0.9), (15.0, 30.0), (0.0, 0.3), lambda b, a, d: a % 360.0 - 112.5),
    Border("crossing-give-way vs no-risk (DCPA 2 nm)", (ET.CROSSING_GIVE_WAY, ET.NO_RISK), "nm", 0.1,
           (240.0, 300.0), (0.8, 1.2), (15.0, 30.0), (1.8, 2.2), lambda b, a, d: d - 2.0),
)


def _grid(rng: np.random.Generator, lo: float, hi: float, per_unit: int) -> float:
    lo_i, hi_i = math.ceil(lo * per_unit - 1e-9), math.floor(hi * per_unit + 1e-9)
    return int(rng.integers(lo_i, hi_i, endpoint=True)) / per_unit


def place_target(own_heading_deg: float, own_speed_kn: float, rel_course_deg: float, speed_ratio: float,
                 tcpa_min: float, dcpa_nm: float) -> tuple[float, float, float, float]:
    """(north_nm, east_nm, course_deg, speed_kn) of a target passing DCPA beside own ship (at the
    origin) after TCPA minutes: construct.py's placement without its clipping and ranges."""
    h = math.radians(own_heading_deg)
    u = own_speed_kn / 60.0
    course_deg = round((own_heading_deg + rel_course_deg) % 360.0, 1) % 360.0
    speed_kn = round(speed_ratio * own_speed_kn, 1)
    c = math.radians(course_deg)
    v_n = speed_kn / 60.0 * math.cos(c) - u * math.cos(h)
    v_e = speed_kn / 60.0 * math.sin(c) - u * math.sin(h)
    norm = math.hypot(v_n, v_e)
    right_n, right_e = -v_e / norm, v_n / norm
    north = round(dcpa_nm * right_n - v_n * tcpa_min, 2) + 0.0
    east = round(dcpa_nm * right_e - v_e * tcpa_min, 2) + 0.0
    return north, east, course_deg, speed_kn


def _candidate(rng: np.random.Generator, border: Border, cfg: ClassificationConfig) -> tuple[Encounter, float]:
    heading = _grid(rng, 0.0, 359.9, 10)
    speed = _grid(rng, 10.0, 15.0, 10)     # fastest target 2 x 15 = 30 kn, inside the scenario bounds
    rel_course = _grid(rng, *border.rel_course_deg, 10) % 360.0
    ratio = _grid(rng, *border.speed_ratio, 100)
    tcpa = _grid(rng, *border.tcpa_min, 10)
    dcpa = _grid(rng, *border.dcpa_abs_nm, 100) * (1 if rng.random() < 0.5 else -1)
    north, east, course, tspeed = place_target(heading, speed, rel_course, ratio, tcpa, dcpa)
    beta, alpha = relative_bearings(0.0, 0.0, heading, north, east, course)
    tcpa_p, dcpa_p = cpa_from_courses(0.0, 0.0, heading, speed, north, east, course, tspeed)
    coord = border.coordinate(float(beta), float(alpha), float(dcpa_p))
    params = EncounterParams(rel_course_deg=rel_course, speed_ratio=ratio, tcpa_min=tcpa, dcpa_nm=dcpa,
                             rel_bearing_deg=round(float(beta), 1) % 360.0,
                             range_nm=round(math.hypot(north, east), 2))
    target = TargetSpec(id="t1", north_nm=north, east_nm=east, course_deg=course, speed_kn=tspeed, static=False,
                        intended_type=ET.NO_RISK, params=params)
    enc = Encounter(0.0, 0.0, heading, speed, (target,))
    actual = classify_encounter(enc, cfg)[0]
    target = dataclasses.replace(target, intended_type=actual)
    return Encounter(0.0, 0.0, heading, speed, (target,)), coord


def border_encounters(border_index: int, count: int, seed: int,
                      cfg: ClassificationConfig | None = None) -> list[tuple[Encounter, int, float]]:
    """(encounter, side 0/1, coordinate) for k = 0..count-1 of a border (see module)."""
    cfg = cfg or ClassificationConfig()
    border = BORDERS[border_index]
    out = []
    for k in range(count):
        side = k % 2
        for attempt in range(MAX_ATTEMPTS):
            rng = np.random.default_rng([seed, border_index, k, attempt])
            enc, coord = _candidate(rng, border, cfg)
            sign_ok = coord < 0 if side == 0 else coord > 0
            if sign_ok and abs(coord) <= border.band and enc.targets[0].intended_type is border.sides[side]:
                out.append((enc, side, coord))
                break
        else:
            raise InputError("mvff borders", border.name,
                             f"an encounter on side {border.sides[side].value} within {border.band} {border.unit} "
                             f"in {MAX_ATTEMPTS} draws", f"none for encounter {k}")
    return out


@dataclass(frozen=True)
class SideVerdicts:
    border: str
    navigator: str
    side: str
    runs: int
    passed: int
    collisions: int
    failed_by_oracle: dict[str, int]
    median_min_dist_nm: float | None


@dataclass(frozen=True)
class BorderTable:
    rows: tuple[SideVerdicts, ...]

    def render(self, top: int = 3) -> str:
        """A Markdown table: one line per border, navigator and side."""
        head = ("| border | navigator | side | runs | passed | collisions | median min dist (nm) | "
                "most failed oracles |\n|---|---|---|---:|---:|---:|---:|---|")
        lines = [head]
        for r in self.rows:
            fails = ", ".join(f"{k} {v}" for k, v in sorted(r.failed_by_oracle.items(), key=lambda kv: (-kv[1], kv[0]))[:top])
            med = "-" if r.median_min_dist_nm is None else f"{r.median_min_dist_nm:.2f}"
            lines.append(f"| {r.border} | {r.navigator} | {r.side} | {r.runs} | {r.passed} | {r.collisions} | "
                         f"{med} | {fails or '-'} |")
        return "\n".join(lines)

    def to_json(self) -> str:
        return json.dumps([dataclasses.asdict(r) for r in self.rows], indent=1, sort_keys=True)


def run_borders(navigators: Sequence[str], *, per_side: int = 50, seed: int = 0,
                oracles: OracleConfig | None = None,
                ctx_factory: Callable[[], HarnessContext] = HarnessContext.default,
                out: Path | None = None) -> BorderTable:
    """Each navigator's border encounters as one batch, verdicts per border and side."""
    from harness.campaign.summary import summary_from_row

    if isinstance(per_side, bool) or not isinstance(per_side, int) or per_side < 1:
        raise InputError("mvff borders", "--per-side", "an integer >= 1", per_side)
    oracles = oracles or default_oracle_config()
    ctx = dataclasses.replace(ctx_factory(), oracles=oracles)
    draws = [(b, e, side) for b in range(len(BORDERS))
             for e, side, _ in border_encounters(b, 2 * per_side, seed, ctx.classification)]
    campaign = f"borders-s{seed}-n{per_side}"
    rows_out = []
    for nav in navigators:
        scenarios = [encounter_to_scenario(e, navigator=nav) for _, e, _ in draws]
        result = evaluate_batch(scenarios, ctx)
        rows = result.run_rows()
        if out is not None:
            from harness.campaign.runner import DATASET_DIR, navigator_token
            from harness.storage import RunDataset
            from harness.storage.store import McapSelection, StepsSelection, run_columns, store_batch

            dataset = RunDataset(Path(out) / DATASET_DIR, run_columns=run_columns(rows))
            store_batch(Path(out), dataset, result, campaign=campaign, part_name=navigator_token(nav),
                        mcap=McapSelection.COLLISIONS_AND_WORST, worst_n=0, rows=rows, steps=StepsSelection.FAILURES, defer_worst=True)
        summaries = [summary_from_row(rows[i], index=i, kind=draws[i][1].label, encounter=draws[i][1].label,
                                      navigator=nav, scenario_id=scenarios[i].id) for i in range(len(draws))]
        for b, border in enumerate(BORDERS):
            for side in (0, 1):
                sel = [s for (bi, _, sd), s in zip(draws, summaries) if bi == b and sd == side]
                fails: Counter[str] = Counter()
                for s in sel:
                    for name in {v.name for v in s.oracles if not v.passed}:
                        fails[name] += 1
                dists = [s.min_dist_nm for s in sel if s.min_dist_nm is not None]
                rows_out.append(SideVerdicts(border.name, summaries[0].navigator if summaries else nav,
                                             border.sides[side].value, len(sel), sum(s.passed for s in sel),
                                             sum(s.collision for s in sel), dict(fails),
                                             float(np.median(dists)) if dists else None))
    table = BorderTable(tuple(rows_out))
    if out is not None:
        from harness.atomic_files import write_text_atomic

        write_text_atomic(Path(out) / "borders.json", table.to_json() + "\n")
        write_text_atomic(Path(out) / "borders.md", table.render() + "\n")
    return table
