"""The family of reconstructions of the lost membership functions, as a parameter vector.

The paper keeps only the term sets of Figs. 11, 12, 15-18. A member of the family fixes:
- every term's trapezoid (a, b, c, d) from a few free numbers per term (centre, core half-width,
  left and right ramp), so breakpoints and overlaps are free: a term may reach across its
  neighbour's core (theta's LF and RF across the bow) and more than two terms may fire;
- port/starboard symmetry of theta and phi (the prior of Section 4: the rules treat left and
  right alike); the left terms mirror the right ones;
- the discrete choices: the reading of Table 1 (row and column nesting, theta's and phi's printed
  order), the phi convention ("from" / "toward"), the t-norm (min / product), and v_rel as the
  speed of the relative velocity or as the closing speed.

`decode(x)` turns a vector into a `RuleBase` (validated like a data file: terms ordered and
covering their domain), or raises ValueError for a vector whose terms would not be ordered.
`write_rule_base` writes a member as the two data files the engine loads.
"""

from __future__ import annotations

import hashlib
import itertools
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mvff.fuzzy.partition import Partition
from mvff.fuzzy.rulebase import (CA_INPUTS, TRACK_ALPHA_TERMS, TRACK_BETA_TERMS, RuleBase, TermOrder, VRelReading,
                                 consequents_from_table, format_ca_rules, read_table1, table1_corrected)
from mvff.fuzzy.sugeno import SugenoController, TNorm

TERMS = {
    "d_obs": ("Near", "Far"),
    "v_rel": ("S", "M", "B"),
    "theta": ("LB", "LS", "LF", "F", "RF", "RS", "RB"),
    "phi": ("LB", "LS", "F", "RS", "RB"),
}
UNITS = {"d_obs": "nm", "v_rel": "nm/min", "theta": "deg", "phi": "deg"}
TRACK_TERMS = ("Near", "Middle", "Far")
D_OBS_MAX_NM = 4.0      # the collision-avoidance circle of the paper
V_REL_MAX = 1.0         # nm/min, as in the first reconstruction
SINGLETONS = {"S": 0.0, "M": 0.5, "B": 1.0}


@dataclass(frozen=True)
class Param:
    name: str
    lo: float
    hi: float
    integer: bool = False


# Bounds: wide enough to hold the first (Ruspini) reconstruction and far beyond it.
PARAMS: tuple[Param, ...] = (
    # d_obs, nm: Near (0, 0, core_end, core_end + ramp), Far (start - ramp, start, 4, 4)
    Param("d_near_core", 0.0, 3.0), Param("d_near_ramp", 0.1, 4.0),
    Param("d_far_ramp", 0.1, 4.0), Param("d_far_core", 0.5, 4.0),
    # v_rel, nm/min
    Param("v_s_core", 0.0, 0.3), Param("v_s_ramp", 0.01, 0.4),
    Param("v_m_centre", 0.1, 0.45), Param("v_m_half", 0.0, 0.1),
    Param("v_m_left", 0.01, 0.4), Param("v_m_right", 0.01, 0.4),
    Param("v_b_ramp", 0.01, 0.5), Param("v_b_core", 0.2, 0.8),
    # theta, deg (+ = starboard); right half, the left mirrors it
    Param("th_f_half", 0.0, 20.0), Param("th_f_ramp", 2.0, 70.0),
    Param("th_rf_centre", 15.0, 75.0), Param("th_rf_half", 0.0, 15.0),
    Param("th_rf_left", 2.0, 100.0), Param("th_rf_right", 2.0, 70.0),
    Param("th_rs_centre", 60.0, 125.0), Param("th_rs_half", 0.0, 20.0),
    Param("th_rs_left", 2.0, 70.0), Param("th_rs_right", 2.0, 70.0),
    Param("th_rb_ramp", 2.0, 70.0), Param("th_rb_core", 100.0, 180.0),
    # phi, deg
    Param("ph_f_half", 0.0, 30.0), Param("ph_f_ramp", 2.0, 100.0),
    Param("ph_rs_centre", 45.0, 135.0), Param("ph_rs_half", 0.0, 20.0),
    Param("ph_rs_left", 2.0, 100.0), Param("ph_rs_right", 2.0, 100.0),
    Param("ph_rb_ramp", 2.0, 100.0), Param("ph_rb_core", 100.0, 180.0),
    # track keeping d, fraction of the safe-region width
    Param("tk_near_core", 0.0, 0.4), Param("tk_near_ramp", 0.05, 0.8),
    Param("tk_mid_centre", 0.2, 0.8), Param("tk_mid_half", 0.0, 0.2), Param("tk_mid_ramp", 0.05, 0.8),
    Param("tk_far_ramp", 0.05, 0.8), Param("tk_far_core", 0.5, 1.0),
    # discrete
    Param("reading", 0, 15, True),     # rows x columns x theta order x phi order (see READINGS)
    Param("phi_from", 0, 1, True),
    Param("product", 0, 1, True),
    Param("closing", 0, 1, True),
)
NAMES = tuple(p.name for p in PARAMS)
BOUNDS = np.array([(p.lo, p.hi) for p in PARAMS])
INTEGRALITY = np.array([p.integer for p in PARAMS])

