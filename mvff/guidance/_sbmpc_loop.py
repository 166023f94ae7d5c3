"""The compiled form of SB-MPC's prediction and cost (imported on first use: it imports numba).

Module-level functions, so numba caches the machine code on disk (`cache=True`). See
mvff/guidance/sbmpc_compiled.py for what the kernel takes and why its bits equal the numpy
form's (mvff/guidance/sbmpc.py: `predict_own`, `hazard`, `candidate_costs`).
"""

from __future__ import annotations

import math

import numba
import numpy as np


_TWO_PI = 2.0 * np.pi
_ZERO_VECTOR = 1e-12      # mvff.guidance.track_keeping.ZERO_VECTOR


@numba.njit(cache=True, nogil=True)
def _wrap_pi(x):
    # mvff.units.wrap_pi; Python's float modulo is numpy's remainder (sign of the divisor).
    # Inside [0, 2 pi) the remainder is y itself (fmod is exact), so the fmod call, a tenth of
    # the kernel's time when made at every sample, is needed only outside it.
    y = x + np.pi
    if 0.0 <= y < _TWO_PI:
        return y - np.pi
    return y % _TWO_PI - np.pi


@numba.njit(cache=True, nogil=True)
def _sign(x):
    # np.sign: +-1, and a zero (or NaN) as it came.
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return x


@numba.njit(cache=True, nogil=True)
def _power(x, q):
    # numpy's float power: x * x for 2 and sqrt for 0.5 (its special cases), C pow otherwise.
    if q == 2.0:
        return x * x
    if q == 0.5:
        return math.sqrt(x)
    return x ** q


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _track_frame(pn, pe, sn, se, en, ee, dn, de, safe_width):
    """`geometry_on_leg` and the first half of `track_keeping_heading` at (pn, pe) on the leg
    (start s, end e, direction d): (d as a fraction of the safe width, escape, e_a, e_p)."""
    to_n = en - pn
    to_e = ee - pe
    dist_wp = math.hypot(to_n, to_e)
    norm = dist_wp if dist_wp > 0.0 else 1.0
    rel_n = pn - sn
    rel_e = pe - se
    cross = -rel_n * de + rel_e * dn
    s = -_sign(cross)
    dist = abs(cross)
    frac = dist / safe_width
    if not frac <= 1.0 and frac == frac:
        frac = 1.0
    return frac, dist > safe_width, to_n / norm, to_e / norm, s * -de, s * dn


@numba.njit(cache=True, nogil=True)
def _track_heading(wa, wp, ea_n, ea_e, ep_n, ep_e):
    """The second half of `track_keeping_heading`: angle(w_a e_a + w_p e_p), e_a at a zero sum."""
    vn = wa * ea_n + wp * ep_n
    ve = wa * ea_e + wp * ep_e
    # hypot(vn, ve) >= max(|vn|, |ve|): the hypot is needed only below the threshold.
    if not (abs(vn) >= _ZERO_VECTOR or abs(ve) >= _ZERO_VECTOR) and math.hypot(vn, ve) < _ZERO_VECTOR:
        vn = ea_n
        ve = ea_e
    return math.atan2(ve, vn)


