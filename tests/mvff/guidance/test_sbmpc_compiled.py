"""The compiled SB-MPC kernel (mvff.guidance.sbmpc_compiled) against the numpy form, bit for bit.

Bit for bit holds when both forms use the same elementary functions. NumPy 2 dispatches float64
sin, cos, exp, arctan2 ... to its own AVX-512 code where the CPU has it, and that code differs from
libm (which the compiled kernel calls) by a few ULP. So on such a CPU the bit-for-bit tests run in
a child interpreter with numpy's AVX-512 dispatch switched off (NPY_DISABLE_CPU_FEATURES), and in
this process the two forms are held to RTOL with the same choices.
"""

import os
import subprocess
import sys
import zlib

import numpy as np
import pytest

from mvff.fuzzy.rulebase import load_rule_base, rule_base_names
from mvff.fuzzy.stack import RuleBaseStack
from mvff.guidance.sbmpc import (DEFAULT_PARAMS, RouteFollowing, SBMPCState, candidate_costs, choose,
                                 transitional_cost)
from mvff.guidance.sbmpc_compiled import compiles, worst_hazard
from mvff.navigators.builtins import SBMPC
from mvff.sim import SimContext, simulate
from mvff.units import kn_to_nm_per_min

TAU_COURSE = 1.084 / (3.553 * 0.08)
TAU_SPEED = 1.0 / 0.86


def random_batch(seed: int, n: int = 60, m: int = 3, rules=None):
    """Own ships on and off a northbound leg (some beyond the 10 nm safe region, so the escape
    mode is in the prediction), targets from 0.2 to 8 nm away (inside d_safe and d_close, so the
    collision and COLREG terms fire) in every direction, some slots empty."""
    rng = np.random.default_rng(seed)
    east = rng.choice([0.0, 1.0, -3.0, 12.0]) + rng.uniform(-2.0, 2.0, n)
    east[:3] = [0.0, 10.5, -11.0]
    north = rng.uniform(0.0, 30.0, n)
    pos = np.stack([north, east], axis=1)
    heading = rng.uniform(-np.pi, np.pi, n)
    u = kn_to_nm_per_min(rng.uniform(8.0, 20.0, n))
    rng_nm = rng.uniform(0.2, 8.0, (n, m))
    brg = rng.uniform(-np.pi, np.pi, (n, m))
    tgt_pos = pos[:, None, :] + np.stack([rng_nm * np.cos(brg), rng_nm * np.sin(brg)], axis=2)
    tc = rng.uniform(-np.pi, np.pi, (n, m))
    ts = kn_to_nm_per_min(rng.uniform(0.0, 25.0, (n, m)))
    ts[:, 0][::7] = 0.0                                    # a static target now and then
    tgt_vel = np.stack([ts * np.cos(tc), ts * np.sin(tc)], axis=2)
    present = rng.uniform(size=(n, m)) < 0.8
    present[:, 0] = True
    legs = np.zeros((n, 2))
    rules = rules or load_rule_base(None)
    route = RouteFollowing(start=legs, end=np.column_stack([np.full(n, 60.0), np.zeros(n)]),
                           direction=np.tile([1.0, 0.0], (n, 1)), length_nm=np.full(n, 60.0),
                           mode_number=rng.choice([0.0, 3.0, 5.0, 10.0], n), mode_max=np.full(n, 10.0),
                           safe_width_nm=np.full(n, 10.0), rules=rules, rule_rows=np.zeros(n, dtype=np.intp))
    chi_d = route(np.arange(n), pos[:, None, 0], pos[:, None, 1])[:, 0]
    state = SBMPCState(np.radians(rng.choice([-30.0, 0.0, 15.0], n)), rng.choice([0.5, 1.0], n), np.full(n, -np.inf))
    own = dict(pos=pos, course_rad=heading, speed=u * rng.uniform(0.5, 1.0, n), chi_d=chi_d, u_service=u,
               course_tc_min=np.full(n, TAU_COURSE) * rng.uniform(0.5, 2.0, n),
               speed_tc_min=np.full(n, TAU_SPEED))
    return own, dict(tgt_pos=tgt_pos, tgt_vel=tgt_vel, tgt_present=present), state, route


def bits(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=float).view(np.int64)


# numpy's dispatch targets whose float64 transcendental functions are not libm's
AVX512_TARGETS = ("X86_V4", "AVX512_SKX", "AVX512_CLX", "AVX512_CNL", "AVX512_ICL", "AVX512_SPR")
CHILD = "MVFF_SBMPC_BITS_CHILD"
RTOL = 1e-12                 # measured on an AVX-512 CPU: at most 142 ULP on a cancelling sum, < 1e-15


