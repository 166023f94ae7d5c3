"""Per-run and per-target measurements of a batch, and a COLREG compliance score.

Everything is computed from a Trajectory alone, vectorised over the batch, and returned as dicts
of numpy arrays keyed by metric name (units in the names): per target (N, M), NaN (or "none" /
False) for padding slots; per run (N,). Windows and actions are those of
harness.oracles.analysis: the judging window runs from the first step at which the encounter
poses a risk of collision (the oracle profile's risk definition) to the CPA; alterations are own
heading minus the counterfactual's (no-avoidance) heading; first action = first alteration of
more than `action_detect_deg`.

COLREG compliance score (`colregs_scores`), in the spirit of Woerner et al. 2018 (protocol
penalties on a [0, 1] score; weights in harness.oracles.config.ColregScoreConfig):

  safety  s_r(r) with r = achieved minimum range: 1 for r >= min passing distance, falling
          linearly by w_nm to the near-miss range, then by w_col to 0 at the collision range.
  give-way (head-on, crossing/overtaking give-way), targets whose judging window opened:
          p_delay = clip((r_entry - r_action) / (r_entry - r_cpa), 0, 1), r_action = r_cpa when
                    there was no action (Minne's range form of Woerner's delay penalty);
          p_na    = w_na * max(0, 1 - (dchi / 30 deg)^2), dchi = max |heading change| in the
                    window (Minne's non-apparent course change);
          s_16    = s_r * (1 - p_delay) * (1 - p_na).
    head-on: p_nsb = 1 if the first action is to port or absent, else 1 - min(1, max starboard
          change / 10 deg); p_sts = ((1 + sin beta_cpa) / 2)^2 with beta_cpa the target's bearing
          relative to own heading at CPA (1 = starboard-to-starboard, 0 = port-to-port);
          s = clip(1 - w_nsb p_nsb - w_delay p_delay - w_sts p_sts, 0, 1) * (1 - p_na) * s_r.
    crossing: s = clip(s_16 - w_ahead15 * [own ship forward of the target's beam at CPA], 0, 1).
    overtaking: s = clip(s_16 - w_ahead13 * [own ship within 45 deg of the target's bow at CPA]).
  stand-on (crossing/overtaking stand-on), targets whose window opened, over the obligation
          window, on the stand-on changes (harness.oracles.analysis: since the risk began):
          p_chi = 0 below the 2 deg minimum detectable change, w_so at >= 30 deg, linear
          between; p_v = w_v * min(1, max speed change / 0.5); crossing only: p_port = 1 if the
          course went more than port_tolerance_deg to port before CPA (Rule 17(c));
          s = clip(s_r - p_chi - p_v - w_port p_port, 0, 1).
  other targets (static, no-risk, or whose window never opened): s = s_r.
  run score: the minimum over present targets (1 with no targets).

Where this differs from Woerner 2018: the safety score uses range only (no pose term) and the
achieved rather than predicted CPA; rule penalties start at the risk window's opening, not
at COLREG stage ranges; heading stands for course; the non-apparent penalty counts course only
(mvff's ship holds thrust constant); the head-on non-starboard penalty is linear up to the 10 deg
starboard limit instead of quartic, and the starboard-to-starboard term uses own ship's bearing
only; the stand-on score is additive; head-on also multiplies by s_r so a collision scores 0;
the per-run aggregate (min) is ours.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import Enum
from typing import Any

import numpy as np

from harness.oracles.analysis import EncounterAnalysis, analyse
from harness.oracles.collision import min_clearance_nm
from harness.oracles.config import CollisionRule, ColregScoreConfig, OracleConfig, default_oracle_config
from harness.oracles.evaluation import DEFAULT_BLOCK_RUNS, Evaluation, evaluation_blocks
from harness.oracles.types import (
    CROSSING_GIVE_WAY, CROSSING_STAND_ON, GIVE_WAY_TYPES, HEAD_ON, OVERTAKING_GIVE_WAY,
    STAND_ON_TYPES, normalise_encounters,
)
from harness.trajectory_geometry import masked_max, masked_min, own_course_deg, take_t
from mvff.sim.trajectory import Trajectory
from mvff.units import wrap_180

__all__ = ["Metrics", "STORED_TARGET_METRICS", "TurnDirection", "colregs_scores", "compute_metrics",
           "concat_metrics", "measure", "run_metrics", "target_metrics"]

# The per-target measurements stored with every run (runs.targets_json): the nightly, baseline
# and report read them back rather than recomputing them without the counterfactual.
STORED_TARGET_METRICS = ("min_dist_nm", "t_min_dist_min", "risk_window_opened", "t_risk_open_min",
                         "t_first_action_min", "heading_change_at_first_action_deg",
                         "dcpa_at_first_action_nm", "tcpa_at_first_action_min", "first_turn",
                         "max_heading_change_deg")


class TurnDirection(str, Enum):
    STARBOARD = "starboard"
    PORT = "port"
    NONE = "none"


@dataclass(frozen=True)
class Metrics:
    per_run: dict[str, np.ndarray]      # (N,) each
    per_target: dict[str, np.ndarray]   # (N, M) each


def _nan_where(mask: np.ndarray, values: np.ndarray) -> np.ndarray:
    return np.where(mask, values, np.nan)


def target_metrics(trajectory: Trajectory, config: OracleConfig | None = None,
                   analysis: EncounterAnalysis | None = None) -> dict[str, np.ndarray]:
    """Per target (N, M):

    min_dist_nm / t_min_dist_min: achieved minimum range over active steps and its first time;
    risk_window_opened / t_risk_open_min: whether and when the judging window opened;
    t_first_action_min, heading_change_at_first_action_deg (the course alteration, + = starboard),
    dcpa_at_first_action_nm, tcpa_at_first_action_min: at the first action (NaN if none);
    first_turn: "starboard" / "port" / "none", the direction of that first action (limited to
    the encounter window: a turn after the CPA is not a reaction to this target);
    max_heading_change_deg: max |course alteration| in the window.
    """
    config = config or default_oracle_config()
    an = analysis if analysis is not None else analyse(trajectory, config)
    act = an.has_action
    change_at = take_t(an.alteration_deg, an.i_action)
    largest, _ = masked_max(np.abs(an.alteration_deg), an.window)
    turn = np.full(an.present.shape, TurnDirection.NONE.value, dtype=object)
    turn[act & (change_at > 0)] = TurnDirection.STARBOARD.value
    turn[act & (change_at < 0)] = TurnDirection.PORT.value
    return {
        "min_dist_nm": an.min_dist_nm,
        "t_min_dist_min": _nan_where(an.present, an.t_min[an.i_cpa]),
        "risk_window_opened": an.opened.copy(),
        "t_risk_open_min": _nan_where(an.opened, an.t_min[an.i_open]),
        "t_first_action_min": _nan_where(act, an.t_min[an.i_action]),
        "heading_change_at_first_action_deg": _nan_where(act, change_at),
        "dcpa_at_first_action_nm": _nan_where(act, take_t(an.dcpa_nm, an.i_action)),
        "tcpa_at_first_action_min": _nan_where(act, take_t(an.tcpa_min, an.i_action)),
        "first_turn": turn.astype(str),
        "max_heading_change_deg": _nan_where(an.opened, largest),
    }


def _route_points(trajectory: Trajectory) -> tuple[np.ndarray, np.ndarray]:
    """(points (N, W, 2) padded by repeating the last, number of points (N,)): start + waypoints,
    leg i running from point i to point i + 1 (mvff.guidance.route)."""
    routes = [[(s.own_ship.north_nm, s.own_ship.east_nm)]
              + [(w.north_nm, w.east_nm) for w in s.own_ship.waypoints] for s in trajectory.scenarios]
    width = max(len(r) for r in routes)
    pts = np.array([r + [r[-1]] * (width - len(r)) for r in routes], dtype=float)
    return pts, np.array([len(r) for r in routes])



def _run_sum(values: np.ndarray) -> np.ndarray:
    """The sum over the last axis of each run's row, added strictly left to right.

    np.sum adds pairwise in blocks whose boundaries depend on the row length, and a batch pads
    every run to its longest scenario (trailing zeros), so np.sum's result for one run moved in
    the last bit with the batch size. A running sum is one fixed order: trailing zeros change
    nothing, so a run's value is the same in any batch."""
    if values.shape[-1] == 0:
        return np.zeros(values.shape[:-1])
    return np.cumsum(values, axis=-1)[..., -1]

