"""`pbprog.Program` (one compiled loop per message set) against `pbwire` (numpy field by field)
and the SDK's own `encode()`: the same bytes, row for row."""

from __future__ import annotations

import foxglove.messages as fm
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from harness.storage import pbwire as pb
from harness.storage.pbprog import Program

SPECIAL = [0.0, -0.0, np.nan, np.inf, -np.inf, 5e-324, 1e308]


def _doubles(rng, n):
    v = rng.normal(size=n) * 10.0 ** rng.integers(-3, 6, n)
    pick = rng.random(n) < 0.3
    v[pick] = rng.choice(SPECIAL, int(pick.sum()))
    return v


@settings(max_examples=60, deadline=None)
@given(n=st.integers(0, 40), seed=st.integers(0, 2**32 - 1), width=st.sampled_from([0, 5, 130, 20_000]))
def test_a_program_writes_the_bytes_pbwire_writes(n, seed, width):
    """Doubles (zeros, -0.0, NaN, inf left out or kept as proto3 says), varints up to 2**56,
    nested messages of lengths needing one to three varint bytes, masked fields, strings (empty
    ones left out), constants chosen per row and spans of a blob."""
    rng = np.random.default_rng(seed)
    x, y = _doubles(rng, n), _doubles(rng, n)
    u = rng.integers(0, 2**56, n) >> rng.integers(0, 56, n)
    u[rng.random(n) < 0.3] = 0
    mask = rng.random(n) < 0.5
    strings = [bytes(rng.integers(0, 256, int(k), dtype=np.uint8)) for k in rng.integers(0, width + 1, n)]
    choices = [b"", b"abc", bytes(range(256)) * (width // 256 + 1)]
    key = rng.integers(0, len(choices), n)
    blob = bytes(rng.integers(0, 256, 3 * width + 1, dtype=np.uint8))
    start = rng.integers(0, len(blob) + 1, n)
    end = np.minimum(len(blob), start + rng.integers(0, width + 1, n))

    p = Program(n)
    with p.message(1):
        p.double(1, x)
        with p.message(2):
            p.double(2, y)
            p.uint(3, u)
    with p.where(mask), p.message(4):
        p.const(b"\x08\x01")
        p.string(6, strings)
    p.const_by(choices, key)
    with p.message(5):
        p.span(blob, start, end)
    got = p.run().tolist()

    blob_rows = pb.from_bytes([blob[a:b] for a, b in zip(start, end)]) if n else pb.from_bytes([])
    want = pb.concat(
        pb.message(1, pb.concat(pb.double(1, x), pb.message(2, pb.concat(pb.double(2, y), pb.uint(3, u))))),
        pb.keep(pb.message(4, pb.concat(pb.const(b"\x08\x01", n),
                                        pb.message(6, pb.from_bytes(strings), omit_empty=True))), mask),
        pb.take(pb.from_bytes(choices), key),
        pb.message(5, blob_rows)).tolist() if n else []
    assert got == want


def test_a_program_writes_what_the_sdk_encodes():
    rng = np.random.default_rng(3)
    x, y, z = rng.normal(size=(3, 50)) * 1000
    x[::4] = 0.0
    p = Program(50)
    with p.message(1), p.message(1):          # pose, its position
        p.double(1, x)
        p.double(2, y)
        p.double(3, z)
    p.double(2, y)
    # Fields after pose (1) and shaft_length (2), in declaration order: encoded once by the SDK.
    p.const(fm.ArrowPrimitive(head_length=150.0, color=fm.Color(r=1.0, a=1.0)).encode())
    got = p.run().tolist()
    for i, row in enumerate(got):
        pose = fm.Pose(position=fm.Vector3(x=float(x[i]), y=float(y[i]), z=float(z[i])))
        sdk = fm.ArrowPrimitive(pose=pose, shaft_length=float(y[i]), head_length=150.0,
                                color=fm.Color(r=1.0, a=1.0)).encode()
        assert row == sdk, f"row {i}"


def test_optional_fields_and_long_keys():
    """`finite` writes zeros and leaves out NaN and inf (an optional double's null), `keep_empty`
    writes an empty string that is set, and field numbers above 15 take two-byte keys."""
    p = Program(4)
    p.finite(1, np.array([0.0, np.nan, -np.inf, 2.5]))
    p.string(300, [b"", b"a", b"", b"bc"], keep_empty=True)
    p.uint(16, np.array([0, 1, 300, 0]))
    rows = p.run().tolist()
    assert rows[0] == b"\x09" + np.float64(0.0).tobytes() + b"\xe2\x12\x00"
    assert rows[1] == b"\xe2\x12\x01a" + b"\x80\x01\x01"
    assert rows[2] == b"\xe2\x12\x00" + b"\x80\x01\xac\x02"
    assert rows[3] == b"\x09" + np.float64(2.5).tobytes() + b"\xe2\x12\x02bc"


def test_bad_programs_are_refused():
    p = Program(3)
    with pytest.raises(ValueError, match="field 1: a negative varint"):
        p.uint(1, np.array([1, -1, 2]))
    with pytest.raises(ValueError, match="field 2: varints of integers"):
        p.uint(2, np.array([1.5, 2.0, 3.0]))
    with pytest.raises(ValueError, match="outside the choices"):
        p.const_by([b"a"], np.array([0, 1, 0]))
    with pytest.raises(ValueError, match="3 rows"):
        p.string(1, [b"a"])
    with pytest.raises(ValueError, match="span outside"):
        p.span(b"abc", np.array([0, 0, 2]), np.array([1, 4, 3]))
    with pytest.raises(ValueError, match="field number"):
        p.double(0, np.zeros(3))
    with pytest.raises(ValueError, match="field number"):
        p.double(1 << 29, np.zeros(3))
    q = Program(1)
    with pytest.raises(ValueError, match="still open"):
        with q.message(1):
            q.run()
