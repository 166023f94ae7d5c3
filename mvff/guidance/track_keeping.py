"""Track keeping of MVFF (Sections 2-3): eq. (1)-(3), the alpha/beta rules (6), regions, escape.

    F_a = alpha e_a                      e_a: unit vector to the next waypoint            (1)
    F_p = beta e_p                       e_p: unit normal of the track, toward it         (2)
    psi_tk = angle(S F_a + (Max - S) F_p)   mode number S in [0, Max]                     (3)

Regions (Fig. 9, 19): within the safe-region width H of the track (10 nm in the paper) alpha and
beta come from the rules (6) over d = |cross-track distance|; beyond it the ship is in the
danger region and the escape mode of Fig. 10 applies: alpha = 0, beta = 1 and the heading is
angle(F_p), perpendicular to the track. Fig. 10 routes the escape mode straight to course
keeping, bypassing the track-keeping (mode-number) block, so the escape heading does not depend
on S: otherwise S = Max would leave a zero vector exactly where a quick escape is wanted.
The paper's danger region is 5 nm wide beyond the safe region; a ship farther out still escapes.

e_p is taken perpendicular to the desired track (Fig. 6: "a force component perpendicular to the
desired track"), not to e_a; the two agree on the track.

Where the weighted sum is the zero vector (S = 0 inside the flat core of Near, where beta = 0)
the heading is that of e_a: the limit of (3) as S -> 0+.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from mvff.fuzzy.rulebase import RuleBase
from mvff.guidance.route import LegGeometry

ZERO_VECTOR = 1e-12


def track_keeping_heading(pos: np.ndarray, geom: LegGeometry, mode_number: np.ndarray,
                          mode_max: np.ndarray, safe_width_nm: np.ndarray, rules: RuleBase,
                          rule_rows: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(psi_tk rad, escape mode flag) for each scenario."""
    to_wp = geom.end - pos
    dist_wp = np.hypot(to_wp[:, 0], to_wp[:, 1])
    e_a = to_wp / np.where(dist_wp > 0.0, dist_wp, 1.0)[:, None]
    starboard_normal = np.stack([-geom.direction[:, 1], geom.direction[:, 0]], axis=1)
    e_p = -np.sign(geom.cross_nm)[:, None] * starboard_normal
    d_nm = np.abs(geom.cross_nm)
    escape = d_nm > safe_width_nm
    d_fraction = np.minimum(d_nm / safe_width_nm, 1.0)
    rows = np.zeros(d_fraction.shape, dtype=np.intp) if rule_rows is None else rule_rows
    alpha, beta = rules.alpha_beta(d_fraction, rows)
    weight_a = np.where(escape, 0.0, mode_number * alpha)
    weight_p = np.where(escape, 1.0, (mode_max - mode_number) * beta)
    vec = weight_a[:, None] * e_a + weight_p[:, None] * e_p
    return _heading(vec, e_a), escape


def _heading(vec: np.ndarray, e_a: np.ndarray) -> np.ndarray:
    """angle(vec) (rad), that of e_a where vec is the zero vector (module doc)."""
    zero = np.hypot(vec[:, 0], vec[:, 1]) < ZERO_VECTOR
    vec = np.where(zero[:, None], e_a, vec)
    return np.arctan2(vec[:, 1], vec[:, 0])


def track_keeping_heading_compiled(pos: np.ndarray, geom: LegGeometry, mode_number: np.ndarray,
                                   mode_max: np.ndarray, safe_width_nm: np.ndarray, rules,
                                   rule_rows: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """`track_keeping_heading`, the same bits, with its arithmetic as one compiled loop over the
    rows (mvff/guidance/_track_keeping_loop.py) where the rules allow it (`compiles`), else that
    numpy form itself. The navigators call this one; the numpy form stays the reference.

    The numpy form costs about 25 array operations and two fuzzy calls per guidance step, each a
    few microseconds of overhead on a few hundred rows; the loop does each row's unit vectors,
    alpha and beta rules and weighted sum in registers. Bit-identity on every CPU
    (tests/mvff/guidance/test_track_keeping_compiled.py, random rows of every packaged rule
    base, zeros, NaN, the escape and zero-vector cases) follows from the same operations in the
    same order: hypot and arctan2 stay numpy's, called on the arrays before and after the loop
    (on CPUs with AVX-512 numpy's are not the C library's that numba would call); np.sign,
    np.minimum and np.where are written out with their zero and NaN cases; the one-input
    alpha/beta controllers are evaluated as `mvff.fuzzy._loop.sugeno_loop` evaluates them, term
    by term in order."""
    if not compiles(rules):
        return track_keeping_heading(pos, geom, mode_number, mode_max, safe_width_nm, rules, rule_rows)
    n = pos.shape[0]
    for name, a in (("mode_number", mode_number), ("mode_max", mode_max), ("safe_width_nm", safe_width_nm),
                    ("cross_nm", geom.cross_nm)):
        if np.shape(a) != (n,):
            raise ValueError(f"track keeping: {name} must have shape ({n},), got {np.shape(a)}")
    if np.shape(geom.end) != (n, 2) or np.shape(geom.direction) != (n, 2):
        raise ValueError(f"track keeping: the leg's end and direction must have shape ({n}, 2)")
    to_wp = geom.end - pos
    dist_wp = np.hypot(to_wp[:, 0], to_wp[:, 1])
    vec, e_a, escape = np.empty((n, 2)), np.empty((n, 2)), np.empty(n, dtype=bool)
    a_header, a_fast, a_table = rules.track_alpha.one_input_form
    b_header, b_fast, b_table = rules.track_beta.one_input_form
    _kernel()(_c(to_wp), dist_wp, _c(geom.direction), _c(geom.cross_nm), _c(mode_number), _c(mode_max),
              _c(safe_width_nm), a_header, a_fast, a_table, b_header, b_fast, b_table, vec, e_a, escape)
    return _heading(vec, e_a), escape


def compiles(rules) -> bool:
    """Whether the compiled loop takes these rules: one rule base (a stack of several evaluates
    its rules with its own engine) whose alpha and beta controllers have one input each."""
    return isinstance(rules, RuleBase) and all(len(c.inputs) == 1 for c in (rules.track_alpha, rules.track_beta))


def _c(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=float)


@lru_cache(maxsize=1)
def _kernel():
    """The compiled loop, built (or loaded from numba's cache) on first use."""
    from mvff.guidance._track_keeping_loop import track_keeping_kernel
    return track_keeping_kernel