@numba.njit(cache=True, nogil=True, error_model="numpy")
def worst_hazard(pos, course, speed, chi_d, v0n, v0e, lag_u, u_service, gain, lag_c, chi, p, half,
                 in_loop, leg, mode, packed_a, packed_b, a_table, b_table, a_fast, b_fast, shared,
                 tgt_pos, tgt_vel, present, speed_i, moving, t, time_weight, scalars, transitional,
                 order, prune, out):
    """max over targets of max over the horizon of [C R + kappa mu] for every scenario and
    candidate, into out (B, K). The shapes and the numpy form each line follows are in
    mvff/guidance/sbmpc_compiled.py.

    prune: the candidates of a row are costed in `order` (B, K) (ascending transitional cost
    f, `transitional` (B, K)), and one is left as soon as it cannot be the first least cost of
    its row (out +inf): see `sbmpc_compiled.worst_hazard` for why the choice is unchanged."""
    d_safe, d_close, q, k_coll, kappa, rel_sq_unit, min_range = (
        scalars[0], scalars[1], scalars[2], scalars[3], scalars[4], scalars[5], scalars[6])
    cos_ahead, cos_head_on, cos_crossing, cos_overtaken, abaft = (
        scalars[7], scalars[8], scalars[9], scalars[10], scalars[11])
    n_samples = t.size
    # A squared range above this is beyond d_safe and d_close whatever hypot rounds to (its
    # error is an ulp, the margin a millionth), so such a sample costs nothing and skips it.
    reach = max(d_safe, d_close)
    reach_sq = reach * reach * (1.0 + 1e-6)
    n_targets = tgt_pos.shape[1]
    mu = np.empty(max(int(packed_a[0]), int(packed_b[0]), 1))
    a_terms, a_stride, a_lo, a_hi = int(packed_a[0]), int(packed_a[1]), packed_a[2], packed_a[3]
    b_terms, b_stride, b_lo, b_hi = int(packed_b[0]), int(packed_b[1]), packed_b[2], packed_b[3]
    # Views taken once: a view made in the loop costs a reference count per sample.
    a_a, a_rise, a_d, a_fall = a_fast[0], a_fast[1], a_fast[2], a_fast[3]
    b_a, b_rise, b_d, b_fall = b_fast[0], b_fast[1], b_fast[2], b_fast[3]
    n_cand = chi.size
    # One candidate at a time through the horizon (its state in registers): the running maximum
    # over the samples and the present targets is the numpy form's max over the horizon, then
    # over the targets (initial 0), since a maximum does not depend on the order it is taken in
    # (a NaN, once come, stays). Either loop order gives the same bits; this one lets a
    # candidate be left part-way.
    for b in range(pos.shape[0]):
        sn, se, en, ee, dn, de = leg[b, 0], leg[b, 1], leg[b, 2], leg[b, 3], leg[b, 4], leg[b, 5]
        mn, mm, sw = mode[b, 0], mode[b, 1], mode[b, 2]
        best = np.inf             # the least cost of the candidates costed whole so far
        best_k = n_cand           # and its index (the first of equal ones, as np.argmin)
        for r in range(n_cand):
            k = order[b, r] if prune else r
            f_k = transitional[b, k]
            worst = 0.0
            # A cost is worst + f with worst >= 0, and a rounded sum is monotone in its terms,
            # so a candidate is out once worst so far + f exceeds the best (or equals it at a
            # later index, which np.argmin would not pick).
            left = prune and (f_k > best or (f_k == best and k > best_k))
            u_cmd = p[k] * u_service[b]
            c = course[b]
            pn = pos[b, 0]
            pe = pos[b, 1]
            vn_prev = v0n[b]
            ve_prev = v0e[b]
            cs_n = 0.0
            cs_e = 0.0
            chi_nom = chi_d[b]
            turn = _wrap_pi(chi_d[b] + chi[k] - course[b])
            for j in range(n_samples):
                if left:
                    break
                spd = u_cmd + (speed[b] - u_cmd) * lag_u[b, j]
                if in_loop:
                    ck = c + _wrap_pi(chi_nom + chi[k] - c) * gain[b]
                else:
                    ck = course[b] + turn * (1.0 - lag_c[b, j])
                c = ck
                cos_c = math.cos(ck)
                sin_c = math.sin(ck)
                von = spd * cos_c
                voe = spd * sin_c
                if in_loop:
                    pnk = pn + half * (vn_prev + von)
                    pek = pe + half * (ve_prev + voe)
                    vn_prev = von
                    ve_prev = voe
                else:
                    # np.cumsum adds in order; north = pos + half (2 cumsum - vel + v0).
                    cs_n = von if j == 0 else cs_n + von
                    cs_e = voe if j == 0 else cs_e + voe
                    pnk = pos[b, 0] + half * (cs_n * 2.0 - von + v0n[b])
                    pek = pos[b, 1] + half * (cs_e * 2.0 - voe + v0e[b])
                pn = pnk
                pe = pek
                speed_o = -1.0        # computed for the first target within d_close (mu needs it)
                for m in range(n_targets):
                    # A target absent at the decision is left out of `out` below: its cost is
                    # not needed (the padding of a batch whose scenarios have fewer targets).
                    if not present[b, m]:
                        continue
                    vin = tgt_vel[b, m, 0]
                    vie = tgt_vel[b, m, 1]
                    ln = (tgt_pos[b, m, 0] + vin * t[j]) - pnk
                    le = (tgt_pos[b, m, 1] + vie * t[j]) - pek
                    if ln * ln + le * le > reach_sq:
                        continue          # costs 0, and worst starts at 0
                    value = 0.0
                    dist = math.hypot(ln, le)
                    if not dist >= min_range:
                        dist = min_range if dist == dist else dist
                    if dist <= d_safe:
                        dvn = von - vin
                        dve = voe - vie
                        rel_sq = rel_sq_unit * (dvn * dvn + dve * dve)
                        risk = _power(d_safe / dist, q) * time_weight[j]
                        value = k_coll * rel_sq * risk
                    # mu = CLOSE and STARBOARD and ...: the rest only matters where both hold.
                    if dist <= d_close and cos_c * le - sin_c * ln > 0.0:
                        if speed_o < 0.0:
                            speed_o = math.hypot(von, voe)
                        si = speed_i[b, m]
                        dot_v = von * vin + voe * vie
                        norms = speed_o * si
                        along = von * ln + voe * le
                        ahead = along / dist > cos_ahead * speed_o
                        head_on = moving[b, m] and (dot_v < -cos_head_on * norms) and ahead
                        crossed = dot_v < cos_crossing * norms
                        same_way = dot_v > cos_overtaken * norms
                        overtaken = same_way and (speed_o < si)
                        overtaking = same_way and (speed_o > si)
                        passed = (((along / dist < abaft * speed_o) and not overtaken)
                                  or (((-(vin * ln + vie * le)) / dist < abaft * si) and not overtaking)) \
                            and (dist > d_safe)
                        if head_on or (crossed and not passed and not overtaken):
                            value = value + kappa
                    # np.max: the largest, NaN once a NaN came.
                    if value > worst or value != value:
                        worst = value
                if prune:
                    bound = worst + f_k
                    if bound > best or (bound == best and k > best_k):
                        left = True
                        break
                if not (in_loop and j + 1 < n_samples):
                    continue
                # psi_tk at the new position: MVFF's track keeping, for the next sample.
                frac, escape, ea_n, ea_e, ep_n, ep_e = _track_frame(pnk, pek, sn, se, en, ee, dn, de, sw)
                wa = 0.0
                wp = 1.0
                if not escape:
                    # The alpha and beta rules (6) at frac as `sugeno_loop` evaluates a one-input
                    # controller (its padding inputs have membership exactly 1, which leaves each
                    # rule's strength its own membership under either t-norm): the memberships of
                    # `_memberships`, then the weighted average. Written out here because a call
                    # that takes the term arrays cost more than the rest of the sample (measured).
                    alpha = np.nan
                    beta = np.nan
                    if frac == frac:
                        x = a_lo if frac < a_lo else frac
                        x = a_hi if x > a_hi else x
                        num = 0.0
                        den = 0.0
                        for i in range(a_terms):
                            mi = min(max(min((a_d[i] - x) * a_fall[i], (x - a_a[i]) * a_rise[i]), 0.0), 1.0)
                            if shared:
                                mu[i] = mi
                            if mi > 0.0:
                                num += mi * a_table[i * a_stride]
                                den += mi
                        alpha = (num + 0.0) / den
                        if not shared:
                            x = b_lo if frac < b_lo else frac
                            x = b_hi if x > b_hi else x
                        num = 0.0
                        den = 0.0
                        for i in range(b_terms):
                            if shared:
                                mi = mu[i]
                            else:
                                mi = min(max(min((b_d[i] - x) * b_fall[i], (x - b_a[i]) * b_rise[i]), 0.0), 1.0)
                            if mi > 0.0:
                                num += mi * b_table[i * b_stride]
                                den += mi
                        beta = (num + 0.0) / den
                    wa = mn * alpha
                    wp = (mm - mn) * beta
                chi_nom = _track_heading(wa, wp, ea_n, ea_e, ep_n, ep_e)
            if left:
                out[b, k] = np.inf
                continue
            out[b, k] = worst
            if prune:
                cost = worst + f_k
                if cost < best or (cost == best and k < best_k):
                    best = cost
                    best_k = k
    return out