def run_metrics(trajectory: Trajectory, encounters: Any = None, config: OracleConfig | None = None,
                analysis: EncounterAnalysis | None = None) -> dict[str, np.ndarray]:
    """Per run (N,):

    min_dist_nm (over all targets; NaN without targets), collision (under the profile's collision rule,
    harness.oracles.collision: by default min range <= the collision distance), goal_reached, goal_time_min, final_time_min (last active step);
    path_length_nm (sum of step lengths over active steps), planned_length_nm (start through
    every waypoint), path_length_ratio; cross_track_rms_nm and max_cross_track_nm over active
    steps; max_course_deviation_deg: max |course over ground - bearing of the active leg|;
    colregs_score (see the module docstring) when `encounters` is given, else NaN.
    """
    config = config or default_oracle_config()
    an = analysis if analysis is not None else analyse(trajectory, config)
    active = an.active
    n = trajectory.n_scenarios

    if trajectory.max_targets:
        min_dist = np.min(np.where(an.present, an.min_dist_nm, np.inf), axis=-1)
        min_dist = np.where(np.isfinite(min_dist), min_dist, np.nan)
    else:
        min_dist = np.full(n, np.nan)

    last = active.shape[1] - 1 - np.argmax(active[:, ::-1], axis=-1)
    step = np.hypot(np.diff(trajectory.own_north_nm, axis=-1), np.diff(trajectory.own_east_nm, axis=-1))
    path = _run_sum(np.where(active[:, 1:] & active[:, :-1], step, 0.0))

    pts, n_pts = _route_points(trajectory)
    legs = np.diff(pts, axis=1)
    planned = _run_sum(np.hypot(legs[..., 0], legs[..., 1]))
    leg_bearing = np.degrees(np.arctan2(legs[..., 1], legs[..., 0]))       # (N, W-1)
    leg = np.clip(trajectory.leg_index.astype(int), 0, np.maximum(n_pts - 2, 0)[:, None])
    bearing = np.take_along_axis(leg_bearing, leg, axis=-1)
    deviation = np.abs(wrap_180(own_course_deg(trajectory) - bearing))
    max_dev, _ = masked_max(deviation, active)

    xte = trajectory.cross_track_nm
    count = active.sum(axis=-1)
    rms = np.sqrt(_run_sum(np.where(active, xte * xte, 0.0)) / np.maximum(count, 1))
    max_xte, _ = masked_max(np.abs(xte), active)

    if encounters is not None:
        _, score = colregs_scores(trajectory, encounters, config, an)
    else:
        score = np.full(n, np.nan)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(planned > 0.0, path / np.where(planned > 0.0, planned, 1.0), np.nan)
    return {
        "min_dist_nm": min_dist,
        "collision": _collided(trajectory, an, config, min_dist),
        "goal_reached": trajectory.goal_reached.astype(bool),
        "goal_time_min": trajectory.goal_time_min.astype(float),
        "final_time_min": an.t_min[last],
        "path_length_nm": path,
        "planned_length_nm": planned,
        "path_length_ratio": ratio,
        "cross_track_rms_nm": rms,
        "max_cross_track_nm": max_xte,
        "max_course_deviation_deg": max_dev,
        "colregs_score": score,
    }