def numpy_avx512_on() -> list[str]:
    from numpy._core._multiarray_umath import __cpu_features__
    return [name for name in AVX512_TARGETS if __cpu_features__.get(name)]


def assert_same(actual: np.ndarray, desired: np.ndarray, what: str = "") -> None:
    """To the bit, unless numpy's AVX-512 functions are in play here (then see the module doc)."""
    if numpy_avx512_on() and not os.environ.get(CHILD):
        np.testing.assert_allclose(actual, desired, rtol=RTOL, atol=0.0, err_msg=what)
    else:
        np.testing.assert_array_equal(bits(actual), bits(desired), err_msg=what)


@pytest.mark.slow
def test_bit_for_bit_with_numpy_on_libm_functions():
    """On an AVX-512 CPU, the bit tests of this module again, in a child with that dispatch off."""
    on = numpy_avx512_on()
    if os.environ.get(CHILD) or not on:
        return                               # in the child, or on a CPU without it: the tests here are bitwise
    env = {**os.environ, CHILD: "1", "NPY_DISABLE_CPU_FEATURES": " ".join(on)}
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", __file__,
                           "-k", "to_the_bit or choose_compiled or bit_for_bit"],
                          env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-2000:]


PARAMS = {
    "default": DEFAULT_PARAMS,
    "held-course": DEFAULT_PARAMS.model_copy(update={"predict_nominal_course": False}),
    "q-2": DEFAULT_PARAMS.model_copy(update={"q": 2.0, "p": 0.5}),
    "q-half": DEFAULT_PARAMS.model_copy(update={"q": 0.5, "p": 2.0}),
    "q-3-wide": DEFAULT_PARAMS.model_copy(update={"q": 3.0, "d_safe_nm": 2.5, "d_close_nm": 6.0}),
}


@pytest.mark.parametrize("rule_base", rule_base_names())
@pytest.mark.parametrize("name", list(PARAMS))
def test_costs_equal_the_numpy_form_to_the_bit(name, rule_base):
    params = PARAMS[name]
    own, tgt, state, route = random_batch(zlib.crc32(f"{name}/{rule_base}".encode()) % 1000, rules=load_rule_base(rule_base))
    nominal = route if params.predict_nominal_course else None
    numpy_form = candidate_costs(**own, **tgt, state=state, params=params, nominal=nominal)
    compiled = candidate_costs(**own, **tgt, state=state, params=params, nominal=nominal, compiled=True)
    assert np.isfinite(numpy_form).all()
    # The batch exercises every term: collisions inside d_safe, COLREG penalties, and neither.
    worst = numpy_form - candidate_costs(**own, **{**tgt, "tgt_present": np.zeros_like(tgt["tgt_present"])},
                                         state=state, params=params, nominal=nominal)
    assert (worst > params.kappa).any() and (worst == params.kappa).any() and (worst == 0.0).any()
    assert_same(compiled, numpy_form)


def test_choose_compiled_equals_choose_numpy_with_held_and_due_rows():
    own, tgt, state, route = random_batch(5, n=80)
    t = np.zeros(80)
    state = SBMPCState(state.chi_last_rad, state.p_last, np.where(np.arange(80) % 3 == 0, -0.1, -np.inf))
    tgt["tgt_pos"][::5] += 40.0                           # some rows with no target within d_init
    a, sa = choose(t, **own, **tgt, state=state, nominal=route, compiled=False)
    b, sb = choose(t, **own, **tgt, state=state, nominal=route, compiled=True)
    assert a.active.any() and not a.active.all()
    for x, y in ((a.chi_rad, b.chi_rad), (a.p, b.p), (sa.chi_last_rad, sb.chi_last_rad),
                 (sa.p_last, sb.p_last), (sa.t_chosen_min, sb.t_chosen_min)):
        np.testing.assert_array_equal(bits(x), bits(y))          # the same choices, whatever the CPU
    assert_same(a.cost, b.cost, "cost")
    np.testing.assert_array_equal(a.active, b.active)


