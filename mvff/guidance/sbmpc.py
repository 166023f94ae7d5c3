"""Scenario-based MPC collision avoidance (SB-MPC), after Johansen, Perez & Cristofaro (2016).

T. A. Johansen, T. Perez, A. Cristofaro, "Ship collision avoidance and COLREGS compliance using
simulation-based control behavior selection with predictive hazard assessment", IEEE T-ITS
17(12):3407-3422, 2016. At every guidance step a finite set of control behaviours k = (course
offset chi_k, propulsion factor P_k) is simulated over a horizon, the targets are predicted on
straight lines, and the behaviour of least cost is applied until the next step:

    H_k = max_i max_{t in D} [ C_ik(t) R_ik(t) + kappa mu_ik(t) ] + f(P_k, chi_k)

    R_ik(t) = (1 / t^p) (d_safe / d_ik(t))^q    if d_ik(t) <= d_safe, else 0    collision risk
    C_ik(t) = K_coll |v_0k(t) - v_i(t)|^2                                         collision cost
    mu_ik(t) = CLOSE and STARBOARD and (HEAD_ON or (CROSSED and not PASSED and not OVERTAKEN))
    f = K_P (1 - P) + K_chi chi^2 + K_dP |P - P_last| + K_dchi(sign) (chi - chi_last)^2

- CLOSE: d <= d_close. STARBOARD: the target bears to starboard of the own ship's (predicted)
  course. HEAD_ON: v_0 . v_i < -cos(phi_HO) |v_0| |v_i|, the target ahead (v_0 . L >
  cos(phi_AH) |v_0|) and moving. CROSSED: v_0 . v_i < cos(phi_CR) |v_0| |v_i|. OVERTAKEN (the
  target overtakes the own ship): v_0 . v_i > cos(phi_OT) |v_0| |v_i| and |v_0| < |v_i|.
  PASSED (NTNU PSB-MPC's `is_passed`): beyond d_safe, either ship lies more than 112.5 deg from
  the other's bow (Rule 13's sector abaft the beam) and is not overtaking it. Without it a
  target left astern after a head-on pass, whose bearing wraps to starboard, would still count
  as an unresolved crossing.
  Keeping a head-on or crossing target on the own starboard side while close is what a port turn
  does, so mu charges port manoeuvres in head-on and give-way crossing. A target overtaking the
  own ship, or crossing from port (the own ship stands on), raises no mu: there the own ship's
  duty to keep course and speed (Rule 17) is carried by f, which charges every offset from the
  nominal course and speed, so the ship deviates only when a collision cost outweighs it.
- f is the transitional cost: the K_P and K_chi terms charge leaving the nominal behaviour, the
  K_dP and K_dchi terms charge leaving the behaviour chosen at the previous step (hysteresis:
  near ties keep the previous behaviour), with a port change dearer than a starboard one. The
  previous behaviour is per-scenario navigator state (`SBMPCState`), reset to the nominal
  behaviour for each run and whenever no target is within d_init.
- No grounding term g(.): the scenarios have no land. The 2016 paper's further transitional
  indicator lambda tau (defined by Hagen et al. 2018) is left out: NTNU's PSB-MPC library ships
  it with weight kappa_TC = 0.

Prediction model ("a simple first-order model of the controlled ship"): the course approaches
the candidate course chi_d + chi_k with the time constant of the course loop of the own ship,
a / (c Kp) (mvff.control.course: the linearised closed loop psi'' + a psi' + c Kp psi has
damping 1.02, so its dominant time constant is 2 zeta / omega_n = a / (c Kp), 3.8 min with the
paper's values), and the speed approaches P_k u_service with the surge time constant 1 / f of
eq. (8). chi_d is the nominal route-following course (MVFF track keeping, psi_tk), and it is
re-evaluated at every predicted sample on the predicted position (`predict_nominal_course`): the
ship holding a behaviour steers psi_tk(t) + chi_k, and MVFF's track keeping turns hard back
toward the track once the ship is off it (31 deg at 1 nm, 74 deg at 2 nm), so a course offset
held against a frozen chi_d predicts a track the ship never sails (1.7 nm off within the horizon
from a 1 nm offset start; tests/mvff/guidance/test_sbmpc.py). NTNU's PSB-MPC predicts the same way: its
predict_trajectory updates the LOS guidance at every sample and adds the offset to it. The
prediction keeps the active leg over the horizon (the navigator sees no further waypoints).
Every term is judged on this one predicted trajectory, as in the paper's simulation-based
prediction (colav-simulator instead turns the predicted course at once and holds chi_d).
A consequence: a target already within d_close on the starboard bow of a crossing raises mu in
the first samples of every candidate, before any bow has swung, and mu then cannot tell a
starboard manoeuvre from a port one; the choice falls to the collision and transitional costs,
where a port change is dearer.

Units and scale: the scenarios are ships in nm and minutes; the published weights were set in
SI units for small craft (metres, seconds, a 150 s horizon). Speeds are left in m/s: the speeds
here (10-25 kn, 5-13 m/s) are those of the craft the defaults were tuned for, so C keeps its
size. Distances enter R only as the ratio d_safe / d. Distances and the horizon are scaled to
ships (`SBMPCParams`), and time in the risk term is scaled with the horizon: t is counted in
units of horizon / 150 s (8 s for a 20 min horizon), so the time weighting 1 / t^p has the same
size at the same fraction of the horizon as in the published tuning. Counting t in plain seconds
would shrink every collision cost 8-fold against the fixed COLREG and transitional weights.

Two forms compute the same bits: the numpy form here (`predict_own`, `hazard`), vectorised
over (N scenarios, K candidates, M targets, J horizon samples) in blocks of scenarios to bound
memory, is the reference; `choose` runs the compiled kernel (mvff.guidance.sbmpc_compiled, one
numba loop holding the prediction, the route following at every sample and the cost) whenever
it takes the prediction, and `compiled=False` runs the numpy form.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Annotated

import numpy as np
from pydantic import BeforeValidator, Field, model_validator

from mvff.guidance.route import geometry_on_leg
from mvff.guidance.track_keeping import track_keeping_heading
from mvff.navigators.api import NavigatorParams
from mvff.units import min_to_s, nm_per_min_to_m_per_s, wrap_pi

# Scenarios evaluated at once: (block, K, M, J) arrays stay a few tens of MB.
BLOCK_SCENARIOS = 128
# Floor on predicted ranges so that (d_safe / d)^q stays finite at an exact collision course.
MIN_RANGE_NM = 1e-3


def _tuple(value):
    # TOML and JSON arrays are lists; the frozen model keeps tuples (hashable: rows sharing a
    # parameter set are grouped by it).
    return tuple(value) if isinstance(value, list) else value


def _param(default, description: str, **bounds):
    return Field(default, description=description, allow_inf_nan=False, **bounds)


_Angle = Annotated[float, Field(ge=0.0, le=180.0)]


class SBMPCParams(NavigatorParams):
    """SB-MPC parameters: what the vectorised code reads and the `[own_ship.navigator.params]`
    table of the sbmpc navigator (mvff.navigators.builtins.SBMPC), validated (frozen, unknown
    keys and non-finite numbers refused, bounds below). Angles in degrees, distances in nm,
    times in minutes. Each field's description gives its source: "J2016" the paper; "CS" NTNU
    colav-simulator's `SBMPCParams` (colav_simulator/core/colav/sbmpc/sbmpc.py); "PSB" NTNU's
    PSB-MPC library defaults (sbmpc_parameters.cpp); "REF" the project's field facts (open-sea
    passing distances)."""

    course_offsets_deg: Annotated[tuple[Annotated[float, Field(ge=-180.0, le=180.0)], ...], BeforeValidator(_tuple),
                                  Field(min_length=1, max_length=64)] = Field(
        tuple(float(x) for x in range(-90, 91, 15)),
        description="Course offsets of the candidate behaviours, + = starboard: -90..+90 deg in 15 deg steps "
                    "(J2016, CS, PSB).")
    speed_factors: Annotated[tuple[Annotated[float, Field(ge=0.0, le=1.0)], ...], BeforeValidator(_tuple),
                             Field(min_length=1, max_length=16)] = Field(
        (1.0, 0.5, 0.0),
        description="Propulsion factors of the nominal speed: nominal, slow ahead, stop (CS, PSB). J2016 adds "
                    "full reverse (-1); eq. (8) of the ship model has no astern propulsion, so it is left out.")
    horizon_min: float = _param(
        20.0, "Prediction horizon, scaled with d_close: CS looks 150 s ahead at 2.5 s steps with a D_CLOSE of "
              "1000 m, 0.15 s of horizon per metre; for d_close = 5 nm (9,260 m) that is 23 min at 23 s. 20 min, "
              "in which a 15 kn ship covers d_close.", gt=0.0, le=240.0)
    step_min: float = _param(0.5, "Sample step of the horizon (40 samples over 20 min).", gt=0.0)
    p: float = _param(1.0, "Exponent of the time to the event in the collision risk (CS, PSB).", ge=0.0)
    q: float = _param(4.0, "Exponent of the distance in the collision risk, 4 'to satisfy COLREGS rule 16' "
                           "(CS, PSB).", ge=0.0)
    reference_horizon_s: float = _param(
        150.0, "The horizon of the published tuning (CS T_ = 150 s): time in the risk term counts in units of "
               "horizon / reference_horizon_s (module docstring).", gt=0.0)
    d_safe_nm: float = _param(1.0, "Safety distance: the low end of the 1-2 nm open-sea passing distances "
                                   "(REF 3).", gt=0.0)
    d_close_nm: float = _param(5.0, "Close range, 5 d_safe as in the colav-simulator example D_SAFE 40 m, "
                                    "D_CLOSE 200 m (REF 8).", gt=0.0)
    d_init_nm: float = _param(25.0, "Range within which a target is considered at all, 25 d_safe as in the "
                                    "colav-simulator example D_INIT 1000 m (REF 8).", gt=0.0)
    replan_interval_min: float = _param(
        20.0 / 30.0, "The behaviour is re-chosen at this interval and held in between: CS re-runs SB-MPC every "
                     "5 s with its 150 s horizon; the same fraction of 20 min is 40 s.", gt=0.0)
    k_coll: float = _param(0.5, "Collision cost scale (CS K_COLL_ 0.5; J2016 K_i^coll). No ship dimensions "
                                "here, so the CS factor of own length x target length is not applied.", ge=0.0)
    phi_ahead_deg: _Angle = _param(68.5, "COLREG sector: a target ahead (CS, PSB, J2016).")
    phi_overtaken_deg: _Angle = _param(68.5, "COLREG sector: overtaken (CS, PSB, J2016).")
    phi_head_on_deg: _Angle = _param(22.5, "COLREG sector: head-on (CS, PSB, J2016).")
    phi_crossing_deg: _Angle = _param(68.5, "COLREG sector: crossing (CS, PSB, J2016).")
    phi_passed_deg: _Angle = _param(112.5, "A ship more than this from the other's bow has passed it (PSB "
                                           "is_passed; Rule 13: 22.5 deg abaft the beam).")
    head_on_min_speed_m_per_s: float = _param(0.05, "A target slower than this is not head-on (CS).", ge=0.0)
    kappa: float = _param(10.0, "COLREG violation penalty (CS KAPPA_).", ge=0.0)
    k_p: float = _param(2.5, "Transitional cost of slowing down, K_P (CS).", ge=0.0)
    k_chi: float = _param(1.5, "Transitional cost of a course offset, K_chi, per rad^2 (CS).", ge=0.0)
    k_dp: float = _param(2.0, "Transitional cost of a change of propulsion factor, K_dP (CS).", ge=0.0)
    k_dchi_starboard: float = _param(1.0, "Transitional cost of a change of course offset to starboard, "
                                          "K_dchi, per rad^2 (CS).", ge=0.0)
    k_dchi_port: float = _param(1.4, "Transitional cost of a change of course offset to port, K_dchi, per "
                                     "rad^2 (CS).", ge=0.0)
    predict_nominal_course: bool = Field(
        True, description="Re-evaluate the nominal route-following course at every predicted sample, so the "
                          "prediction steers what the ship will steer, psi_tk(t) + chi_k (PSB: predict_trajectory "
                          "updates its LOS guidance at each sample). False holds it at its present value over the "
                          "horizon (CS).")

    @model_validator(mode="after")
    def _samples(self) -> "SBMPCParams":
        samples = self.horizon_min / self.step_min
        if not 1 <= round(samples) <= 2000:
            raise ValueError(f"horizon_min / step_min must give 1 to 2000 samples, got {samples:g}")
        return self

    @property
    def risk_time_unit_s(self) -> float:
        return min_to_s(self.horizon_min) / self.reference_horizon_s

    @property
    def n_samples(self) -> int:
        return int(round(self.horizon_min / self.step_min))

    def candidates(self) -> tuple[np.ndarray, np.ndarray]:
        """(chi rad (K,), P (K,)): every course offset crossed with every speed factor, course
        outer so that ties go to the first listed course (np.argmin keeps the first)."""
        chi = np.radians(np.asarray(self.course_offsets_deg, dtype=float))
        p = np.asarray(self.speed_factors, dtype=float)
        return np.repeat(chi, p.size), np.tile(p, chi.size)


DEFAULT_PARAMS = SBMPCParams()


@dataclass(frozen=True)
class SBMPCState:
    """Per scenario (N,): the behaviour chosen last, and when it was chosen (-inf: never)."""

    chi_last_rad: np.ndarray
    p_last: np.ndarray
    t_chosen_min: np.ndarray

    @staticmethod
    def nominal(n: int) -> "SBMPCState":
        return SBMPCState(np.zeros(n), np.ones(n), np.full(n, -np.inf))


@dataclass(frozen=True)
class OwnPrediction:
    """Predicted own-ship samples for every candidate, (N, K, J) each (nm, nm/min, rad)."""

    north_nm: np.ndarray
    east_nm: np.ndarray
    vel_n: np.ndarray
    vel_e: np.ndarray
    course_rad: np.ndarray
    cos_course: np.ndarray
    sin_course: np.ndarray


@dataclass(frozen=True)
class SBMPCChoice:
    chi_rad: np.ndarray       # (N,) chosen course offset, + = starboard
    p: np.ndarray             # (N,) chosen propulsion factor
    active: np.ndarray        # (N,) bool: a target within d_init, so candidates were compared
    cost: np.ndarray = field(repr=False)  # (N, K) cost of every candidate (0 where inactive; +inf: left, least_only)


def sample_times_min(params: SBMPCParams) -> np.ndarray:
    return params.step_min * np.arange(1, params.n_samples + 1)


# The nominal course at predicted positions: (rows (B,) of the scenarios given to `choose`,
# north (B, K) nm, east (B, K) nm) -> course (B, K) rad. See `predict_own`.
NominalCourse = Callable[[np.ndarray, np.ndarray, np.ndarray], np.ndarray]


@dataclass(frozen=True)
class RouteFollowing:
    """MVFF's track keeping on each scenario's active leg, as data: the nominal course at
    predicted positions (a `NominalCourse`, in numpy) and what the compiled kernel reads
    (mvff.guidance.sbmpc_compiled). Rows are the N scenarios given to `choose`."""

    start: np.ndarray           # (N, 2) leg start, nm
    end: np.ndarray             # (N, 2) next waypoint, nm
    direction: np.ndarray       # (N, 2) unit vector along the leg
    length_nm: np.ndarray       # (N,)
    mode_number: np.ndarray     # (N,)
    mode_max: np.ndarray        # (N,)
    safe_width_nm: np.ndarray   # (N,)
    rules: object               # RuleBase or RuleBaseStack
    rule_rows: np.ndarray       # (N,) each row's rule base in `rules`

    def take(self, rows: np.ndarray) -> "RouteFollowing":
        return RouteFollowing(self.start[rows], self.end[rows], self.direction[rows], self.length_nm[rows],
                              self.mode_number[rows], self.mode_max[rows], self.safe_width_nm[rows], self.rules,
                              self.rule_rows[rows])

    def __call__(self, rows: np.ndarray, north_nm: np.ndarray, east_nm: np.ndarray) -> np.ndarray:
        """psi_tk (B, K) at predicted positions (B, K) of rows (B,), on each row's active leg:
        the prediction does not switch waypoints within its horizon."""
        sel = np.repeat(rows, north_nm.shape[1])
        pos = np.stack([north_nm.ravel(), east_nm.ravel()], axis=1)
        geom = geometry_on_leg(pos, self.start[sel], self.end[sel], self.direction[sel], self.length_nm[sel])
        psi_tk, _ = track_keeping_heading(pos, geom, self.mode_number[sel], self.mode_max[sel],
                                          self.safe_width_nm[sel], self.rules, self.rule_rows[sel])
        return psi_tk.reshape(north_nm.shape)


def predict_own(pos: np.ndarray, course_rad: np.ndarray, speed: np.ndarray, chi_d: np.ndarray,
                u_service: np.ndarray, course_tc_min: np.ndarray, speed_tc_min: np.ndarray,
                chi: np.ndarray, p: np.ndarray, params: SBMPCParams,
                nominal: NominalCourse | None = None, rows: np.ndarray | None = None) -> OwnPrediction:
    """First-order course and speed responses toward each candidate, positions integrated by
    the trapezoidal rule over the samples. pos (N, 2), the rest (N,), chi and p (K,).

    The course approaches chi_d + chi_k. Without `nominal`, chi_d is held at its present value
    over the horizon (colav-simulator). With it, chi_d is re-evaluated at every predicted
    sample, `nominal(rows, north, east)`, and held until the next one: the route-following
    guidance stays in the loop of the prediction, as the applied command psi_tk(t) + chi_k keeps
    it in the loop of the ship (PSB-MPC's predict_trajectory updates its LOS guidance at every
    sample the same way). The two agree while chi_d does not change."""
    t = sample_times_min(params)                                    # (J,)
    u_cmd = p[None, :] * u_service[:, None]                          # (N, K)
    lag_u = np.exp(-t[None, None, :] / speed_tc_min[:, None, None])
    spd = u_cmd[:, :, None] + (speed[:, None, None] - u_cmd[:, :, None]) * lag_u
    v0n = (speed * np.cos(course_rad))[:, None, None]
    v0e = (speed * np.sin(course_rad))[:, None, None]
    half = 0.5 * params.step_min
    if nominal is None:
        turn = wrap_pi(chi_d[:, None] + chi[None, :] - course_rad[:, None])      # (N, K)
        lag_c = np.exp(-t[None, None, :] / course_tc_min[:, None, None])          # (N, 1, J)
        course = course_rad[:, None, None] + turn[:, :, None] * (1.0 - lag_c)    # (N, K, J)
        cos_c, sin_c = np.cos(course), np.sin(course)
        vel_n, vel_e = spd * cos_c, spd * sin_c
        north = pos[:, 0, None, None] + half * (np.cumsum(vel_n, axis=2) * 2.0 - vel_n + v0n)
        east = pos[:, 1, None, None] + half * (np.cumsum(vel_e, axis=2) * 2.0 - vel_e + v0e)
        return OwnPrediction(north, east, vel_n, vel_e, course, cos_c, sin_c)
    rows = np.arange(pos.shape[0]) if rows is None else rows
    shape = (pos.shape[0], chi.size, t.size)
    course, north, east = np.empty(shape), np.empty(shape), np.empty(shape)
    cos_c, sin_c, vel_n, vel_e = np.empty(shape), np.empty(shape), np.empty(shape), np.empty(shape)
    gain = (1.0 - np.exp(-params.step_min / course_tc_min))[:, None]         # (N, 1)
    c = np.broadcast_to(course_rad[:, None], shape[:2])
    pn = np.broadcast_to(pos[:, 0, None], shape[:2])
    pe = np.broadcast_to(pos[:, 1, None], shape[:2])
    vn_prev, ve_prev = v0n[:, :, 0], v0e[:, :, 0]
    chi_nom = np.broadcast_to(chi_d[:, None], shape[:2])
    for j in range(t.size):
        c = c + wrap_pi(chi_nom + chi[None, :] - c) * gain
        cos_c[:, :, j], sin_c[:, :, j] = np.cos(c), np.sin(c)
        vn, ve = spd[:, :, j] * cos_c[:, :, j], spd[:, :, j] * sin_c[:, :, j]
        pn, pe = pn + half * (vn_prev + vn), pe + half * (ve_prev + ve)
        course[:, :, j], north[:, :, j], east[:, :, j], vel_n[:, :, j], vel_e[:, :, j] = c, pn, pe, vn, ve
        vn_prev, ve_prev = vn, ve
        if j + 1 < t.size:
            chi_nom = nominal(rows, pn, pe)
    return OwnPrediction(north, east, vel_n, vel_e, course, cos_c, sin_c)


def hazard(own: OwnPrediction, tgt_pos: np.ndarray, tgt_vel: np.ndarray, tgt_present: np.ndarray,
           params: SBMPCParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(collision term C R, COLREG indicator mu, per-target hazard max_t [C R + kappa mu]).

    own: (N, K, J); targets (N, M, 2) predicted on straight lines. The first two are
    (N, K, M, J); the hazard is (N, K, M), 0 for padding slots."""
    t = sample_times_min(params)
    tn = tgt_pos[:, None, :, 0, None] + tgt_vel[:, None, :, 0, None] * t       # (N, 1, M, J)
    te = tgt_pos[:, None, :, 1, None] + tgt_vel[:, None, :, 1, None] * t
    ln = tn - own.north_nm[:, :, None, :]                                      # (N, K, M, J)
    le = te - own.east_nm[:, :, None, :]
    dist = np.maximum(np.hypot(ln, le), MIN_RANGE_NM)
    von, voe = own.vel_n[:, :, None, :], own.vel_e[:, :, None, :]
    vin, vie = tgt_vel[:, None, :, 0, None], tgt_vel[:, None, :, 1, None]

    # Collision risk and cost, in SI units (see the module docstring). Only samples inside
    # d_safe have a risk: the powers are taken on those alone (pow() is slow on whole arrays).
    inside = np.nonzero(dist <= params.d_safe_nm)
    time_weight = 1.0 / (min_to_s(t) / params.risk_time_unit_s) ** params.p               # (J,)
    dvn = np.broadcast_to(von - vin, dist.shape)[inside]
    dve = np.broadcast_to(voe - vie, dist.shape)[inside]
    rel_sq = nm_per_min_to_m_per_s(1.0) ** 2 * (dvn * dvn + dve * dve)
    risk = (params.d_safe_nm / dist[inside]) ** params.q * time_weight[inside[3]]
    collision = np.zeros(dist.shape)
    collision[inside] = params.k_coll * rel_sq * risk

    speed_o = np.hypot(von, voe)
    speed_i = np.hypot(vin, vie)
    dot_v = von * vin + voe * vie
    norms = speed_o * speed_i
    close = dist <= params.d_close_nm
    # The target bears to starboard of the course: the course unit vector x LOS > 0.
    starboard = own.cos_course[:, :, None, :] * le - own.sin_course[:, :, None, :] * ln > 0.0
    along = von * ln + voe * le
    ahead = along / dist > np.cos(np.radians(params.phi_ahead_deg)) * speed_o
    moving = nm_per_min_to_m_per_s(speed_i) > params.head_on_min_speed_m_per_s
    head_on = moving & (dot_v < -np.cos(np.radians(params.phi_head_on_deg)) * norms) & ahead
    crossed = dot_v < np.cos(np.radians(params.phi_crossing_deg)) * norms
    same_way = dot_v > np.cos(np.radians(params.phi_overtaken_deg)) * norms
    overtaken = same_way & (speed_o < speed_i)
    overtaking = same_way & (speed_o > speed_i)
    abaft = np.cos(np.radians(params.phi_passed_deg))
    passed = ((along / dist < abaft * speed_o) & ~overtaken
              | ((-(vin * ln + vie * le)) / dist < abaft * speed_i) & ~overtaking) & (dist > params.d_safe_nm)
    mu = close & starboard & (head_on | (crossed & ~passed & ~overtaken))

    per_target = (collision + params.kappa * mu).max(axis=3)
    per_target = np.where(tgt_present[:, None, :], per_target, 0.0)
    return collision, mu, per_target