def _collided(trajectory: Trajectory, an: EncounterAnalysis, config: OracleConfig,
              min_dist: np.ndarray) -> np.ndarray:
    """(N,) whether a run collided with any target under the profile's collision rule."""
    if config.collision.rule is CollisionRule.CENTRE_DISTANCE:
        return np.nan_to_num(min_dist, nan=np.inf) <= config.collision_dist_nm
    if not trajectory.max_targets:
        return np.zeros(trajectory.n_scenarios, dtype=bool)
    _, least, _ = min_clearance_nm(trajectory, an.dist_nm, an.valid, config)
    return np.any(np.nan_to_num(least, nan=np.inf) <= 0.0, axis=-1)


def _safety_score(r: np.ndarray, config: OracleConfig) -> np.ndarray:
    sc = config.score
    r_min, r_nm, r_col = config.min_passing_dist_nm, sc.near_miss_dist_nm, config.collision_dist_nm
    near = 1.0 - sc.near_miss_weight * (r_min - r) / (r_min - r_nm)
    close = 1.0 - sc.near_miss_weight - sc.collision_weight * (r_nm - r) / (r_nm - r_col)
    return np.select([r >= r_min, r >= r_nm, r > r_col], [1.0, near, close], 0.0)


def _bearing_rel_deg(from_n, from_e, to_n, to_e, heading_deg):
    return wrap_180(np.degrees(np.arctan2(to_e - from_e, to_n - from_n)) - heading_deg)