def test_a_stack_of_rule_bases_or_a_function_stays_with_the_numpy_form():
    members = [load_rule_base(name) for name in rule_base_names()]
    _, _, _, route = random_batch(1, n=4)
    stacked = RouteFollowing(**{**route.__dict__, "rules": RuleBaseStack.of(members)})
    assert compiles(route, DEFAULT_PARAMS)
    assert not compiles(stacked, DEFAULT_PARAMS)
    assert not compiles(lambda rows, n, e: np.zeros(n.shape), DEFAULT_PARAMS)
    assert compiles(stacked, PARAMS["held-course"])


def encounter(i: int, bearing_deg: float, course_deg: float):
    b = np.radians(bearing_deg)
    return {
        "id": f"enc-{i}", "duration_min": 30.0, "dt_min": 0.1,
        "own_ship": {"north_nm": 0.0, "east_nm": 0.5 * (i % 3), "heading_deg": 0.0, "speed_kn": 15.0,
                     "waypoints": [{"north_nm": 0.0, "east_nm": 0.0}, {"north_nm": 20.0, "east_nm": 0.0}],
                     "navigator": {"kind": "sbmpc"}},
        "obstacles": [{"id": "t", "kind": "moving", "north_nm": 6.0 * np.cos(b), "east_nm": 6.0 * np.sin(b),
                       "course_deg": course_deg, "speed_kn": 12.0}],
    }


def test_whole_runs_are_identical_with_the_numpy_form(monkeypatch):
    """Head-on, crossing from starboard and from port, overtaking: the same trajectories."""
    from mvff.scenario_io import scenario_from_dict

    scenarios = [scenario_from_dict(encounter(i, b, c))
                 for i, (b, c) in enumerate([(0.0, 180.0), (40.0, 270.0), (-40.0, 90.0), (5.0, 0.0)])]
    compiled = simulate(scenarios, SimContext.default())
    monkeypatch.setattr(SBMPC, "compiled", False)
    numpy_form = simulate(scenarios, SimContext.default())
    assert (np.abs(compiled.psi_ca_deg[np.isfinite(compiled.psi_ca_deg)]) > 0).any()   # it did avoid
    for name in ("own_north_nm", "own_east_nm", "own_heading_deg", "psi_ca_deg"):
        np.testing.assert_array_equal(getattr(compiled, name), getattr(numpy_form, name), err_msg=name)


def assert_least_only_keeps_the_choice(full: np.ndarray, least: np.ndarray) -> None:
    """least_only: the same np.argmin per row, every finite cost the full one's bits, and a
    candidate left (+inf) only where its full cost is above the least, or equal at a later index."""
    pick = np.argmin(full, axis=1)
    np.testing.assert_array_equal(np.argmin(least, axis=1), pick)
    costed = np.isfinite(least)
    np.testing.assert_array_equal(bits(least[costed]), bits(full[costed]))
    assert costed[np.arange(full.shape[0]), pick].all()
    least_cost = full[np.arange(full.shape[0]), pick][:, None]
    index = np.arange(full.shape[1])[None, :]
    beaten = (full > least_cost) | ((full == least_cost) & (index > pick[:, None]))
    assert beaten[~costed].all()


@pytest.mark.parametrize("rule_base", rule_base_names())
@pytest.mark.parametrize("name", list(PARAMS))
def test_least_only_gives_the_full_evaluations_choice(name, rule_base):
    """Branch and bound: the same pick as costing every candidate, from the same bits."""
    params = PARAMS[name]
    own, tgt, state, route = random_batch(zlib.crc32(f"least/{name}/{rule_base}".encode()) % 1000,
                                          rules=load_rule_base(rule_base))
    tgt["tgt_pos"][::4] += 6.0                            # some rows whose targets stay beyond reach
    nominal = route if params.predict_nominal_course else None
    full = candidate_costs(**own, **tgt, state=state, params=params, nominal=nominal, compiled=True)
    least = candidate_costs(**own, **tgt, state=state, params=params, nominal=nominal, compiled=True,
                            least_only=True)
    assert_least_only_keeps_the_choice(full, least)
    assert np.isinf(least).mean() > 0.3                   # it did leave candidates


def hazard_in_order(own, tgt, state, params, route, order):
    """candidate_costs(least_only=True), with the rows' candidates costed in `order`."""
    chi, p = params.candidates()
    f = transitional_cost(chi, p, state, params)
    return worst_hazard(**own, **tgt, chi=chi, p=p, params=params, nominal=route, transitional=f,
                        order=order) + f