def transitional_cost(chi: np.ndarray, p: np.ndarray, state: SBMPCState, params: SBMPCParams) -> np.ndarray:
    """f(P, chi) (N, K): leaving the nominal behaviour and leaving the previous one."""
    d_chi = chi[None, :] - state.chi_last_rad[:, None]
    k_dchi = np.where(d_chi > 0.0, params.k_dchi_starboard, params.k_dchi_port)
    return (params.k_p * (1.0 - p[None, :]) + params.k_chi * chi[None, :] ** 2
            + params.k_dp * np.abs(p[None, :] - state.p_last[:, None]) + k_dchi * d_chi ** 2)


def candidate_costs(pos, course_rad, speed, chi_d, u_service, course_tc_min, speed_tc_min,
                    tgt_pos, tgt_vel, tgt_present, state: SBMPCState,
                    params: SBMPCParams = DEFAULT_PARAMS, nominal: NominalCourse | None = None,
                    rows: np.ndarray | None = None, compiled: bool = False,
                    least_only: bool = False) -> np.ndarray:
    """H_k for every scenario and candidate, (N, K). nominal, rows: see `predict_own`.

    compiled: the prediction and hazard by the compiled kernel (mvff.guidance.sbmpc_compiled,
    the same bits); `nominal` must then be None or the `RouteFollowing` of these N rows.
    least_only (with compiled): only each row's least cost is sought, so a candidate shown
    not to be np.argmin's pick may cost +inf; the pick and every finite cost are the bits of
    the full evaluation (`sbmpc_compiled.worst_hazard`). The numpy form costs every candidate."""
    chi, p = params.candidates()
    if compiled:
        from mvff.guidance.sbmpc_compiled import worst_hazard

        f = transitional_cost(chi, p, state, params)
        worst = worst_hazard(pos, course_rad, speed, chi_d, u_service, course_tc_min, speed_tc_min, tgt_pos,
                             tgt_vel, tgt_present, chi, p, params, nominal, f if least_only else None)
        return worst + f
    own = predict_own(pos, course_rad, speed, chi_d, u_service, course_tc_min, speed_tc_min, chi, p, params,
                      nominal, rows)
    _, _, per_target = hazard(own, tgt_pos, tgt_vel, tgt_present, params)
    worst = per_target.max(axis=2, initial=0.0)
    return worst + transitional_cost(chi, p, state, params)