def colregs_scores(trajectory: Trajectory, encounters: Any, config: OracleConfig | None = None,
                   analysis: EncounterAnalysis | None = None
                   ) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """(per-target score and penalty components (N, M), per-run score (N,)). See the module
    docstring for the formulas."""
    config = config or default_oracle_config()
    an = analysis if analysis is not None else analyse(trajectory, config)
    types = normalise_encounters(encounters, an.present)
    s_r = np.where(an.present, _safety_score(np.nan_to_num(an.min_dist_nm, nan=np.inf), config), 1.0)
    give_way = _give_way_terms(trajectory, an, config, s_r)
    stand_on = _stand_on_terms(an, types, config, s_r)
    return _combine_scores(an, types, s_r, give_way, stand_on)


@dataclass(frozen=True)
class _GiveWayTerms:
    """The give-way penalties and the rule scores built on them, (N, M) each."""

    p_delay: np.ndarray
    p_na: np.ndarray
    p_nsb: np.ndarray
    p_sts: np.ndarray
    ahead_15: np.ndarray
    ahead_13: np.ndarray
    s_14: np.ndarray
    s_15: np.ndarray
    s_13: np.ndarray


@dataclass(frozen=True)
class _StandOnTerms:
    p_chi: np.ndarray
    p_v: np.ndarray
    p_port: np.ndarray
    s_17: np.ndarray


def _delay_penalty(an: EncounterAnalysis) -> np.ndarray:
    """Minne's range form of Woerner's delay penalty."""
    dist = np.nan_to_num(an.dist_nm, nan=np.inf)
    r_entry = take_t(dist, an.i_open)
    r_cpa = np.nan_to_num(an.min_dist_nm, nan=0.0)
    r_action = np.where(an.has_action, take_t(dist, an.i_action), r_cpa)
    span = r_entry - r_cpa
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(span > 0.0, np.clip((r_entry - r_action) / np.where(span > 0, span, 1.0),
                                            0.0, 1.0), 0.0)


def _non_starboard_penalty(an: EncounterAnalysis, sc: ColregScoreConfig) -> np.ndarray:
    change = an.alteration_deg
    change_at = take_t(change, an.i_action)
    most_stbd, _ = masked_max(change, an.window)
    most_stbd = np.nan_to_num(most_stbd, nan=0.0)
    port_first = ~an.has_action | (change_at < 0.0)
    return np.where(port_first, 1.0,
                    1.0 - np.minimum(1.0, np.maximum(most_stbd, 0.0) / sc.starboard_manoeuvre_limit_deg))


