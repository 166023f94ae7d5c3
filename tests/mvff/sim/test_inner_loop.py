"""The compiled inner loop gives the numpy form's bits (mvff/sim/inner_loop.py)."""

import math

import numpy as np
import pytest

from mvff.control.course import CourseController, RudderLimits
from mvff.ships.lee2004 import Lee2004Params
from mvff.sim.inner_loop import advance, advance_in_place, advance_numpy


def _batch(n: int, seed: int):
    rng = np.random.default_rng(seed)
    x = np.stack([rng.uniform(-5, 5, n), rng.uniform(-5, 5, n), rng.uniform(-np.pi, np.pi, n),
                  rng.uniform(-0.4, 0.4, n), rng.uniform(0.0, 0.3, n), rng.uniform(-0.05, 0.05, n)])
    # Paper parameters as scalars, thrust per run (commanded speeds), and a heavier hull.
    ship = Lee2004Params(1.084, 0.62, 3.553, np.where(rng.random(n) < 0.5, 0.86, 0.5), 0.067,
                         rng.uniform(0.0, 0.3, n), -0.0375, np.where(rng.random(n) < 0.5, 0.0, 0.2), 0.86)
    pid = rng.random(n) < 0.5
    controller = CourseController(np.full(n, 0.08), np.where(pid, 0.02, 0.0), np.where(pid, 0.3, 0.0))
    rudder = RudderLimits(np.radians(rng.choice([10.0, 35.0], n)), np.radians(rng.choice([20.0, 120.0], n)))
    target = rng.uniform(-4.0, 4.0, n)
    # Rudders at and beyond the limit, integrals of both signs: every branch of the controller.
    delta = rng.uniform(-0.7, 0.7, n)
    integral = rng.uniform(-0.2, 0.2, n)
    return x, delta, integral, target, ship, controller, rudder


@pytest.mark.parametrize("steps", [1, 10])
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_compiled_inner_loop_gives_the_numpy_bits(seed, steps):
    args = _batch(5_000, seed)
    numpy_form = advance_numpy(*args, 0.01, steps)
    compiled = advance(*args, 0.01, steps)
    for name, a, b in zip(("state", "rudder", "integral"), numpy_form, compiled):
        assert np.array_equal(a, b), f"{name}: max |difference| {np.abs(a - b).max()}"
    # The inputs are not modified.
    again = advance(*args, 0.01, steps)
    assert all(np.array_equal(a, b) for a, b in zip(compiled, again))


def _rows(obj, rows):
    """A parameter dataclass with its per-run arrays cut to `rows` (scalars stay)."""
    return type(obj)(**{k: v[rows] if np.ndim(v) else v for k, v in vars(obj).items()})


def test_one_run_alone_equals_it_in_a_batch():
    x, delta, integral, target, ship, controller, rudder = _batch(50, 4)
    whole = advance(x, delta, integral, target, ship, controller, rudder, 0.01, 10)
    for k in (0, 17, 49):
        rows = np.array([k])
        alone = advance(x[:, rows], delta[rows], integral[rows], target[rows], _rows(ship, rows),
                        _rows(controller, rows), _rows(rudder, rows), 0.01, 10)
        assert np.array_equal(alone[0][:, 0], whole[0][:, k])
        assert alone[1][0] == whole[1][k] and alone[2][0] == whole[2][k]


def test_numpy_cos_and_sin_are_the_c_librarys_here():
    # The compiled loop calls the C library's cos and sin; numpy's float64 ones must agree for the
    # two forms to give the same bits. A failure here means this platform's numpy uses other
    # approximations: the simulator's results would then differ in the last bits from the
    # numpy form (though still repeat exactly run after run).
    x = np.random.default_rng(9).uniform(-8.0, 8.0, 200_000)
    assert np.array_equal(np.cos(x), np.array([math.cos(v) for v in x]))
    assert np.array_equal(np.sin(x), np.array([math.sin(v) for v in x]))


@pytest.mark.parametrize("seed", [0, 1])
def test_advancing_some_columns_in_place_gives_their_bits_and_leaves_the_others(seed):
    """The simulator's form (`advance_in_place`): the live columns of the batch's own arrays get
    the bits `advance` gives them alone; the ended ones are not touched."""
    x, delta, integral, target, ship, controller, rudder = _batch(3_000, seed)
    runs = np.flatnonzero(np.random.default_rng(seed + 10).random(3_000) < 0.6)

    def at(p):   # the columns' parameters alone (scalars stay scalars)
        return type(p)(**{f: (v[runs] if isinstance(v, np.ndarray) else v) for f, v in vars(p).items()})

    want = advance(x[:, runs], delta[runs], integral[runs], target[runs], at(ship), at(controller), at(rudder), 0.01, 10)
    got_x, got_delta, got_integral = x.copy(), delta.copy(), integral.copy()
    advance_in_place(got_x, got_delta, got_integral, target, ship, controller, rudder, 0.01, 10, runs)
    for name, w, g in zip(("state", "rudder", "integral"), want, (got_x[..., runs], got_delta[runs], got_integral[runs])):
        assert w.tobytes() == g.tobytes(), name
    ended = np.setdiff1d(np.arange(3_000), runs)
    assert got_x[:, ended].tobytes() == x[:, ended].tobytes()
    assert got_delta[ended].tobytes() == delta[ended].tobytes() and got_integral[ended].tobytes() == integral[ended].tobytes()
    with pytest.raises(TypeError, match="x must be"):
        advance_in_place(np.asfortranarray(got_x), got_delta, got_integral, target, ship, controller, rudder, 0.01, 1, runs)
    with pytest.raises(IndexError, match="runs must index"):
        advance_in_place(got_x, got_delta, got_integral, target, ship, controller, rudder, 0.01, 1, np.array([3_000]))
