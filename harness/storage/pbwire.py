"""The protobuf wire format for many messages at once, in numpy (the recordings' per-step messages).

A recording sends the same few message shapes at every step of a run (a frame transform, a scene
of ships, a fix, ...). Building each as a tree of Python message objects was most of a
recording's cost, so each field is encoded for all steps at once: a `Rows` holds n byte strings
(one per message, contiguous), and the functions here build fields, nested messages and
repeated fields row-wise with array operations. `mcap_writer` now writes its messages with
`pbprog` (the same fields listed once and written by one compiled loop: a few hundred numpy
calls per run were most of this form's cost) and uses `Rows`, `take` and `group` from here; the
field builders stay as the numpy form `pbprog` is tested against (tests/harness/storage/test_pbprog.py).

The encoding is the one prost (the foxglove-sdk's encoder) writes, so the bytes equal the SDK's
`encode()` of the same message (tests/harness/storage/test_mcap_fast.py checks every topic):
fields in declaration order, proto3 scalars left out when they are zero (0.0 and -0.0, false,
0, ""), a nested message always written when set (even empty), repeated messages one field each.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import Sequence

import numpy as np

U8 = np.uint8
VARINT, FIXED64, LENGTH = 0, 1, 2
_MAX_VARINT_BYTES = 10


@dataclass(frozen=True)
class Rows:
    """n byte strings: row i is data[offsets[i]:offsets[i + 1]] (offsets[0] == 0, rows contiguous)."""

    data: np.ndarray     # uint8
    offsets: np.ndarray  # int64, n + 1

    @property
    def n(self) -> int:
        return self.offsets.size - 1

    @functools.cached_property
    def lengths(self) -> np.ndarray:
        # Cached (a frozen dataclass's cached_property writes the instance dict directly): a
        # row set's lengths are read once per field that wraps or joins it.
        return np.diff(self.offsets)

    def tolist(self) -> list[bytes]:
        blob, off = self.data.tobytes(), self.offsets.tolist()
        return [blob[a:b] for a, b in zip(off[:-1], off[1:])]


def _rows(data: np.ndarray, lengths: np.ndarray) -> Rows:
    offsets = np.zeros(lengths.size + 1, dtype=np.int64)
    np.cumsum(lengths, out=offsets[1:])
    return Rows(np.ascontiguousarray(data, dtype=U8), offsets)


class Joined:
    """Rows not laid out yet: row i is the concatenation of row i of each leaf (a Rows, left out
    of the rows where its mask, if any, is false). `concat`, `message` and `keep` return one
    and flatten the Joined they are given, so a nested message is laid out once, when it is read
    (`data`, `offsets`, `tolist`), instead of once per nesting level."""

    def __init__(self, leaves: list[tuple[Rows, np.ndarray | None]], lengths: np.ndarray):
        self.leaves, self.lengths, self._laid = leaves, lengths, None

    @property
    def n(self) -> int:
        return self.lengths.size

    def rows(self) -> Rows:
        if self._laid is None:
            self._laid = _layout(self.leaves, self.lengths)
        return self._laid

    @property
    def data(self) -> np.ndarray:
        return self.rows().data

    @property
    def offsets(self) -> np.ndarray:
        return self.rows().offsets

    def tolist(self) -> list[bytes]:
        return self.rows().tolist()


AnyRows = Rows | Joined


def _leaves(p: AnyRows) -> list[tuple[Rows, np.ndarray | None]]:
    return p.leaves if isinstance(p, Joined) else [(p, None)]


def _laid(p: AnyRows) -> Rows:
    return p.rows() if isinstance(p, Joined) else p


def _layout(leaves: list[tuple[Rows, np.ndarray | None]], lengths: np.ndarray) -> Rows:
    """The leaves laid row-wise: each into a padded (n, widest row) block (a reshape when its rows
    are all one length, a boolean mask otherwise: whole-array copies, not a gather per byte), and
    the valid bytes read out row-major in one pass."""
    n = lengths.size
    lens = [r.lengths for r, _ in leaves]
    widths = [int(ln.max()) if n else 0 for ln in lens]
    fixed = [n == 0 or int(ln.min()) == w for ln, w in zip(lens, widths)]
    total_w = sum(widths)
    block = np.empty((n, total_w), dtype=U8)
    masked = not all(fixed) or any(m is not None for _, m in leaves)
    valid = np.empty((n, total_w), dtype=bool) if masked else None
    col = 0
    for (r, present), ln, w, is_fixed in zip(leaves, lens, widths, fixed):
        if not w:
            continue
        if is_fixed:
            block[:, col:col + w] = r.data.reshape(n, w)
            if valid is not None:
                valid[:, col:col + w] = True if present is None else present[:, None]
        else:
            mask = np.arange(w)[None, :] < ln[:, None]
            block[:, col:col + w][mask] = r.data
            valid[:, col:col + w] = mask if present is None else mask & present[:, None]
        col += w
    return _rows(block.reshape(-1) if valid is None else block[valid], lengths)


def _tag(field: int, wire: int) -> int:
    if not 1 <= field < 16:      # one-byte keys are all the recordings need
        raise ValueError(f"field number {field} outside 1..15")
    return field << 3 | wire


def const(b: bytes, n: int) -> Rows:
    """The same bytes in every row."""
    one = np.frombuffer(b, dtype=U8)
    return Rows(np.broadcast_to(one, (n, one.size)).reshape(-1), np.arange(n + 1, dtype=np.int64) * one.size)


def from_bytes(items: Sequence[bytes]) -> Rows:
    return _rows(np.frombuffer(b"".join(items), dtype=U8), np.fromiter(map(len, items), np.int64, len(items)))


_VARINT_LIMITS = np.array([1 << (7 * k) for k in range(1, 9)], dtype=np.int64)   # 128, 16384, ...


def varints(values: np.ndarray) -> Rows:
    """Each value as a base-128 varint (non-negative integers below 2**56)."""
    v = np.asarray(values, dtype=np.int64).reshape(-1)
    if v.size and (v.min() < 0 or v.max() >= _VARINT_LIMITS[-1]):
        raise ValueError("varint out of range")
    nbytes = np.searchsorted(_VARINT_LIMITS, v, side="right") + 1
    width = int(nbytes.max()) if v.size else 1
    groups = (v[:, None] >> (7 * np.arange(width, dtype=np.int64))[None, :]) & 0x7F
    cols = np.arange(width)[None, :]
    groups |= np.where(cols < nbytes[:, None] - 1, 0x80, 0)
    enc = groups.astype(U8)
    if width == 1:
        return Rows(enc.reshape(-1), np.arange(v.size + 1, dtype=np.int64))
    return _rows(enc[cols < nbytes[:, None]], nbytes.astype(np.int64))


def concat(*parts: AnyRows) -> Joined:
    """Row-wise concatenation: row i = parts[0] row i + parts[1] row i + ... (laid out when read)."""
    n = parts[0].n
    if any(p.n != n for p in parts):
        raise ValueError("parts of different row counts")
    lengths = parts[0].lengths.copy() if len(parts) > 1 else parts[0].lengths
    for p in parts[1:]:
        lengths += p.lengths
    return Joined([leaf for p in parts for leaf in _leaves(p)], lengths)


def take(rows: AnyRows, idx: np.ndarray) -> Rows:
    """Rows idx (in that order, repeats allowed)."""
    rows = _laid(rows)
    idx = np.asarray(idx, dtype=np.intp)
    lens = rows.lengths[idx]
    out = _rows(np.empty(int(lens.sum()), dtype=U8), lens)
    if out.data.size:
        src = np.arange(out.data.size) - np.repeat(out.offsets[:-1] - rows.offsets[idx], lens)
        out.data[:] = rows.data[src]
    return out


def keep(rows: AnyRows, present: np.ndarray) -> Joined:
    """Rows where present holds; empty rows elsewhere (a field left out)."""
    present = np.asarray(present, dtype=bool)
    leaves = [(r, present if m is None else m & present) for r, m in _leaves(rows)]
    return Joined(leaves, np.where(present, rows.lengths, 0))


def group(rows: AnyRows, counts: np.ndarray) -> Rows:
    """Consecutive rows joined: output row g is the next counts[g] rows, concatenated."""
    rows = _laid(rows)
    ends = np.cumsum(np.asarray(counts, dtype=np.int64))
    if ends.size and ends[-1] != rows.n:
        raise ValueError("counts do not cover the rows")
    return Rows(rows.data, np.concatenate([[0], rows.offsets[ends]]).astype(np.int64))


# ----------------------------------------------------------------------------- fields


def double(field: int, values: np.ndarray) -> Rows:
    """A double field per row, left out where the value is zero (proto3)."""
    v = np.ascontiguousarray(values, dtype="<f8").reshape(-1)
    rec = np.empty((v.size, 9), dtype=U8)
    rec[:, 0] = _tag(field, FIXED64)
    rec[:, 1:] = v.view(U8).reshape(-1, 8)
    present = v != 0.0
    if present.all():
        return Rows(rec.reshape(-1), np.arange(v.size + 1, dtype=np.int64) * 9)
    return _rows(rec[present].reshape(-1), present.astype(np.int64) * 9)


def uint(field: int, values: np.ndarray) -> Rows:
    """A varint field per row (int64 / int32 / enum, non-negative), left out where zero."""
    v = np.asarray(values, dtype=np.int64).reshape(-1)
    body = varints(v)
    return keep(concat(const(bytes([_tag(field, VARINT)]), v.size), body), v != 0)


def flag(field: int, value: bool, n: int) -> Rows:
    return const(bytes([_tag(field, VARINT), 1]) if value else b"", n)


def string(field: int, values: Sequence[str] | str, n: int | None = None) -> Rows:
    """A string field: one string for every row (n rows) or one per row; "" is left out."""
    if isinstance(values, str):
        return const(_length_delimited(field, values.encode("utf-8")) if values else b"", int(n))
    return message(field, from_bytes([s.encode("utf-8") for s in values]), omit_empty=True)


def message(field: int, body: AnyRows, *, omit_empty: bool = False) -> AnyRows:
    """A length-delimited field wrapping each row (a nested message is written even when empty)."""
    out = concat(const(bytes([_tag(field, LENGTH)]), body.n), varints(body.lengths), body)
    return keep(out, body.lengths > 0) if omit_empty else out


def _length_delimited(field: int, payload: bytes) -> bytes:
    return bytes([_tag(field, LENGTH)]) + varints(np.array([len(payload)])).data.tobytes() + payload
