"""mvff.navigators.commands: the compiled fast path decides exactly what the general check does."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from mvff.navigators.commands import (_MAX_SPEED_NM_PER_MIN, COMMAND_MODES, _plainly_sailable, _problem,
                                      command_problem)

K = 7


def _plain(rng: np.random.Generator, k: int = K) -> dict:
    """A command in the built-ins' form: float64 heading, speed and diagnostics, int8 modes."""
    return {"heading_rad": rng.uniform(-np.pi, np.pi, k), "speed_nm_per_min": rng.uniform(0.0, 0.3, k),
            "mode": rng.choice(COMMAND_MODES, k).astype(np.int8),
            "diagnostics": {"psi_tk_rad": rng.uniform(-1.0, 1.0, k), "S": rng.integers(0, 4, k).astype(float)}}


def _args(c: dict, k: int = K) -> tuple:
    return c["heading_rad"], c["speed_nm_per_min"], c["mode"], c["diagnostics"], k


def test_plain_commands_take_the_fast_path():
    rng = np.random.default_rng(1)
    for _ in range(20):
        c = _plain(rng)
        assert _plainly_sailable(*_args(c))
        assert command_problem(*_args(c)) is None
    # No speed and no mode, NaN speeds (keep the service speed), the speed bounds themselves.
    c = _plain(rng)
    c["speed_nm_per_min"], c["mode"] = None, None
    assert _plainly_sailable(*_args(c))
    c = _plain(rng)
    c["speed_nm_per_min"] = np.array([np.nan, 0.0, _MAX_SPEED_NM_PER_MIN, np.nan, 0.1, 0.2, np.nan])
    assert _plainly_sailable(*_args(c))
    assert _plainly_sailable(np.zeros(0), None, np.zeros(0, dtype=np.int8), {}, 0)


def _mutations(c: dict) -> list[tuple[str, dict]]:
    """Commands that differ from the plain `c` in one way; some still sailable, some not."""
    out = []

    def variant(name: str, **update) -> None:
        d = dict(c, diagnostics=dict(c["diagnostics"]))
        for key, value in update.items():
            if key.startswith("diag_"):
                d["diagnostics"][key[5:]] = value
            else:
                d[key] = value
        out.append((name, d))

    h, s, m = c["heading_rad"], c["speed_nm_per_min"], c["mode"]
    for bad in (np.nan, np.inf, -np.inf):
        variant(f"heading {bad}", heading_rad=np.where(np.arange(K) == 3, bad, h))
        variant(f"diagnostic {bad} (allowed)", diag_x=np.where(np.arange(K) == 2, bad, h))
    variant("heading sum overflows (finite values)", heading_rad=np.full(K, 1e308))
    for bad in (-1e-12, -5.0, _MAX_SPEED_NM_PER_MIN * (1 + 1e-12), 1e9, np.inf, -np.inf):
        variant(f"speed {bad}", speed_nm_per_min=np.where(np.arange(K) == 4, bad, s))
    for bad in (-1, 3, 99, 127):
        variant(f"mode {bad}", mode=np.where(np.arange(K) == 1, bad, m).astype(np.int8))
    variant("mode int64", mode=m.astype(np.int64))
    variant("mode uint8", mode=m.astype(np.uint8))
    variant("mode float", mode=m.astype(float))
    variant("mode bool", mode=m.astype(bool))
    variant("heading float32", heading_rad=h.astype(np.float32))
    variant("heading int", heading_rad=np.zeros(K, dtype=np.int64))
    variant("heading complex", heading_rad=h + 0j)
    variant("heading strings", heading_rad=np.array(["a"] * K))
    variant("heading list", heading_rad=list(h))
    variant("heading wrong length", heading_rad=h[:-1])
    variant("heading 2-d", heading_rad=h.reshape(1, K))
    variant("heading masked-array subclass", heading_rad=h.view(np.ma.MaskedArray))
    variant("heading big-endian", heading_rad=h.astype(">f8"))
    variant("mode big-endian", mode=m.astype(">i8"))
    variant("speed big-endian", speed_nm_per_min=s.astype(">f8"))
    variant("speed list", speed_nm_per_min=list(s))
    variant("speed int", speed_nm_per_min=np.zeros(K, dtype=np.int64))
    variant("speed wrong length", speed_nm_per_min=s[:2])
    variant("diagnostic bool", diag_flag=np.ones(K, dtype=bool))
    variant("diagnostic int", diag_count=np.ones(K, dtype=np.int32))
    variant("diagnostic strings", diag_d=np.array(["x"] * K))
    variant("diagnostic wrong length", diag_d=np.ones(K + 1))
    variant("diagnostic name empty", diag_=np.ones(K))
    d = dict(c, diagnostics={**c["diagnostics"], 3: np.ones(K)})
    out.append(("diagnostic name not a string", d))
    return out


def test_every_mutation_gets_the_general_checks_answer():
    rng = np.random.default_rng(2)
    refused = taken = 0
    for _ in range(5):
        for name, c in _mutations(_plain(rng)):
            expected = _problem(*_args(c))
            assert command_problem(*_args(c)) == expected, name
            if _plainly_sailable(*_args(c)):
                taken += 1
                assert expected is None, f"{name}: the fast path passed a command the general check refuses"
            refused += expected is not None
    assert refused >= 5 * 25 and taken >= 5 * 4     # both kinds really are exercised


@given(st.lists(st.floats(allow_nan=True, allow_infinity=True, width=64), min_size=1, max_size=6),
       st.lists(st.integers(-3, 5), min_size=1, max_size=6))
def test_any_values_same_answer(values, modes):
    k = min(len(values), len(modes))
    h = np.array(values[:k], dtype=float)
    s = np.array(values[::-1][:k], dtype=float)
    m = np.array(modes[:k], dtype=np.int8)
    for speed in (None, s, np.abs(s) * 0.01):
        args = (h, speed, m, {"d": s}, k)
        assert command_problem(*args) == _problem(*args)
        if _plainly_sailable(*args):
            assert _problem(*args) is None


@pytest.mark.parametrize("k", [1, 500])
def test_a_refused_command_is_still_named(k):
    h = np.zeros(k)
    h[-1] = np.nan
    assert command_problem(h, None, None, {}, k) == "heading_rad holds NaN or infinite values"
