"""Fuzzy COLREG collision avoidance of MVFF (Section 4): psi_ca from the 210 rules of eq. (7).

Premises for each obstacle, computed in the own ship's frame:
    d_obs  range to the obstacle, nm
    v_rel  |v_obstacle - v_own| over ground, nm/min ("absolute value of the relative velocity"),
           or the closing speed -d(range)/dt, as the rule base's `v_rel_reading` says
    theta  relative bearing of the obstacle from own heading, deg, + = starboard (Fig. 14)
    phi    the direction the obstacle comes from, relative to own heading, deg, + = starboard:
           wrap(course_obstacle + 180 - heading_own). This reading makes every caption of
           Figs. 24-29 true ("approaching from the right" for a target heading north across an
           eastbound ship is phi = +90 = RS), and the worked example ("approaching from Left Side"
           for phi = LS).
Static obstacles (decided here; the paper is silent): v_rel = own speed over ground (the
relative velocity is -v_own) and phi is taken from the relative velocity: relative to the ship
a fixed object comes from dead ahead (phi = F under the "from" convention).

An obstacle takes part only while it is inside the collision-avoidance circle of radius r
(4 nm in the paper) and still approaching (range rate < 0, i.e. TCPA > 0): once it is passing,
rule 3 of Section 4 ("not applied when passing action ... is detected") drops it.

Several obstacles (decided here; the paper is silent): every consequent of Table 1 is a
starboard alteration >= 0, and the largest one demanded by any participating obstacle is taken,
psi_ca = max_i psi_ca_i. This keeps the turn direction of the paper (always starboard) and never
turns less than a single obstacle alone would ask for.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mvff.fuzzy.rulebase import RuleBase
from mvff.units import wrap_180

STATIC_SPEED_NM_PER_MIN = 1e-6


@dataclass(frozen=True)
class ObstaclePremises:
    """The premises of every (scenario, obstacle) pair, (N, M) each.

    Range, range rate and `approaching` are computed for every pair: they decide which pairs take
    part. The bearing, the direction the obstacle comes from and the two speeds are read only for
    those (`collision_avoidance_offset`), so `at(mask)` computes them for the masked pairs alone
    (in MVFF's 10,000-encounter campaign about a quarter of the pairs: half of the slots hold a
    target, and half of those are inside the circle and approaching at a given step); the
    properties give them for every pair. Both compute each pair's value with the same operations
    on the same inputs, so the values are the same to the bit (and the north/east components are
    read through views with the same element stride as the full ones', so numpy takes the same
    loop for the arctan2 and hypot of both)."""

    d_obs_nm: np.ndarray       # (N, M)
    approaching: np.ndarray    # (N, M) bool, range rate < 0
    range_rate: np.ndarray     # (N, M) d(range)/dt x range, nm^2/min (its sign and the closing speed)
    rel: np.ndarray            # (N, M, 2) obstacle - own position, north/east
    rel_vel: np.ndarray        # (N, M, 2) obstacle - own velocity
    tgt_vel: np.ndarray        # (N, M, 2) obstacle velocity
    psi_deg: np.ndarray        # (N,) own heading, deg
    flip_deg: np.ndarray       # (N,) 180 under the "from" convention, else 0

    def at(self, mask: np.ndarray | None = None) -> tuple[np.ndarray, ...]:
        """(d_obs, v_rel, theta, phi, closing) of the pairs a boolean (N, M) `mask` selects, in
        its order (None: every pair, as (N, M) arrays)."""
        n, m = self.d_obs_nm.shape
        if mask is None:
            pick = np.arange(n * m)
        else:
            pick = np.flatnonzero(mask)
        row = pick // m if m else pick
        d, rate = self.d_obs_nm.reshape(-1)[pick], self.range_rate.reshape(-1)[pick]
        rel, rel_vel = self.rel.reshape(-1, 2)[pick], self.rel_vel.reshape(-1, 2)[pick]
        tgt_vel = self.tgt_vel.reshape(-1, 2)[pick]
        psi_deg, flip = self.psi_deg[row], self.flip_deg[row]
        theta = wrap_180(np.degrees(np.arctan2(rel[:, 1], rel[:, 0])) - psi_deg)
        v_rel = np.hypot(rel_vel[:, 0], rel_vel[:, 1])
        speed = np.hypot(tgt_vel[:, 0], tgt_vel[:, 1])
        # A static obstacle has no course of its own: it moves relative to the ship along -v_own.
        moving = speed > STATIC_SPEED_NM_PER_MIN
        motion = np.where(moving[:, None], tgt_vel, rel_vel)
        course = np.degrees(np.arctan2(motion[:, 1], motion[:, 0]))
        phi = wrap_180(course + flip - psi_deg)
        closing = -rate / np.where(d > 0.0, d, 1.0)
        out = (d, v_rel, theta, phi, closing)
        return out if mask is not None else tuple(a.reshape(n, m) for a in out)

    @property
    def v_rel_nm_per_min(self) -> np.ndarray:
        return self.at()[1]

    @property
    def theta_deg(self) -> np.ndarray:
        return self.at()[2]

    @property
    def phi_deg(self) -> np.ndarray:
        return self.at()[3]

    @property
    def closing_nm_per_min(self) -> np.ndarray:   # -d(range)/dt
        return self.at()[4]


def obstacle_premises(own_pos: np.ndarray, own_psi: np.ndarray, own_vel: np.ndarray,
                      tgt_pos: np.ndarray, tgt_vel: np.ndarray, phi_from: bool | np.ndarray = True
                      ) -> ObstaclePremises:
    """own_pos, own_vel (N, 2); own_psi (N,); tgt_pos, tgt_vel (N, M, 2); all north/east.

    phi_from (scalar or per scenario (N,)): phi is the direction the obstacle comes from (True)
    or the direction it moves toward (False), both relative to own heading (`phi_convention`).
    """
    rel = tgt_pos - own_pos[:, None, :]
    d = np.hypot(rel[..., 0], rel[..., 1])
    n = d.shape[0]
    flip = np.broadcast_to(np.where(np.asarray(phi_from, dtype=bool), 180.0, 0.0), (n,))
    rel_vel = tgt_vel - own_vel[:, None, :]
    range_rate = (rel * rel_vel).sum(axis=-1)
    return ObstaclePremises(d, range_rate < 0.0, range_rate, rel, rel_vel,
                            np.ascontiguousarray(tgt_vel, dtype=float), np.degrees(own_psi), flip)


def collision_avoidance_offset(premises: ObstaclePremises, present: np.ndarray,
                               ca_radius_nm: np.ndarray, rules: RuleBase, rule_rows: np.ndarray | None = None
                               ) -> tuple[np.ndarray, np.ndarray]:
    """(psi_ca rad, any obstacle participating) per scenario; rule_rows (N,): each scenario's
    row in a stack of rule bases (ignored by a single rule base)."""
    active = present & premises.approaching & (premises.d_obs_nm <= ca_radius_nm[:, None])
    offsets = np.zeros(active.shape)
    if active.any():
        rows = np.broadcast_to((np.zeros(active.shape[0], dtype=np.intp) if rule_rows is None
                                else rule_rows)[:, None], active.shape)[active]
        d, v_abs, theta, phi, closing = premises.at(active)
        v_rel = np.where(rules.closing_rows(rows), closing, v_abs)
        offsets[active] = rules.psi_ca_deg(d, v_rel, theta, phi, rows)
    psi_ca_deg = np.where(active, offsets, -np.inf).max(axis=1, initial=-np.inf)
    any_active = active.any(axis=1)
    return np.radians(np.where(any_active, psi_ca_deg, 0.0)), any_active
