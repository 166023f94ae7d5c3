"""Closest point of approach with constant velocities (REFERENCE.md section 2), vectorised.

Used only when the caller does not supply DCPA/TCPA: storage must not depend on the metrics code.
"""

from __future__ import annotations

import numpy as np

from mvff.units import course_to_velocity, kn_to_nm_per_min

# Relative speeds below this (nm/min)^2 (about 6e-5 kn) count as "no relative motion": the ratio
# -(r.v)/(v.v) is then dominated by rounding, and the range stays |r| anyway.
REL_SPEED_SQ_EPS = 1e-12


def own_velocity_nm_per_min(heading_deg, surge_kn, sway_kn) -> np.ndarray:
    """(..., 2) north/east velocity over ground from body-fixed surge (fwd) and sway (starboard)."""
    psi = np.radians(np.asarray(heading_deg, dtype=float))
    u = kn_to_nm_per_min(np.asarray(surge_kn, dtype=float))
    v = kn_to_nm_per_min(np.asarray(sway_kn, dtype=float))
    return np.stack([u * np.cos(psi) - v * np.sin(psi), u * np.sin(psi) + v * np.cos(psi)], axis=-1)


def cpa(rel_north_nm, rel_east_nm, rel_vn_nm_per_min, rel_ve_nm_per_min) -> tuple[np.ndarray, np.ndarray]:
    """(dcpa_nm, tcpa_min) for target-minus-own position and velocity arrays of any shape.

    TCPA = -(r.v)/(v.v), DCPA = |r + TCPA v|; where v.v ~ 0, TCPA = 0 and DCPA = |r|.
    A negative TCPA means the CPA lies in the past.
    """
    rn = np.asarray(rel_north_nm, dtype=float)
    re_ = np.asarray(rel_east_nm, dtype=float)
    vn = np.asarray(rel_vn_nm_per_min, dtype=float)
    ve = np.asarray(rel_ve_nm_per_min, dtype=float)
    vv = vn * vn + ve * ve
    moving = vv > REL_SPEED_SQ_EPS
    tcpa = np.where(moving, -(rn * vn + re_ * ve) / np.where(moving, vv, 1.0), 0.0)
    dcpa = np.hypot(rn + tcpa * vn, re_ + tcpa * ve)
    return dcpa, tcpa


def cpa_from_states(own_north_nm, own_east_nm, own_heading_deg, own_surge_kn, own_sway_kn,
                    tgt_north_nm, tgt_east_nm, tgt_course_deg, tgt_speed_kn) -> tuple[np.ndarray, np.ndarray]:
    """(dcpa_nm, tcpa_min) from own-ship and target states of matching shapes."""
    v_own = own_velocity_nm_per_min(own_heading_deg, own_surge_kn, own_sway_kn)
    v_tgt = course_to_velocity(tgt_course_deg, tgt_speed_kn)
    return cpa(
        np.asarray(tgt_north_nm) - np.asarray(own_north_nm),
        np.asarray(tgt_east_nm) - np.asarray(own_east_nm),
        v_tgt[..., 0] - v_own[..., 0],
        v_tgt[..., 1] - v_own[..., 1],
    )