def choose(t_min: np.ndarray, pos: np.ndarray, course_rad: np.ndarray, speed: np.ndarray,
           chi_d: np.ndarray, u_service: np.ndarray, course_tc_min: np.ndarray,
           speed_tc_min: np.ndarray, tgt_pos: np.ndarray, tgt_vel: np.ndarray,
           tgt_present: np.ndarray, state: SBMPCState,
           params: SBMPCParams = DEFAULT_PARAMS,
           nominal: NominalCourse | None = None,
           compiled: bool = True, least_only: bool = False) -> tuple[SBMPCChoice, SBMPCState]:
    """The behaviour of each scenario at time t_min (N,) and the new state.

    nominal: the nominal course at predicted positions, called with rows indexing these N
    scenarios (`predict_own`); None holds chi_d over the horizon. It is used when
    `params.predict_nominal_course` is set.

    compiled: cost the candidates with the compiled kernel (mvff.guidance.sbmpc_compiled) when
    it takes this prediction (nominal None or a `RouteFollowing` on one rule base), else with
    the numpy form; both give the same bits. False: always the numpy form (the reference).
    least_only: the compiled kernel leaves a candidate once it cannot be the least cost (its
    `cost` is then +inf); the choices are the same bits (`candidate_costs`).

    A scenario whose replanning interval has elapsed re-chooses: the least-cost candidate if a
    target is within d_init, else the nominal behaviour (0, 1), which also becomes its previous
    behaviour (as in colav-simulator), so the next encounter starts afresh. The others hold."""
    n = pos.shape[0]
    chi_all, p_all = params.candidates()
    due = t_min - state.t_chosen_min >= params.replan_interval_min - 1e-9
    rng = np.hypot(tgt_pos[..., 0] - pos[:, None, 0], tgt_pos[..., 1] - pos[:, None, 1])
    active = (tgt_present & (rng <= params.d_init_nm)).any(axis=1)
    cost = np.zeros((n, chi_all.size))
    idx = np.flatnonzero(due & active)
    if compiled and idx.size:
        from mvff.guidance.sbmpc_compiled import compiles

        compiled = compiles(nominal, params)
    if compiled and idx.size:
        # The kernel keeps nothing per sample: all due scenarios at once.
        sub_state = SBMPCState(state.chi_last_rad[idx], state.p_last[idx], state.t_chosen_min[idx])
        in_loop = nominal.take(idx) if params.predict_nominal_course and nominal is not None else None
        cost[idx] = candidate_costs(pos[idx], course_rad[idx], speed[idx], chi_d[idx], u_service[idx],
                                    course_tc_min[idx], speed_tc_min[idx], tgt_pos[idx], tgt_vel[idx],
                                    tgt_present[idx], sub_state, params, in_loop, compiled=True,
                                    least_only=least_only)
        idx = idx[:0]
    for lo in range(0, idx.size, BLOCK_SCENARIOS):
        b = idx[lo:lo + BLOCK_SCENARIOS]
        sub_state = SBMPCState(state.chi_last_rad[b], state.p_last[b], state.t_chosen_min[b])
        cost[b] = candidate_costs(pos[b], course_rad[b], speed[b], chi_d[b], u_service[b],
                                  course_tc_min[b], speed_tc_min[b], tgt_pos[b], tgt_vel[b],
                                  tgt_present[b], sub_state, params,
                                  nominal if params.predict_nominal_course else None, b)
    best = np.argmin(cost, axis=1)
    chi = np.where(due, np.where(active, chi_all[best], 0.0), state.chi_last_rad)
    p = np.where(due, np.where(active, p_all[best], 1.0), state.p_last)
    t_chosen = np.where(due, t_min, state.t_chosen_min)
    return SBMPCChoice(chi, p, active, cost), SBMPCState(chi, p, t_chosen)
