"""Protobuf messages of many rows at once, as a small program run by one compiled loop.

`pbwire` builds each field for all rows with numpy calls; a recording's per-step messages need
a few hundred of them per run, and their fixed cost per call (not the bytes) was most of a
recording's encoding time. A `Program` instead lists the message's fields once, in order
(doubles and varints from columns, constant or per-row byte strings, ranges of a blob, nested
messages, fields present only where a mask holds), and the compiled loop (`_pbprog_loop`) writes
every row, op by op over all rows: `program_sizes` first, then `program_write` into a buffer of
exactly their total. The bytes are the same as `pbwire`'s (the prost encoding: declaration
order, proto3 zeros left out, nested messages always written, empty strings left out):
tests/harness/storage/test_pbprog.py checks them against `pbwire` and the SDK's `encode()`.

Values are computed by numpy before they are added (the loop only copies bytes), so a double
written here has numpy's bits.

    p = Program(n)
    with p.message(1):              # a nested message, field 1
        p.double(1, x)              # one double per row, left out where 0
    p.const(b"...")                 # the same bytes in every row
    rows = p.run()                  # pbwire.Rows: row i's bytes
"""

from __future__ import annotations

import contextlib
from typing import Iterator, Sequence

import numpy as np

from harness.storage.pbwire import FIXED64, LENGTH, VARINT, Rows

__all__ = ["Program"]

# The compiled loop's opcodes (`_pbprog_loop` imports them): a row of the ops is (opcode, a, b,
# c). Tags are written as varints (field numbers above 15 take two bytes). OPEN is (tag, message
# number), CLOSE (the message number of its OPEN).
OPEN, CLOSE, DOUBLE, UINT, RAW, BYTES, BYTES_SET, RANGE, SKIP_UNLESS, FINITE = range(10)
ROW_KEY, NO_KEY = -2, -1       # a blob op's key column: the row itself, or one blob for every row


def _tag(field: int, wire: int) -> int:
    if not 1 <= field < 1 << 29:
        raise ValueError(f"field number {field} outside 1..2**29-1")
    return field << 3 | wire