READINGS = tuple(itertools.product((("d_obs", "phi"), ("phi", "d_obs")), (("v_rel", "theta"), ("theta", "v_rel")),
                                   (TermOrder.TEXT, TermOrder.MIRRORED), (TermOrder.TEXT, TermOrder.MIRRORED)))


def _term(centre: float, half: float, left: float, right: float) -> tuple[float, float, float, float]:
    return (centre - half - left, centre - half, centre + half, centre + half + right)


def _mirror(t: tuple[float, float, float, float]) -> tuple[float, float, float, float]:
    a, b, c, d = t
    return (-d, -c, -b, -a)


def _clip(t, lo: float, hi: float) -> tuple[float, float, float, float]:
    return tuple(float(min(max(v, lo), hi)) for v in t)


def ordered(traps: list[tuple[float, float, float, float]]) -> list[tuple[float, float, float, float]]:
    """The nearest ordered terms: a running maximum of each of a, b, c, d over the terms, then each
    term's four numbers sorted (which keeps the columns non-decreasing). Free numbers that would
    put a term before its neighbour are thus pushed up to it instead of being rejected, so the
    optimiser spends its evaluations on valid members."""
    t = np.sort(np.maximum.accumulate(np.asarray(traps, dtype=float), axis=0), axis=1)
    # Neighbours must overlap or touch a core, else no term covers the gap between them: a
    # term's left foot is pulled back to the middle of its left neighbour's falling ramp.
    for k in range(len(t) - 1):
        if t[k + 1, 0] >= t[k, 3] and t[k + 1, 1] > t[k, 2]:
            t[k + 1, 0] = max(t[k, 0], (t[k, 2] + t[k, 3]) / 2.0)
    return [tuple(map(float, row)) for row in t]


def symmetric_partition(name: str, front: tuple[float, float], sides: list[tuple[float, float, float, float]],
                        back: tuple[float, float]) -> Partition:
    """Terms LB .. RB from the right half: F (half, ramp), the side terms, RB (ramp, core start)."""
    f_half, f_ramp = front
    right = [_clip(t, -180.0, 180.0) for t in sides]
    rb = _clip((back[1] - back[0], back[1], 180.0, 180.0), -180.0, 180.0)
    f = (-f_half - f_ramp, -f_half, f_half, f_half + f_ramp)
    # Ordering the right half [F, RF, .., RB] (F's left side mirrors its right) orders the whole.
    half = ordered([f] + right + [rb])
    f, right, rb = half[0], half[1:-1], half[-1]
    f = (-f[3], -f[2], f[2], f[3])
    traps = [_mirror(rb)] + [_mirror(t) for t in reversed(right)] + [f] + right + [rb]
    return Partition(name, "deg", TERMS[name], tuple(traps))