@pytest.mark.parametrize("how", ["reversed", "shuffled"])
def test_least_only_gives_the_same_choice_whatever_the_order(how):
    """The bound is exact in any order: costed last first, or shuffled, the same pick."""
    own, tgt, state, route = random_batch(11, n=60)
    tgt["tgt_pos"][::4] += 6.0
    k = DEFAULT_PARAMS.candidates()[0].size
    order = (np.tile(np.arange(k)[::-1], (60, 1)) if how == "reversed"
             else np.argsort(np.random.default_rng(2).uniform(size=(60, k)), axis=1))
    full = candidate_costs(**own, **tgt, state=state, nominal=route, compiled=True)
    least = hazard_in_order(own, tgt, state, DEFAULT_PARAMS, route, order)
    assert_least_only_keeps_the_choice(full, least)
    assert np.isinf(least).any()


def test_an_order_that_is_not_a_permutation_is_refused():
    own, tgt, state, route = random_batch(4, n=5)
    k = DEFAULT_PARAMS.candidates()[0].size
    order = np.tile(np.arange(k), (5, 1))
    order[2, 0] = 1                                        # candidate 1 twice, candidate 0 never
    with pytest.raises(ValueError, match="permutation"):
        hazard_in_order(own, tgt, state, DEFAULT_PARAMS, route, order)
    with pytest.raises(ValueError, match="permutation"):
        hazard_in_order(own, tgt, state, DEFAULT_PARAMS, route, order[:, :-1])


@pytest.mark.parametrize("how", ["ascending f", "reversed"])
def test_least_only_breaks_ties_as_argmin_does(how):
    """Only the course-change weights, equal to port and starboard, and no target within reach:
    the three speed factors of the held course tie for the least, and the pick is the first of
    them, whichever is costed first (a bound that left a tie at an earlier index, or skipped one
    whose f equals the least, would pick another)."""
    params = DEFAULT_PARAMS.model_copy(update={"k_dchi_port": 1.0, "k_chi": 0.0, "k_p": 0.0, "k_dp": 0.0})
    own, tgt, state, route = random_batch(3, n=40)
    tgt["tgt_pos"] = tgt["tgt_pos"] + 50.0
    state = SBMPCState(np.zeros(40), np.ones(40), state.t_chosen_min)
    full = candidate_costs(**own, **tgt, state=state, params=params, nominal=route, compiled=True)
    k = params.candidates()[0].size
    least = hazard_in_order(own, tgt, state, params, route,
                            None if how == "ascending f" else np.tile(np.arange(k)[::-1], (40, 1)))
    assert (np.sort(full, axis=1)[:, 0] == np.sort(full, axis=1)[:, 1]).all()   # ties for the least
    assert_least_only_keeps_the_choice(full, least)


def test_least_only_costs_every_candidate_where_a_cost_could_be_nan():
    """np.argmin picks the first NaN, which a left candidate might hide: with a non-finite input,
    a non-finite parameter or a risk bound that overflows, every candidate is costed whole."""
    own, tgt, state, route = random_batch(8, n=20)
    least = candidate_costs(**own, **tgt, state=state, nominal=route, compiled=True, least_only=True)
    assert np.isinf(least).any()                          # finite inputs: candidates are left
    tgt["tgt_vel"][2, 0, 0] = np.nan
    full = candidate_costs(**own, **tgt, state=state, nominal=route, compiled=True)
    least = candidate_costs(**own, **tgt, state=state, nominal=route, compiled=True, least_only=True)
    np.testing.assert_array_equal(bits(least), bits(full))
    # A NaN parameter (model_copy does not validate): every sample within d_close and to
    # starboard costs NaN, so np.argmin's pick is the first such candidate, which only costing
    # every candidate finds.
    bad = DEFAULT_PARAMS.model_copy(update={"kappa": float("nan")})
    _, tgt, _, _ = random_batch(8, n=20)
    full = candidate_costs(**own, **tgt, state=state, params=bad, nominal=route, compiled=True)
    least = candidate_costs(**own, **tgt, state=state, params=bad, nominal=route, compiled=True, least_only=True)
    assert np.isnan(full).any()
    np.testing.assert_array_equal(bits(least), bits(full))
    np.testing.assert_array_equal(np.argmin(least, axis=1), np.argmin(full, axis=1))
    steep = DEFAULT_PARAMS.model_copy(update={"q": 400.0})
    _, tgt, _, _ = random_batch(8, n=20)
    full = candidate_costs(**own, **tgt, state=state, params=steep, nominal=route, compiled=True)
    least = candidate_costs(**own, **tgt, state=state, params=steep, nominal=route, compiled=True,
                            least_only=True)
    np.testing.assert_array_equal(bits(least), bits(full))