class Program:
    """The fields of an n-row message set, in order; `run` encodes every row."""

    def __init__(self, n: int):
        self.n = int(n)
        self._ops: list[tuple[int, int, int, int]] = []
        self._f64: list[np.ndarray] = []
        self._i64: list[np.ndarray] = []
        self._blobs: list[bytes] = []
        self._depth = 0
        self._messages = 0       # nested messages opened (each has its length per row)

    # --------------------------------------------------------------------- columns and blobs

    def _column(self, columns: list, values, dtype) -> int:
        v = np.asarray(values, dtype=dtype)
        if v.shape != (self.n,):       # a scalar for every row (broadcast_to costs ~10 us a call)
            v = np.broadcast_to(v, (self.n,))
        columns.append(v)
        return len(columns) - 1

    def _column_f64(self, values) -> int:
        return self._column(self._f64, values, np.float64)

    def _column_i64(self, values) -> int:
        return self._column(self._i64, values, np.int64)

    def _add_blobs(self, items: Sequence[bytes]) -> int:
        first = len(self._blobs)
        self._blobs.extend(items)
        return first

    def _op(self, op: int, a: int = 0, b: int = 0, c: int = 0) -> None:
        self._ops.append((op, a, b, c))

    # --------------------------------------------------------------------- fields

    def double(self, field: int, values) -> None:
        """A double per row (or one for all), left out where it is zero."""
        self._op(DOUBLE, _tag(field, FIXED64), self._column_f64(values))

    def finite(self, field: int, values) -> None:
        """A proto3 `optional double` per row: written where the value is finite (zero
        included), left out (null) where it is not."""
        self._op(FINITE, _tag(field, FIXED64), self._column_f64(values))

    def uint(self, field: int, values) -> None:
        """A varint per row (non-negative integers: int64 / enum), left out where it is zero."""
        v = np.asarray(values)
        if v.dtype.kind not in "iub":
            raise ValueError(f"field {field}: varints of integers, got dtype {v.dtype}")
        column = self._column_i64(v)
        if self._i64[column].size and self._i64[column].min() < 0:
            raise ValueError(f"field {field}: a negative varint ({int(self._i64[column].min())}); "
                             "non-negative integers expected")
        self._op(UINT, _tag(field, VARINT), column)

    def const(self, data: bytes) -> None:
        """The same raw bytes in every row (a constant part, e.g. an SDK `encode()`)."""
        if data:
            self._op(RAW, 0, self._add_blobs([data]), NO_KEY)

    def const_by(self, choices: Sequence[bytes], key: np.ndarray) -> None:
        """Raw bytes chosen per row: choices[key[row]]."""
        key = np.asarray(key, dtype=np.int64)
        if key.size and (key.min() < 0 or key.max() >= len(choices)):
            raise ValueError("a key outside the choices")
        self._op(RAW, 0, self._add_blobs(list(choices)), self._column_i64(key))

    def string(self, field: int, items: Sequence[bytes], *, keep_empty: bool = False) -> None:
        """A length-delimited field with one byte string per row, left out where it is empty
        (proto3) unless keep_empty (an `optional string` that is set)."""
        if len(items) != self.n:
            raise ValueError(f"{len(items)} strings for {self.n} rows")
        self._op(BYTES_SET if keep_empty else BYTES, _tag(field, LENGTH), self._add_blobs(list(items)), ROW_KEY)

    def string_by(self, field: int, choices: Sequence[bytes], key: np.ndarray, *, keep_empty: bool = False) -> None:
        """A length-delimited field holding choices[key[row]], left out where that is empty
        unless keep_empty."""
        key = np.asarray(key, dtype=np.int64)
        if key.size and (key.min() < 0 or key.max() >= len(choices)):
            raise ValueError("a key outside the choices")
        self._op(BYTES_SET if keep_empty else BYTES, _tag(field, LENGTH), self._add_blobs(list(choices)),
                 self._column_i64(key))

    def span(self, blob: bytes, start: np.ndarray, end: np.ndarray) -> None:
        """Raw bytes blob[start[row]:end[row]] per row."""
        start, end = np.asarray(start, dtype=np.int64), np.asarray(end, dtype=np.int64)
        if start.size and (start.min() < 0 or end.max() > len(blob) or (end < start).any()):
            raise ValueError("a span outside its blob")
        self._op(RANGE, self._add_blobs([blob]), self._column_i64(start), self._column_i64(end))

    @contextlib.contextmanager
    def message(self, field: int) -> Iterator[None]:
        """A nested message (length-delimited; written even when empty) holding the fields added within."""
        number = self._messages
        self._messages += 1
        self._op(OPEN, _tag(field, LENGTH), number)
        self._depth += 1
        yield
        self._depth -= 1
        self._op(CLOSE, number)

    @contextlib.contextmanager
    def where(self, present: np.ndarray) -> Iterator[None]:
        """The fields added within are written only in the rows where present holds."""
        column = self._column_i64(np.asarray(present, dtype=bool))
        at = len(self._ops)
        self._op(SKIP_UNLESS, column, 0)
        depth = self._depth
        yield
        if self._depth != depth:
            raise ValueError("a message opened within where() must close within it")
        self._ops[at] = (SKIP_UNLESS, column, len(self._ops) - at - 1, 0)

    # --------------------------------------------------------------------- encoding

    def run(self) -> Rows:
        """Every row's bytes: sizes first, then the bytes into a buffer of exactly their total."""
        from harness.storage._pbprog_loop import program_sizes, program_write

        if self._depth:
            raise ValueError("a message is still open")
        n = self.n
        ops = np.asarray(self._ops, dtype=np.int64).reshape(-1, 4)
        f64 = np.stack(self._f64) if self._f64 else np.zeros((0, n))
        i64 = np.stack(self._i64) if self._i64 else np.zeros((0, n), dtype=np.int64)
        lengths = np.fromiter(map(len, self._blobs), np.int64, len(self._blobs))
        blob_offsets = np.zeros(lengths.size + 1, dtype=np.int64)
        np.cumsum(lengths, out=blob_offsets[1:])
        # Read-only in both cases: one compiled signature.
        blob_data = np.frombuffer(b"".join(self._blobs), dtype=np.uint8)
        sizes, nested = program_sizes(ops, f64, i64, blob_offsets, n, self._messages)
        offsets = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(sizes, out=offsets[1:])
        out = np.empty(int(offsets[-1]), dtype=np.uint8)
        written = program_write(ops, f64, f64.view(np.uint8).reshape(f64.shape + (8,)), i64, blob_data, blob_offsets,
                                n, nested, out, offsets)
        if written != offsets[-1]:       # the two passes disagree: a bug here, never a short file
            raise RuntimeError(f"pbprog wrote {written} bytes, sized {offsets[-1]}")
        return Rows(out, offsets)