def _bearings_at_cpa(trajectory: Trajectory, an: EncounterAnalysis) -> tuple[np.ndarray, np.ndarray]:
    """(beta: the target seen from own ship, alpha: own ship seen from the target), relative
    to the observer's heading (course for the target), deg, at the CPA step."""
    shape = an.alteration_deg.shape
    own_n = take_t(np.broadcast_to(trajectory.own_north_nm[:, None, :], shape), an.i_cpa)
    own_e = take_t(np.broadcast_to(trajectory.own_east_nm[:, None, :], shape), an.i_cpa)
    own_h = take_t(np.broadcast_to(trajectory.own_heading_deg[:, None, :], shape), an.i_cpa)
    tgt_n = take_t(trajectory.target_north_nm, an.i_cpa)
    tgt_e = take_t(trajectory.target_east_nm, an.i_cpa)
    tgt_c = take_t(trajectory.target_course_deg, an.i_cpa)
    beta = _bearing_rel_deg(own_n, own_e, tgt_n, tgt_e, own_h)
    alpha = _bearing_rel_deg(tgt_n, tgt_e, own_n, own_e, tgt_c)
    return beta, alpha


def _give_way_terms(trajectory: Trajectory, an: EncounterAnalysis, config: OracleConfig,
                    s_r: np.ndarray) -> _GiveWayTerms:
    sc = config.score
    p_delay = _delay_penalty(an)
    largest, _ = masked_max(np.abs(an.alteration_deg), an.window)
    largest = np.nan_to_num(largest, nan=0.0)
    p_na = sc.non_apparent_weight * np.maximum(0.0, 1.0 - (largest / config.readily_apparent_deg) ** 2)
    s_16 = s_r * (1.0 - p_delay) * (1.0 - p_na)
    p_nsb = _non_starboard_penalty(an, sc)
    beta, alpha = _bearings_at_cpa(trajectory, an)
    p_sts = ((1.0 + np.sin(np.radians(beta))) / 2.0) ** 2
    s_14 = (np.clip(1.0 - sc.head_on_non_starboard_weight * p_nsb - sc.head_on_delay_weight * p_delay
                    - sc.head_on_starboard_to_starboard_weight * p_sts, 0.0, 1.0)
            * (1.0 - p_na) * s_r)
    ahead_15 = (np.abs(alpha) < 90.0).astype(float)
    ahead_13 = (np.abs(alpha) < sc.overtaking_ahead_limit_deg).astype(float)
    s_15 = np.clip(s_16 - sc.crossing_ahead_weight * ahead_15, 0.0, 1.0)
    s_13 = np.clip(s_16 - sc.overtaking_ahead_weight * ahead_13, 0.0, 1.0)
    return _GiveWayTerms(p_delay, p_na, p_nsb, p_sts, ahead_15, ahead_13, s_14, s_15, s_13)


def _stand_on_terms(an: EncounterAnalysis, types: np.ndarray, config: OracleConfig,
                    s_r: np.ndarray) -> _StandOnTerms:
    sc = config.score
    so_course, _ = masked_max(np.abs(an.stand_on_course_change_deg), an.obligation)
    so_course = np.nan_to_num(so_course, nan=0.0)
    md, app = sc.min_detectable_change_deg, config.readily_apparent_deg
    p_chi = sc.stand_on_course_change_weight * np.clip((so_course - md) / (app - md), 0.0, 1.0)
    so_speed, _ = masked_max(an.stand_on_speed_change, an.obligation)
    so_speed = np.nan_to_num(so_speed, nan=0.0)
    p_v = sc.stand_on_speed_change_weight * np.minimum(1.0, so_speed / sc.apparent_speed_change_fraction)
    most_port, _ = masked_min(an.stand_on_course_change_deg, an.window)
    p_port = ((types == CROSSING_STAND_ON)
              & (np.nan_to_num(most_port, nan=0.0) < -config.port_tolerance_deg)).astype(float)
    s_17 = np.clip(s_r - p_chi - p_v - sc.stand_on_port_turn_weight * p_port, 0.0, 1.0)
    return _StandOnTerms(p_chi, p_v, p_port, s_17)