def decode(x: np.ndarray, name: str = "candidate") -> RuleBase:
    v = dict(zip(NAMES, np.asarray(x, dtype=float)))
    d_obs = Partition("d_obs", "nm", TERMS["d_obs"], ordered([
        _clip((0.0, 0.0, v["d_near_core"], v["d_near_core"] + v["d_near_ramp"]), 0.0, D_OBS_MAX_NM),
        _clip((v["d_far_core"] - v["d_far_ramp"], v["d_far_core"], D_OBS_MAX_NM, D_OBS_MAX_NM), 0.0, D_OBS_MAX_NM)]))
    v_rel = Partition("v_rel", "nm/min", TERMS["v_rel"], ordered([
        _clip((0.0, 0.0, v["v_s_core"], v["v_s_core"] + v["v_s_ramp"]), 0.0, V_REL_MAX),
        _clip(_term(v["v_m_centre"], v["v_m_half"], v["v_m_left"], v["v_m_right"]), 0.0, V_REL_MAX),
        _clip((v["v_b_core"] - v["v_b_ramp"], v["v_b_core"], V_REL_MAX, V_REL_MAX), 0.0, V_REL_MAX)]))
    theta = symmetric_partition("theta", (v["th_f_half"], v["th_f_ramp"]), [
        _term(v["th_rf_centre"], v["th_rf_half"], v["th_rf_left"], v["th_rf_right"]),
        _term(v["th_rs_centre"], v["th_rs_half"], v["th_rs_left"], v["th_rs_right"])],
        (v["th_rb_ramp"], v["th_rb_core"]))
    phi = symmetric_partition("phi", (v["ph_f_half"], v["ph_f_ramp"]), [
        _term(v["ph_rs_centre"], v["ph_rs_half"], v["ph_rs_left"], v["ph_rs_right"])],
        (v["ph_rb_ramp"], v["ph_rb_core"]))
    track_d = Partition("track.d", "fraction of safe_region_width_nm", TRACK_TERMS, ordered([
        _clip((0.0, 0.0, v["tk_near_core"], v["tk_near_core"] + v["tk_near_ramp"]), 0.0, 1.0),
        _clip(_term(v["tk_mid_centre"], v["tk_mid_half"], v["tk_mid_ramp"], v["tk_mid_ramp"]), 0.0, 1.0),
        _clip((v["tk_far_core"] - v["tk_far_ramp"], v["tk_far_core"], 1.0, 1.0), 0.0, 1.0)]))
    rows, columns, theta_order, phi_order = READINGS[int(round(v["reading"]))]
    t_norm = TNorm.PRODUCT if round(v["product"]) else TNorm.MIN
    partitions = (d_obs, v_rel, theta, phi)
    consequents = consequents_from_table(table1_corrected(read_table1()), rows, columns, theta_order, phi_order,
                                         {p.name: p.terms for p in partitions})
    alpha = np.array([SINGLETONS[TRACK_ALPHA_TERMS[t]] for t in TRACK_TERMS])
    beta = np.array([SINGLETONS[TRACK_BETA_TERMS[t]] for t in TRACK_TERMS])
    digest = hashlib.sha256(np.asarray(x, dtype=float).tobytes()).hexdigest()[:16]
    return RuleBase(
        track_d=track_d,
        track_alpha=SugenoController((track_d,), alpha, t_norm),
        track_beta=SugenoController((track_d,), beta, t_norm),
        collision=SugenoController(partitions, consequents, t_norm),
        phi_from=bool(round(v["phi_from"])),
        table1_rows=rows, table1_columns=columns, hash=digest, name=name,
        v_rel_reading=VRelReading.CLOSING_SPEED if round(v["closing"]) else VRelReading.RELATIVE_SPEED,
        table1_theta_order=theta_order, table1_phi_order=phi_order,
    )


def _toml_list(rows) -> str:
    return "[" + ", ".join("[" + ", ".join(f"{v:.6g}" for v in r) + "]" for r in rows) + "]"


