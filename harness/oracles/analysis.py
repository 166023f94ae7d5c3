"""The per-target quantities every oracle and metric reads, computed once over a batch.

Everything is vectorised over (N runs, M targets, T steps). Definitions (per run and target):

- valid step: the target slot is present and the run is active at that step (Trajectory.active);
- range: own ship to target, nm; achieved minimum over valid steps, its first step = the CPA;
- TCPA / DCPA: constant-velocity prediction at each step from own ship's velocity over ground
  (heading, surge and sway through the water, plus the scenario's current and wind drift) and
  the target's recorded course and speed (REFERENCE 2);
  TCPA = 0 and DCPA = range where the relative speed is (nearly) zero;
- counterfactual: the same scenario steered by the no-avoidance baseline (the track-keeping
  navigator), simulated in the same batch (harness.pipeline). It is what own ship would have
  done anyway: its waypoint turns and its returns to the track;
- risk step: 0 <= TCPA <= risk_tcpa_min and DCPA < risk_dcpa_nm, or range <= risk_range_nm
  (OracleConfig), on the counterfactual or on the actual run. The encounter defines it, not the
  navigator: no navigator parameter is read;
- judging window: valid steps from the first risk step to the CPA inclusive; `opened` = the
  window is not empty;
- course alteration: own heading minus the counterfactual's heading at the same time, on
  unwrapped headings (turns through 000/360 and of more than 180 deg are measured correctly),
  + = starboard. Both runs start from the same state, so it is 0 until own ship does something
  the baseline would not. Without a counterfactual (trajectories built by hand) the reference
  is the heading held from the window's opening;
- first action: the first window step whose |alteration| > action_detect_deg; when the
  alteration already exceeded it as the window opened (an action taken before the risk was
  measured), the first step of that excursion, so an early action is dated and measured in full;
- stand-on obligation window: window steps before the in-extremis point, the first step where
  TCPA < stand_on_overdue_tcpa_min or range < stand_on_imminent_range_nm;
- standing-on geometry: range, TCPA and DCPA to the target's true track had own ship stood on,
  i.e. of the counterfactual (the track-keeping baseline keeps course and speed); without a
  counterfactual, own ship dead-reckoned from the window's opening at its velocity over ground
  there. The Rule 17(b) must-act point is read on it, so it is the same instant whichever
  navigator steers;
- stand-on change: the course alteration, and the speed difference from the counterfactual as a
  fraction of its speed, each minus its value when the window opened. Rule 17 asks the stand-on
  vessel to keep the course and speed it has when the risk begins: an alteration still held from
  an earlier encounter (another target) is not a change, a new one is, and a waypoint turn the
  baseline makes too is neither.

`ca_circle_entry` (the navigator's own collision-avoidance circle) is for drawing what the
navigator sees; no oracle or metric uses it.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from harness.encounters.cpa import cpa, cpa_from_states
from harness.oracles.config import OracleConfig
# The geometry of trajectories is shared with the metrics (harness.trajectory_geometry).
from harness.trajectory_geometry import RANGE_EPS_NM as _RANGE_EPS_NM
from harness.trajectory_geometry import ca_circle_entry, first_true, own_drift_kn, own_velocity_kn, take_t
from mvff.errors import InputError
from mvff.sim.trajectory import Trajectory
from mvff.units import course_to_velocity, kn_to_nm_per_min


@dataclass(frozen=True)
class EncounterAnalysis:
    t_min: np.ndarray              # (T,)
    active: np.ndarray             # (N, T)
    present: np.ndarray            # (N, M)
    valid: np.ndarray              # (N, M, T) present & active
    dist_nm: np.ndarray            # (N, M, T) NaN where not valid
    tcpa_min: np.ndarray           # (N, M, T)
    dcpa_nm: np.ndarray            # (N, M, T)
    min_dist_nm: np.ndarray        # (N, M) NaN for padding
    i_cpa: np.ndarray              # (N, M)
    opened: np.ndarray             # (N, M) the judging window is not empty
    i_open: np.ndarray             # (N, M), 0 where not opened
    window: np.ndarray             # (N, M, T)
    alteration_deg: np.ndarray     # (N, M, T) course alteration, + = starboard
    has_action: np.ndarray         # (N, M)
    i_action: np.ndarray           # (N, M), 0 where none
    reference_surge_kn: np.ndarray  # (N, M, T) the speed own ship would have had
    speed_change: np.ndarray       # (N, M, T) (surge - reference) / reference, 0 where the reference is 0
    obligation: np.ndarray         # (N, M, T) stand-on obligation window
    stand_on_course_change_deg: np.ndarray  # (N, M, T) alteration since the window opened
    stand_on_speed_change: np.ndarray       # (N, M, T) |speed difference change| / reference
    standing_on_dist_nm: np.ndarray         # (N, M, T) range had own ship stood on, NaN where not valid
    standing_on_tcpa_min: np.ndarray        # (N, M, T)
    standing_on_dcpa_nm: np.ndarray         # (N, M, T)
    target_ids: tuple[tuple[str, ...], ...]  # per run, slot j = Trajectory.target_ids(run)[j]
    counterfactual: bool           # alterations measured against a counterfactual run


def _geometry(own: Trajectory, targets: Trajectory, valid: np.ndarray, tgt_velocity: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(range, TCPA, DCPA) of own's ship to the targets of `targets`, NaN where not valid;
    tgt_velocity: `course_to_velocity` of the targets' recorded course and speed (computed once
    for both of a batch's geometries: the run's and its counterfactual's against the same
    targets)."""
    rn = targets.target_north_nm - own.own_north_nm[:, None, :]
    re = targets.target_east_nm - own.own_east_nm[:, None, :]
    dist = np.where(valid, np.hypot(rn, re), np.nan)
    tcpa, dcpa = cpa_from_states(
        own.own_north_nm[:, None, :], own.own_east_nm[:, None, :], own.own_heading_deg[:, None, :],
        own.own_surge_kn[:, None, :], own.own_sway_kn[:, None, :],
        targets.target_north_nm, targets.target_east_nm, targets.target_course_deg,
        targets.target_speed_kn, _per_target(own_drift_kn(own)), tgt_velocity=tgt_velocity)
    return dist, np.where(valid, tcpa, np.nan), np.where(valid, dcpa, np.nan)


