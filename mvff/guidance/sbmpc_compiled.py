"""SB-MPC's prediction and cost as one compiled loop (numba), to the bit the numpy form's.

The numpy form (mvff.guidance.sbmpc: `predict_own`, `hazard`) builds (N, K, M, J) arrays and,
with the route following in the prediction (SB-MPC version 2), calls MVFF's track keeping once
per horizon sample on (N, K) positions: 40 array passes of geometry, two fuzzy evaluations and
an arctan2 per decision, each a few microseconds of numpy overhead on arrays of a few thousand
elements. The kernel (mvff/guidance/_sbmpc_loop.py) follows one scenario and candidate through
the horizon in registers: the first-order course and speed responses, the trapezoidal
positions, the track keeping at each predicted position (leg geometry, the alpha/beta rules,
eq. (3)) and, at each sample, every target's collision risk and COLREG indicator, keeping only
each target's running maximum. Nothing of size K x M x J is ever stored.

Everything the route following reads is data (`RouteFollowing`: the active legs, the mode
numbers, the region widths and one rule base), so the whole of H_k is in the kernel: nothing of
the prediction is split off to Python. What stays in numpy is what is (N,) or (N, J) and computed
once per decision (the exponential lags, the initial velocity, the time weighting, the target
speeds) and the transitional cost f, (N, K) arithmetic.

Bit-identity with the numpy form (tests/mvff/guidance/test_sbmpc_compiled.py checks the costs
and the choices bit for bit on random batches, both predictions and packaged rule bases; the
regression replay and the nightly baseline check whole runs) follows from doing the same
floating-point operations in the same order:
- every array expression of the numpy form is written out as the same scalar expression, with
  its operands in the same order (no algebraic rewriting, no fused multiply-add: numba does not
  contract without fast-math);
- the lags and the initial velocity are the numpy form's own exp/cos/sin arrays, passed in;
- the fuzzy alpha/beta rules are evaluated as the compiled Sugeno loop (mvff/fuzzy/_loop.py)
  evaluates a one-input controller: its `_memberships` expression, then the weighted average of
  the firing terms (written out in the loop: calling a function that takes the term arrays cost
  about 300 ns per sample, more than the rest of the sample);
- np.hypot, np.cos, np.sin and np.arctan2 call the C library's functions, as numba's math
  functions do; x ** q follows numpy's special cases (q = 2: x * x, q = 0.5: sqrt), C pow
  otherwise; np.maximum, np.minimum and np.sign are written out with their NaN and zero cases.
A batch that the kernel cannot take stays with the numpy form (`compiles`): route following
given as an arbitrary function, or several rule bases stacked (mvff.fuzzy.stack evaluates its
rules with another engine, so its bits are its own).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from mvff.guidance.track_keeping import compiles as track_keeping_compiles
from mvff.units import min_to_s, nm_per_min_to_m_per_s

# A packed one-input controller for the kernel when the prediction holds the course (unused).
_NO_RULES = (np.array([1.0, 1.0, 0.0, 1.0]), np.zeros((4, 1)), np.zeros(1))


def compiles(nominal, params) -> bool:
    """Whether `worst_hazard` takes this prediction (else the numpy form does)."""
    from mvff.guidance.sbmpc import RouteFollowing

    if not params.predict_nominal_course or nominal is None:
        return True
    return isinstance(nominal, RouteFollowing) and track_keeping_compiles(nominal.rules)


def _c(a) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=float)


def worst_hazard(pos, course_rad, speed, chi_d, u_service, course_tc_min, speed_tc_min,
                 tgt_pos, tgt_vel, tgt_present, chi, p, params, nominal=None,
                 transitional=None, order=None) -> np.ndarray:
    """max_i max_t [C R + kappa mu] (B, K) of `candidate_costs`, without the transitional cost.

    Arguments as `candidate_costs` (pos (B, 2), the own-ship arrays (B,), targets (B, M, 2),
    candidates chi, p (K,)); `nominal`: None or a `RouteFollowing` of these B rows (`compiles`).

    transitional: None, or f (B, K), the transitional costs the hazard will be added to. Then
    only the least cost of each row is sought (branch and bound): a row's candidates are costed
    in ascending f, and a candidate is left, its hazard +inf, once its running maximum plus f
    exceeds the least whole cost so far (or equals it at a later index). A cost is hazard + f
    with hazard >= 0 the maximum of the samples so far, and a rounded sum is monotone in its
    terms, so a candidate left cannot be np.argmin's pick of the whole costs: the pick, and the
    hazard of every candidate costed whole, are the bits of the full evaluation (a NaN's payload
    aside, where the guard below costs everything: the running maximum keeps the last NaN in
    sample-then-target order, the numpy form its own). That holds
    while no cost can be NaN (np.argmin would pick the first NaN, perhaps among those left);
    `_bound_is_exact` checks the inputs for that, and where it cannot tell, every candidate
    is costed whole. order (B, K): the order to cost each row's candidates in, any permutation
    (the pick does not depend on it; the default, ascending f, leaves the most)."""
    from mvff.guidance.sbmpc import MIN_RANGE_NM, sample_times_min

    b = pos.shape[0]
    t = sample_times_min(params)
    in_loop = bool(params.predict_nominal_course and nominal is not None)
    # The numpy form's own (B, J) and (B,) arrays, element for element.
    lag_u = np.exp(-t[None, :] / speed_tc_min[:, None])
    gain = 1.0 - np.exp(-params.step_min / course_tc_min)
    lag_c = np.exp(-t[None, :] / course_tc_min[:, None])
    v0n, v0e = speed * np.cos(course_rad), speed * np.sin(course_rad)
    time_weight = 1.0 / (min_to_s(t) / params.risk_time_unit_s) ** params.p
    speed_i = np.hypot(tgt_vel[..., 0], tgt_vel[..., 1])
    moving = nm_per_min_to_m_per_s(speed_i) > params.head_on_min_speed_m_per_s
    scalars = np.array([
        params.d_safe_nm, params.d_close_nm, params.q, params.k_coll, params.kappa,
        nm_per_min_to_m_per_s(1.0) ** 2, MIN_RANGE_NM,
        np.cos(np.radians(params.phi_ahead_deg)), np.cos(np.radians(params.phi_head_on_deg)),
        np.cos(np.radians(params.phi_crossing_deg)), np.cos(np.radians(params.phi_overtaken_deg)),
        np.cos(np.radians(params.phi_passed_deg))], dtype=float)
    if in_loop:
        leg = np.column_stack([nominal.start, nominal.end, nominal.direction])
        mode = np.column_stack([nominal.mode_number, nominal.mode_max, nominal.safe_width_nm])
        alpha, beta = nominal.rules.track_alpha.one_input_form, nominal.rules.track_beta.one_input_form
    else:
        leg, mode, alpha, beta = np.zeros((b, 6)), np.ones((b, 3)), _NO_RULES, _NO_RULES
    # Both rules over one partition (the paper's d): its memberships serve both.
    shared = bool(np.array_equal(alpha[0][[0, 2, 3]], beta[0][[0, 2, 3]]) and np.array_equal(alpha[1], beta[1]))
    prune = transitional is not None and _bound_is_exact(
        (pos, course_rad, chi_d, v0n, v0e, lag_u, lag_c, gain, tgt_pos, tgt_vel, leg, mode, transitional),
        (speed, u_service, speed_i), time_weight, scalars)
    f = transitional if prune else np.zeros((b, chi.size))
    # Ascending f, ties in index order: the cheapest behaviours first give the tightest bound.
    if not prune:
        order = np.zeros((b, chi.size), np.intp)
    elif order is None:
        order = np.argsort(f, axis=1, kind="stable")
    else:
        order = np.asarray(order)
        # The kernel writes out[b, order[b, r]] unchecked: every row must be a permutation.
        if order.shape != (b, chi.size) or not (np.sort(order, axis=1) == np.arange(chi.size)).all():
            raise ValueError(f"order must hold a permutation of the {chi.size} candidates per row, shape "
                             f"{(b, chi.size)}; got shape {order.shape}")
    order = np.ascontiguousarray(order, dtype=np.intp)
    out = np.empty((b, chi.size))
    _kernel()(_c(pos), _c(course_rad), _c(speed), _c(chi_d), _c(v0n), _c(v0e), _c(lag_u), _c(u_service),
              _c(gain), _c(lag_c), _c(chi), _c(p), 0.5 * params.step_min, in_loop, _c(leg), _c(mode),
              alpha[0], beta[0], _c(alpha[2]), _c(beta[2]), alpha[1], beta[1], shared,
              _c(tgt_pos), _c(tgt_vel), np.ascontiguousarray(tgt_present, dtype=bool), _c(speed_i),
              np.ascontiguousarray(moving), _c(t), _c(time_weight), scalars, _c(f), order, prune, out)
    return out


def _bound_is_exact(arrays, speeds, time_weight, scalars) -> bool:
    """Whether no candidate's cost can be NaN, so that leaving candidates keeps np.argmin's pick.

    A sample's value is k_coll rel_sq risk (+ kappa), with rel_sq >= 0 and risk =
    (d_safe / dist)^q w_t, dist >= MIN_RANGE_NM (a NaN position or range gives dist NaN, which
    fails both range tests: value 0, not NaN). With finite inputs and parameters it is NaN only
    as 0 x inf: the risk is at most the bound below, and k_coll rel_sq at most k_coll
    rel_sq_unit (2 v_max)^2. Both finite: no NaN. The parameters are checked too, since a
    `model_copy(update=)` of SBMPCParams is not validated. speeds: the own ship's present and
    service speeds and the targets' speeds (a predicted speed lies between the present one and
    p u_service, p <= 1), the other arrays the kernel reads in `arrays`."""
    d_safe, q, k_coll, rel_sq_unit, min_range = scalars[0], scalars[2], scalars[3], scalars[5], scalars[6]
    if not np.isfinite(scalars).all() or not all(np.isfinite(a).all() for a in (*arrays, *speeds)):
        return False
    v_max = max(float(np.abs(a).max(initial=0.0)) for a in speeds)
    with np.errstate(over="ignore"):
        risk_max = (d_safe / min_range) ** q * float(time_weight.max(initial=0.0))
        rel_max = k_coll * rel_sq_unit * (2.0 * v_max) ** 2
    return bool(np.isfinite(risk_max) and np.isfinite(rel_max) and (time_weight > 0.0).all())


@lru_cache(maxsize=1)
def _kernel():
    """The compiled loop, built (or loaded from numba's cache) on first use."""
    from mvff.guidance._sbmpc_loop import worst_hazard as kernel
    return kernel