def write_rule_base(rb: RuleBase, directory: Path, header: str) -> None:
    """Write `rb` as memberships.toml + ca_rules.csv (each via a temporary name, then renamed)."""
    directory.mkdir(parents=True, exist_ok=True)
    lines = [f"# {line}" if line else "#" for line in header.splitlines()]
    lines += ["", "schema_version = 1", f't_norm = "{rb.collision.t_norm.value}"',
              f'v_rel_reading = "{rb.v_rel_reading.value}"', "",
              "[track.d]", f'units = "{rb.track_d.units}"', f"terms = {list(rb.track_d.terms)!r}".replace("'", '"'),
              f"trapezoids = {_toml_list(rb.track_d.trapezoids)}", "",
              "[track.alpha_beta_singletons]"] + [f"{k} = {v}" for k, v in SINGLETONS.items()] + [
              "", "[collision]", f'phi_convention = "{"from" if rb.phi_from else "toward"}"']
    for part in rb.collision.inputs:
        lines += ["", f"[collision.{part.name}]", f'units = "{part.units}"',
                  f"terms = {list(part.terms)!r}".replace("'", '"'), f"trapezoids = {_toml_list(part.trapezoids)}"]
    if rb.consequents_source != "table1":
        # A top-level key: TOML would read it into [track.alpha_beta_singletons] further down.
        lines.insert(lines.index('t_norm = "' + rb.collision.t_norm.value + '"'),
                     f'consequents = "{rb.consequents_source}"')
    if rb.merges:
        lines += ["", "[streamline]"] + [f"{name} = {[list(g) for g in groups]!r}".replace("'", '"')
                                         for name, groups in rb.merges]
    lines += ["", "[table1]", f"rows = {list(rb.table1_rows)!r}".replace("'", '"'),
              f"columns = {list(rb.table1_columns)!r}".replace("'", '"'),
              f'theta_order = "{rb.table1_theta_order.value}"', f'phi_order = "{rb.table1_phi_order.value}"', ""]
    terms = {p.name: p.terms for p in rb.collision.inputs}
    what = ("Table 1 (45.5 read as 45.0) under the\nreading in memberships.toml [table1]"
            if rb.consequents_source == "table1" else
            f"consequents {rb.consequents_source} (mvff/fuzzy/consequents.py),\n{rb.rule_count} distinct rules")
    rules = format_ca_rules(rb.collision.consequents, terms,
                            f"The 210 collision-avoidance cells of eq. (7), {what}; generated by "
                            f"{header.splitlines()[0]}")
    for file_name, text in (("memberships.toml", "\n".join(lines)), ("ca_rules.csv", rules)):
        tmp = directory / f".{file_name}.tmp"
        tmp.write_text(text, encoding="utf-8")
        tmp.replace(directory / file_name)


def ruspini_vector() -> np.ndarray:
    """The first reconstruction as a member of the family (a check that the family contains it)."""
    v = {"d_near_core": 1.0, "d_near_ramp": 2.0, "d_far_ramp": 2.0, "d_far_core": 3.0,
         "v_s_core": 0.1, "v_s_ramp": 0.15, "v_m_centre": 0.25, "v_m_half": 0.0, "v_m_left": 0.15,
         "v_m_right": 0.15, "v_b_ramp": 0.15, "v_b_core": 0.4,
         "th_f_half": 10.0, "th_f_ramp": 35.0, "th_rf_centre": 45.0, "th_rf_half": 0.0, "th_rf_left": 35.0,
         "th_rf_right": 45.0, "th_rs_centre": 90.0, "th_rs_half": 0.0, "th_rs_left": 45.0, "th_rs_right": 45.0,
         "th_rb_ramp": 45.0, "th_rb_core": 135.0,
         "ph_f_half": 10.0, "ph_f_ramp": 80.0, "ph_rs_centre": 90.0, "ph_rs_half": 0.0, "ph_rs_left": 80.0,
         "ph_rs_right": 60.0, "ph_rb_ramp": 60.0, "ph_rb_core": 150.0,
         "tk_near_core": 0.1, "tk_near_ramp": 0.4, "tk_mid_centre": 0.5, "tk_mid_half": 0.0, "tk_mid_ramp": 0.4,
         "tk_far_ramp": 0.4, "tk_far_core": 0.9,
         "reading": 0, "phi_from": 1, "product": 0, "closing": 0}
    return np.array([v[n] for n in NAMES], dtype=float)


__all__ = ["BOUNDS", "CA_INPUTS", "INTEGRALITY", "NAMES", "PARAMS", "READINGS", "decode", "ruspini_vector",
           "write_rule_base"]
