"""Closest point of approach under constant velocities, vectorised over any broadcastable shape.

With r = p_target - p_own and v = v_target - v_own (REFERENCE section 2):
    TCPA = -(r . v) / (v . v),   DCPA = |r + TCPA v|,
and for v . v near zero (no relative motion) TCPA = 0 and DCPA = |r|. A negative TCPA means the
closest approach is in the past (the range is opening); callers decide what that means.

This is the *predicted* CPA of the present state without action; pass/fail verdicts use the
achieved minimum distance over a recorded trajectory instead.
"""

from __future__ import annotations

import numpy as np

from mvff.units import body_to_ne_velocity, course_to_velocity, kn_to_nm_per_min

# |v|^2 below this (in (nm/min)^2) counts as no relative motion: |v| < 1e-6 nm/min (6e-5 kn),
# far below any speed a ship model produces, yet well above float round-off of knot inputs.
ZERO_REL_SPEED_SQ_NM2_PER_MIN2 = 1e-12


def cpa(rel_north_nm, rel_east_nm, rel_vn_nm_per_min, rel_ve_nm_per_min, *,
        zero_speed_sq=ZERO_REL_SPEED_SQ_NM2_PER_MIN2):
    """(tcpa_min, dcpa_nm) of a target at relative position r moving with relative velocity v.

    Arguments broadcast against each other; results are float arrays of the broadcast shape.
    """
    rn, re, vn, ve = np.broadcast_arrays(
        *(np.asarray(a, dtype=float) for a in (rel_north_nm, rel_east_nm, rel_vn_nm_per_min, rel_ve_nm_per_min))
    )
    vv = vn * vn + ve * ve
    moving = vv > zero_speed_sq
    # The safe denominator keeps the division warning-free where there is no relative motion.
    tcpa_min = np.where(moving, -(rn * vn + re * ve) / np.where(moving, vv, 1.0), 0.0)
    dcpa_nm = np.hypot(rn + tcpa_min * vn, re + tcpa_min * ve)
    return tcpa_min, dcpa_nm


def cpa_from_courses(own_north_nm, own_east_nm, own_course_deg, own_speed_kn,
                     tgt_north_nm, tgt_east_nm, tgt_course_deg, tgt_speed_kn):
    """(tcpa_min, dcpa_nm) from positions (nm), compass courses (deg) and speeds (kn)."""
    v_own = course_to_velocity(own_course_deg, own_speed_kn)
    v_tgt = course_to_velocity(tgt_course_deg, tgt_speed_kn)
    rel_v = v_tgt - v_own  # trailing axis is (north, east); leading axes broadcast as the inputs do
    return cpa(
        np.subtract(tgt_north_nm, own_north_nm),
        np.subtract(tgt_east_nm, own_east_nm),
        rel_v[..., 0],
        rel_v[..., 1],
    )


def cpa_from_states(own_north_nm, own_east_nm, own_heading_deg, own_surge_kn, own_sway_kn,
                    tgt_north_nm, tgt_east_nm, tgt_course_deg, tgt_speed_kn, own_drift_kn=None, *,
                    tgt_velocity=None):
    """(tcpa_min, dcpa_nm) from a recorded own-ship state (heading, body-fixed surge and sway in
    kn: the velocity through the water, which includes the sway drift) and target course and
    speed. own_drift_kn: (north, east) current + wind drift in kn (mvff.world.environment), added
    to give the velocity over ground; None in still water. tgt_velocity: `course_to_velocity`
    of that course and speed when the caller has it already (the same numbers), else None."""
    own_vn, own_ve = body_to_ne_velocity(own_heading_deg, kn_to_nm_per_min(np.asarray(own_surge_kn, dtype=float)),
                                         kn_to_nm_per_min(np.asarray(own_sway_kn, dtype=float)))
    if own_drift_kn is not None:
        own_vn = own_vn + kn_to_nm_per_min(np.asarray(own_drift_kn[0], dtype=float))
        own_ve = own_ve + kn_to_nm_per_min(np.asarray(own_drift_kn[1], dtype=float))
    v_tgt = course_to_velocity(tgt_course_deg, tgt_speed_kn) if tgt_velocity is None else tgt_velocity
    return cpa(
        np.subtract(tgt_north_nm, own_north_nm),
        np.subtract(tgt_east_nm, own_east_nm),
        v_tgt[..., 0] - own_vn,
        v_tgt[..., 1] - own_ve,
    )
