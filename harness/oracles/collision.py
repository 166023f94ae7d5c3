"""The collision rule: a signed clearance per (run, target, step), collided where it is <= 0.

Three rules (`CollisionRule`, chosen in the oracle profile's `[collision]` table):
- centre-distance: clearance = range between the centres - collision_dist_nm (ships as points;
  the rule of every profile before ship size existed);
- hull-overlap: each ship is a rectangle of its length and beam centred on its position, laid
  along its heading (own ship: the recorded heading; a target: its recorded course, north for a
  static obstacle). clearance = the distance between the two rectangles when they are apart,
  minus the smallest penetration depth (separating-axis theorem) when they overlap;
- ship-domain: an ellipse centred on own ship with semi-axes domain_ahead_lengths x L along its
  heading and domain_abeam_lengths x L across (L = own ship's length; Fujii's open-sea domain
  is 4 L x 1.6 L). clearance = range - the domain's radius on the bearing of the target's centre.

A ship without length_m / beam_m in its scenario gets the profile's assumed size. Everything is
vectorised over (N, M, T); the rectangle distance, which costs 32 point-segment distances, is
evaluated exactly only at the steps where it can be the minimum or can be <= 0 (range <= the
run's minimum range + both half-diagonals); elsewhere the clearance holds the lower bound
range - both half-diagonals, which exceeds the minimum and is > 0 there.
"""

from __future__ import annotations

import numpy as np

from harness.oracles.config import CollisionRule, OracleConfig
from mvff.sim.trajectory import Trajectory
from mvff.units import m_to_nm


