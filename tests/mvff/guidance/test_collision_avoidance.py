"""MVFF's obstacle premises and its collision-avoidance offset (mvff.guidance.collision_avoidance):
the premises of the participating pairs alone equal those of every pair, to the bit, and both
follow the module's definitions."""

from __future__ import annotations

import numpy as np
import pytest

from mvff.fuzzy.rulebase import load_rule_base
from mvff.guidance.collision_avoidance import (
    STATIC_SPEED_NM_PER_MIN,
    collision_avoidance_offset,
    obstacle_premises,
)
from mvff.sim.context import SimContext
from mvff.units import wrap_180


def _situation(rng: np.random.Generator, n: int, m: int):
    """n own ships and m obstacle slots each: positions within 8 nm, speeds up to 0.4 nm/min,
    some obstacles static (zero velocity), one sitting on its own ship (range 0)."""
    own_pos = rng.uniform(-5.0, 5.0, (n, 2))
    own_psi = rng.uniform(-np.pi, np.pi, n)
    own_vel = rng.uniform(-0.3, 0.3, (n, 2))
    tgt_pos = own_pos[:, None, :] + rng.uniform(-8.0, 8.0, (n, m, 2))
    tgt_vel = rng.uniform(-0.4, 0.4, (n, m, 2))
    tgt_vel[rng.random((n, m)) < 0.25] = 0.0
    if n and m:
        tgt_pos[0, 0] = own_pos[0]
    return own_pos, own_psi, own_vel, tgt_pos, tgt_vel


def _defined(own_pos, own_psi, own_vel, tgt_pos, tgt_vel, phi_from):
    """(d, v_rel, theta, phi, closing) of every pair, written out from the module's definitions
    (the form these premises had before they were computed per participating pair)."""
    rel = tgt_pos - own_pos[:, None, :]
    d = np.hypot(rel[..., 0], rel[..., 1])
    psi_deg = np.degrees(own_psi)[:, None]
    theta = wrap_180(np.degrees(np.arctan2(rel[..., 1], rel[..., 0])) - psi_deg)
    rel_vel = tgt_vel - own_vel[:, None, :]
    v_rel = np.hypot(rel_vel[..., 0], rel_vel[..., 1])
    moving = np.hypot(tgt_vel[..., 0], tgt_vel[..., 1]) > STATIC_SPEED_NM_PER_MIN
    motion = np.where(moving[..., None], tgt_vel, rel_vel)
    course = np.degrees(np.arctan2(motion[..., 1], motion[..., 0]))
    flip = np.where(np.asarray(phi_from, dtype=bool), 180.0, 0.0)
    phi = wrap_180(course + (flip[:, None] if flip.ndim else flip) - psi_deg)
    range_rate = (rel * rel_vel).sum(axis=-1)
    closing = -range_rate / np.where(d > 0.0, d, 1.0)
    return d, v_rel, theta, phi, closing, range_rate < 0.0


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("m", [0, 1, 3])
def test_masked_premises_equal_every_pairs_to_the_bit_and_the_definitions(seed, m):
    rng = np.random.default_rng(seed)
    n = 40
    args = _situation(rng, n, m)
    for phi_from in (True, False, rng.random(n) < 0.5):
        premises = obstacle_premises(*args, phi_from)
        d, v_rel, theta, phi, closing, approaching = _defined(*args, phi_from)
        assert _same_bits(premises.d_obs_nm, d) and _same_bits(premises.approaching, approaching)
        assert _same_bits(premises.v_rel_nm_per_min, v_rel) and _same_bits(premises.theta_deg, theta)
        assert _same_bits(premises.phi_deg, phi) and _same_bits(premises.closing_nm_per_min, closing)
        mask = rng.random((n, m)) < 0.3
        got = premises.at(mask)
        for full, part in zip((d, v_rel, theta, phi, closing), got):
            assert _same_bits(part, full[mask])
        assert all(a.size == 0 for a in premises.at(np.zeros((n, m), dtype=bool)))


def _offset_by_definition(premises_full, present, radius, rules, rows):
    """collision_avoidance_offset computed from every pair's premises (its form before)."""
    d, v_rel_abs, theta, phi, closing, approaching = premises_full
    active = present & approaching & (d <= radius[:, None])
    offsets = np.zeros(active.shape)
    if active.any():
        r = np.broadcast_to(rows[:, None], active.shape)[active]
        v_rel = np.where(rules.closing_rows(r), closing[active], v_rel_abs[active])
        offsets[active] = rules.psi_ca_deg(d[active], v_rel, theta[active], phi[active], r)
    psi_ca = np.where(active, offsets, -np.inf).max(axis=1, initial=-np.inf)
    any_active = active.any(axis=1)
    return np.radians(np.where(any_active, psi_ca, 0.0)), any_active


@pytest.mark.parametrize("rule_base", ["identified", "ruspini"])
def test_offset_from_the_participating_pairs_equals_the_offset_from_every_pair(rule_base):
    rules = SimContext(rules=load_rule_base(rule_base)).rules
    rng = np.random.default_rng(7)
    n, m = 300, 3
    args = _situation(rng, n, m)
    present = rng.random((n, m)) < 0.7
    radius = np.full(n, 4.0)
    rows = np.zeros(n, dtype=np.intp)
    phi_from = rules.phi_from_rows(rows)
    psi_ca, avoiding = collision_avoidance_offset(obstacle_premises(*args, phi_from), present, radius, rules, rows)
    want_psi, want_avoiding = _offset_by_definition(_defined(*args, phi_from), present, radius, rules, rows)
    assert avoiding.any() and not avoiding.all()       # both branches taken
    assert _same_bits(avoiding, want_avoiding) and _same_bits(psi_ca, want_psi)