def _per_target(drift: tuple[np.ndarray, np.ndarray] | None) -> tuple[np.ndarray, np.ndarray] | None:
    return None if drift is None else (drift[0][:, None, :], drift[1][:, None, :])


def _dead_reckoned_geometry(traj: Trajectory, valid: np.ndarray, i_open: np.ndarray, tgt_velocity: np.ndarray
                            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(range, TCPA, DCPA) to the targets of own ship held from the window's opening at its
    velocity over ground there (the stand-on reference without a counterfactual); NaN where not
    valid; tgt_velocity as `_geometry`'s."""
    n, m, t = valid.shape
    vn, ve = (kn_to_nm_per_min(v) for v in own_velocity_kn(traj))

    def at_open(values: np.ndarray) -> np.ndarray:
        return take_t(np.broadcast_to(values[:, None, :], (n, m, t)), i_open)[:, :, None]

    elapsed = traj.t_min[None, None, :] - traj.t_min[i_open][:, :, None]
    vn0, ve0 = at_open(vn), at_open(ve)
    north = at_open(traj.own_north_nm) + vn0 * elapsed
    east = at_open(traj.own_east_nm) + ve0 * elapsed
    rn, re = traj.target_north_nm - north, traj.target_east_nm - east
    tcpa, dcpa = cpa(rn, re, tgt_velocity[..., 0] - vn0, tgt_velocity[..., 1] - ve0)
    return (np.where(valid, np.hypot(rn, re), np.nan), np.where(valid, tcpa, np.nan),
            np.where(valid, dcpa, np.nan))


def first_excursion(beyond: np.ndarray, window: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(found, step) of the first window step where `beyond` holds; when it already held as the
    window opened (an action taken before the risk was measured), the first step of that
    excursion, so an early action is dated in full. Step 0 where none."""
    steps = np.arange(beyond.shape[-1])
    found, i_first = first_true(window & beyond)
    quiet_before = ~beyond & (steps <= i_first[..., None])
    return found, np.where(found, np.max(np.where(quiet_before, steps, -1), axis=-1) + 1, 0)


def risk_steps(dist_nm: np.ndarray, tcpa_min: np.ndarray, dcpa_nm: np.ndarray,
               config: OracleConfig) -> np.ndarray:
    """Steps at which the situation poses a risk of collision (the profile's risk definition);
    False where the inputs are NaN (not valid)."""
    with np.errstate(invalid="ignore"):
        predicted = (tcpa_min >= 0.0) & (tcpa_min <= config.risk_tcpa_min) & (dcpa_nm < config.risk_dcpa_nm)
        return predicted | (dist_nm <= config.risk_range_nm + _RANGE_EPS_NM)


def no_risk_note(config: OracleConfig) -> str:
    """Why an encounter oracle does not apply to a target whose judging window never opened."""
    return (f"the encounter never posed a risk before the CPA (TCPA <= {config.risk_tcpa_min:g} min "
            f"with DCPA < {config.risk_dcpa_nm:g} nm, or range <= {config.risk_range_nm:g} nm)")


def not_applicable_notes(types: np.ndarray, an: EncounterAnalysis, config: OracleConfig, role: np.ndarray,
                         role_text: str, *checks: tuple[np.ndarray, Callable[[int, int], str]]) -> np.ndarray:
    """Why an encounter oracle does not apply, per target (N, M) object array, "" where it does
    or the target is absent: the first of these that fails, in order: the encounter type is the
    oracle's `role` (else "... is not {role_text}"), its judging window opened (`no_risk_note`),
    then each (holds (N, M), reason(n, j)) of `checks`."""
    note = np.full(types.shape, "", dtype=object)
    for n, j in zip(*np.nonzero(an.present)):
        if not role[n, j]:
            note[n, j] = f"encounter type '{types[n, j]}' is not {role_text}"
        elif not an.opened[n, j]:
            note[n, j] = no_risk_note(config)
        else:
            note[n, j] = next((reason(n, j) for holds, reason in checks if not holds[n, j]), "")
    return note


def _check_counterfactual(traj: Trajectory, cf: Trajectory) -> None:
    same = (cf.n_scenarios == traj.n_scenarios and cf.n_steps == traj.n_steps
            and cf.max_targets == traj.max_targets
            and all(a.id == b.id for a, b in zip(traj.scenarios, cf.scenarios)))
    if not same:
        raise InputError("analyse", "counterfactual",
                         f"a trajectory of the same {traj.n_scenarios} scenario(s), "
                         f"{traj.n_steps} steps and {traj.max_targets} target slot(s)",
                         f"{cf.n_scenarios} scenario(s), {cf.n_steps} steps, {cf.max_targets} slot(s)")


def analyse(traj: Trajectory, config: OracleConfig,
            counterfactual: Trajectory | None = None) -> EncounterAnalysis:
    """The shared quantities of a batch; `counterfactual` is the batch's no-avoidance run (one
    run per run of `traj`, same scenarios apart from the navigator)."""
    n, m, t = traj.n_scenarios, traj.max_targets, traj.n_steps
    active = traj.active()
    present = traj.target_present.astype(bool)
    valid = present[:, :, None] & active[:, None, :]
    tgt_velocity = course_to_velocity(traj.target_course_deg, traj.target_speed_kn)
    dist, tcpa_min, dcpa = _geometry(traj, traj, valid, tgt_velocity)

    dist_or_inf = np.where(valid, dist, np.inf)
    i_cpa = np.argmin(dist_or_inf, axis=-1)
    min_dist = np.where(present, take_t(dist_or_inf, i_cpa), np.nan)

    risk = risk_steps(dist, tcpa_min, dcpa, config)
    heading = np.unwrap(traj.own_heading_deg, period=360.0, axis=-1)
    if counterfactual is not None:
        _check_counterfactual(traj, counterfactual)
        cf_valid = valid & counterfactual.active()[:, None, :]
        standing = _geometry(counterfactual, traj, cf_valid, tgt_velocity)
        risk = risk | risk_steps(*standing, config)
    steps = np.arange(t)
    _, i_open = first_true(valid & risk)
    window = valid & risk.any(axis=-1, keepdims=True) & (steps >= i_open[:, :, None]) \
        & (steps <= i_cpa[:, :, None])
    opened = window.any(axis=-1)
    i_open = np.where(opened, i_open, 0)
    if counterfactual is None:
        standing = _dead_reckoned_geometry(traj, valid, i_open, tgt_velocity)

    if counterfactual is not None:
        reference = np.unwrap(counterfactual.own_heading_deg, period=360.0, axis=-1)
        alteration = np.broadcast_to((heading - reference)[:, None, :], (n, m, t))
        ref_surge = np.broadcast_to(counterfactual.own_surge_kn[:, None, :], (n, m, t))
    else:
        heading_nm = np.broadcast_to(heading[:, None, :], (n, m, t))
        alteration = heading_nm - take_t(heading_nm, i_open)[:, :, None]
        surge = np.broadcast_to(traj.own_surge_kn[:, None, :], (n, m, t))
        ref_surge = np.broadcast_to(take_t(surge, i_open)[:, :, None], (n, m, t))

    has_action, i_action = first_excursion(np.abs(alteration) > config.action_detect_deg, window)

    free = window & ((tcpa_min < config.stand_on_overdue_tcpa_min)
                     | (dist < config.stand_on_imminent_range_nm))
    has_free, i_free = first_true(free)
    obligation = window & (~has_free[:, :, None] | (steps < i_free[:, :, None]))
    so_course = alteration - take_t(alteration, i_open)[:, :, None]
    surge = np.broadcast_to(traj.own_surge_kn[:, None, :], (n, m, t))
    with np.errstate(divide="ignore", invalid="ignore"):
        speed_diff = np.where(ref_surge > 0.0, (surge - ref_surge) / np.where(ref_surge > 0.0, ref_surge, 1.0), 0.0)
    so_speed = np.abs(speed_diff - take_t(speed_diff, i_open)[:, :, None])

    return EncounterAnalysis(
        t_min=traj.t_min, active=active, present=present, valid=valid, dist_nm=dist,
        tcpa_min=tcpa_min, dcpa_nm=dcpa, min_dist_nm=min_dist, i_cpa=i_cpa,
        opened=opened, i_open=i_open, window=window, alteration_deg=alteration,
        has_action=has_action, i_action=i_action, reference_surge_kn=ref_surge, speed_change=speed_diff,
        obligation=obligation, stand_on_course_change_deg=so_course, stand_on_speed_change=so_speed,
        standing_on_dist_nm=standing[0], standing_on_tcpa_min=standing[1], standing_on_dcpa_nm=standing[2],
        target_ids=tuple(traj.target_ids(i) for i in range(n)),
        counterfactual=counterfactual is not None,
    )