def hull_sizes_m(traj: Trajectory, config: OracleConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(own length (N,), own beam (N,), target length (N, M), target beam (N, M)) in metres; the
    profile's assumed size where a scenario gives none (and for padding slots)."""
    col = config.collision
    n, m = traj.n_scenarios, traj.max_targets
    own_l = np.full(n, col.assumed_length_m)
    own_b = np.full(n, col.assumed_beam_m)
    tgt_l = np.full((n, m), col.assumed_length_m)
    tgt_b = np.full((n, m), col.assumed_beam_m)
    for i, s in enumerate(traj.scenarios):
        if s.own_ship.length_m is not None:
            own_l[i], own_b[i] = s.own_ship.length_m, s.own_ship.beam_m
        for j, ob in enumerate(s.obstacles):
            if ob.length_m is not None:
                tgt_l[i, j], tgt_b[i, j] = ob.length_m, ob.beam_m
    return own_l, own_b, tgt_l, tgt_b


def _corners(north, east, heading_deg, half_l, half_b) -> np.ndarray:
    """(..., 4, 2) rectangle corners (north, east), in order around the rectangle."""
    h = np.radians(heading_deg)[..., None]
    c, s = np.cos(h), np.sin(h)
    along = np.array([1.0, 1.0, -1.0, -1.0]) * half_l[..., None]
    across = np.array([1.0, -1.0, -1.0, 1.0]) * half_b[..., None]
    # Heading h: forward = (cos h, sin h) in (north, east), starboard = (-sin h, cos h).
    cn = north[..., None] + along * c - across * s
    ce = east[..., None] + along * s + across * c
    return np.stack([cn, ce], axis=-1)


def _point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    ab = b - a
    t = np.clip(np.sum((p - a) * ab, axis=-1) / np.maximum(np.sum(ab * ab, axis=-1), 1e-300), 0.0, 1.0)
    closest = a + t[..., None] * ab
    return np.hypot(*np.moveaxis(p - closest, -1, 0))


def rectangle_clearance_nm(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Signed clearance between rectangles with corners a, b (K, 4, 2): their distance when apart,
    minus the smallest penetration depth along the four edge normals when they overlap."""
    edges_a = np.roll(a, -1, axis=-2) - a
    edges_b = np.roll(b, -1, axis=-2) - b
    axes = np.concatenate([edges_a[:, :2], edges_b[:, :2]], axis=1)             # (K, 4, 2)
    axes = axes / np.maximum(np.hypot(axes[..., 0], axes[..., 1]), 1e-300)[..., None]
    proj_a = np.einsum("kad,kcd->kac", axes, a)                                   # (K, 4 axes, 4 corners)
    proj_b = np.einsum("kad,kcd->kac", axes, b)
    gap = np.maximum(proj_b.min(-1) - proj_a.max(-1), proj_a.min(-1) - proj_b.max(-1))
    largest_gap = gap.max(-1)
    # Apart: the nearest points are a corner of one rectangle and an edge of the other.
    a_next, b_next = np.roll(a, -1, axis=-2), np.roll(b, -1, axis=-2)
    d_ab = _point_segment_distance(a[:, :, None, :], b[:, None, :, :], b_next[:, None, :, :])
    d_ba = _point_segment_distance(b[:, :, None, :], a[:, None, :, :], a_next[:, None, :, :])
    distance = np.minimum(d_ab.min(axis=(1, 2)), d_ba.min(axis=(1, 2)))
    return np.where(largest_gap > 0.0, distance, largest_gap)


def _hull_clearance(traj: Trajectory, dist: np.ndarray, valid: np.ndarray, config: OracleConfig) -> np.ndarray:
    own_l, own_b, tgt_l, tgt_b = (m_to_nm(x) for x in hull_sizes_m(traj, config))
    n, m, t = dist.shape
    own_reach = 0.5 * np.hypot(own_l, own_b)[:, None, None]
    tgt_reach = 0.5 * np.hypot(tgt_l, tgt_b)[:, :, None]
    bound = dist - own_reach - tgt_reach
    min_dist = np.min(np.where(valid, dist, np.inf), axis=-1, keepdims=True)
    exact = valid & (dist <= min_dist + own_reach + tgt_reach)
    i, j, k = np.nonzero(exact)
    if i.size:
        static = traj.target_static()[i, j]
        tgt_heading = np.where(static, 0.0, traj.target_course_deg[i, j, k])
        own = _corners(traj.own_north_nm[i, k], traj.own_east_nm[i, k], traj.own_heading_deg[i, k],
                       own_l[i] / 2, own_b[i] / 2)
        tgt = _corners(traj.target_north_nm[i, j, k], traj.target_east_nm[i, j, k], tgt_heading,
                       tgt_l[i, j] / 2, tgt_b[i, j] / 2)
        bound = bound.copy()
        bound[i, j, k] = rectangle_clearance_nm(own, tgt)
    return bound


def _domain_clearance(traj: Trajectory, dist: np.ndarray, config: OracleConfig) -> np.ndarray:
    col = config.collision
    own_l = m_to_nm(hull_sizes_m(traj, config)[0])[:, None, None]
    ahead, abeam = col.domain_ahead_lengths * own_l, col.domain_abeam_lengths * own_l
    bearing = np.arctan2(traj.target_east_nm - traj.own_east_nm[:, None, :],
                         traj.target_north_nm - traj.own_north_nm[:, None, :])
    rel = bearing - np.radians(traj.own_heading_deg)[:, None, :]
    radius = ahead * abeam / np.hypot(abeam * np.cos(rel), ahead * np.sin(rel))
    return dist - radius


def collision_clearance_nm(traj: Trajectory, dist_nm: np.ndarray, valid: np.ndarray,
                           config: OracleConfig) -> np.ndarray:
    """(N, M, T) signed clearance under the profile's collision rule, nm; NaN where not valid.
    `dist_nm`, `valid`: the centre ranges and valid steps of `harness.oracles.analysis`."""
    rule = config.collision.rule
    if rule is CollisionRule.CENTRE_DISTANCE:
        clearance = dist_nm - config.collision_dist_nm
    elif rule is CollisionRule.HULL_OVERLAP:
        clearance = _hull_clearance(traj, dist_nm, valid, config)
    else:
        clearance = _domain_clearance(traj, dist_nm, config)
    return np.where(valid, clearance, np.nan)


def min_clearance_nm(traj: Trajectory, dist_nm: np.ndarray, valid: np.ndarray,
                     config: OracleConfig) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(clearance (N, M, T), its minimum over valid steps (N, M; NaN for padding), the first step
    with clearance <= 0 (N, M; 0 where none))."""
    clearance = collision_clearance_nm(traj, dist_nm, valid, config)
    filled = np.where(valid, clearance, np.inf)
    least = filled.min(axis=-1)
    present = valid.any(axis=-1)
    hit = valid & (np.nan_to_num(clearance, nan=np.inf) <= 0.0)
    return clearance, np.where(present, least, np.nan), np.argmax(hit, axis=-1)