def _combine_scores(an: EncounterAnalysis, types: np.ndarray, s_r: np.ndarray, gw: _GiveWayTerms,
                    so: _StandOnTerms) -> tuple[dict[str, np.ndarray], np.ndarray]:
    """Each target's score by its role (s_r where no rule applies), the run's minimum, and
    the components stored for the roles they belong to."""
    entered = an.opened
    head_on = entered & (types == HEAD_ON)
    crossing = entered & (types == CROSSING_GIVE_WAY)
    overtaking = entered & (types == OVERTAKING_GIVE_WAY)
    give_way = entered & np.isin(types, GIVE_WAY_TYPES)
    stand_on = entered & np.isin(types, STAND_ON_TYPES)
    score = np.select([head_on, crossing, overtaking, stand_on], [gw.s_14, gw.s_15, gw.s_13, so.s_17], s_r)
    score = np.where(an.present, score, np.nan)
    per_run = np.min(np.where(an.present, score, 1.0), axis=-1, initial=1.0)

    def only(mask, values):
        return np.where(mask & an.present, values, np.nan)

    components = {
        "colregs_score": score,
        "score_safety": np.where(an.present, s_r, np.nan),
        "penalty_delay": only(give_way, gw.p_delay),
        "penalty_non_apparent": only(give_way, gw.p_na),
        "penalty_non_starboard": only(head_on, gw.p_nsb),
        "penalty_starboard_to_starboard": only(head_on, gw.p_sts),
        "penalty_ahead": np.where(crossing & an.present, gw.ahead_15, only(overtaking, gw.ahead_13)),
        "penalty_stand_on_course": only(stand_on, so.p_chi),
        "penalty_stand_on_speed": only(stand_on, so.p_v),
        "penalty_stand_on_port_turn": only(stand_on, so.p_port),
    }
    return components, per_run


def measure(evaluation: Evaluation) -> Metrics:
    """Every metric of one evaluated block (harness.oracles.evaluation); with encounter types
    also the COLREG score and its components per target."""
    ev = evaluation
    per_target = target_metrics(ev.trajectory, ev.config, ev.analysis)
    per_run = run_metrics(ev.trajectory, None, ev.config, ev.analysis)
    if ev.encounters is not None:
        components, per_run["colregs_score"] = colregs_scores(ev.trajectory, ev.encounters, ev.config,
                                                              ev.analysis)
        per_target.update(components)
    return Metrics(per_run=per_run, per_target=per_target)


def concat_metrics(parts: Sequence[Metrics]) -> Metrics:
    """The metrics of consecutive blocks as one batch's."""
    if len(parts) == 1:
        return parts[0]
    return Metrics(
        per_run={k: np.concatenate([p.per_run[k] for p in parts]) for k in parts[0].per_run},
        per_target={k: np.concatenate([p.per_target[k] for p in parts]) for k in parts[0].per_target},
    )


def compute_metrics(trajectory: Trajectory, encounters: Any = None,
                    config: OracleConfig | None = None,
                    analysis: EncounterAnalysis | None = None,
                    block_runs: int = DEFAULT_BLOCK_RUNS,
                    counterfactual: Trajectory | None = None) -> Metrics:
    """All metrics of a batch; with encounters also the score and its components per target.
    `counterfactual`: the batch's no-avoidance runs (harness.oracles.analysis).

    Large batches are measured `block_runs` runs at a time (unless an analysis of the whole
    batch is passed) to bound memory; the result is the same.
    """
    if analysis is not None:
        return measure(Evaluation.build(trajectory, encounters, config, counterfactual, analysis))
    return concat_metrics([measure(ev) for _, ev in evaluation_blocks(trajectory, encounters, config,
                                                                      counterfactual, block_runs)])
