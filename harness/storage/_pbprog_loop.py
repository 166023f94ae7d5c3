"""The compiled loop of `pbprog`: a protobuf encoding program run over many rows (imported on
first use: it imports numba).

Module-level functions, so numba caches the machine code on disk (`cache=True`). The loop does
no arithmetic on the values: every double arrives with its 8 little-endian bytes computed by
numpy (so the bytes are numpy's, not a second libm's), and the loop only copies bytes and
writes tags and varints.

Op by op, each over all rows: the operation is chosen once per op, not once per op and row (a
row-by-row interpreter mispredicted that choice at every field: 12.7 ns a field and row on a
recording's ships scene, against about 2 here). Two passes: the first computes every row's
size and the length of every nested message, the second writes each length before its body,
so no byte is moved.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from harness.storage.pbprog import (   # the opcodes, defined where Program writes them
    BYTES, BYTES_SET, CLOSE, DOUBLE, FINITE, NO_KEY, OPEN, RANGE, RAW, ROW_KEY, SKIP_UNLESS, UINT,
)


@numba.njit(cache=True, nogil=True)
def _varint(out, pos, v):
    while v >= 0x80:
        out[pos] = (v & 0x7F) | 0x80
        v >>= 7
        pos += 1
    out[pos] = v
    return pos + 1


@numba.njit(cache=True, nogil=True)
def _varint_size(v):
    size = 1
    while v >= 0x80:
        v >>= 7
        size += 1
    return size


@numba.njit(cache=True, nogil=True)
def _copy(out, pos, data, lo, hi):
    """data[lo:hi] to out at pos; a byte loop for the short parts (a slice costs more than their
    copy), a slice (memcpy) for the long ones (the tracks)."""
    n = hi - lo
    if n < 64:
        for i in range(n):
            out[pos + i] = data[lo + i]
    else:
        out[pos:pos + n] = data[lo:hi]
    return pos + n


@numba.njit(cache=True, nogil=True)
def _blob(b, c, r, i64):
    if c == ROW_KEY:
        return b + r
    if c == NO_KEY:
        return b
    return b + i64[c, r]


@numba.njit(cache=True, nogil=True)
def program_sizes(ops, f64, i64, blob_offsets, n_rows, n_messages):
    """The first pass: every row's size and every nested message's length, (messages, rows)."""
    sizes = np.zeros(n_rows, dtype=np.int64)
    starts = np.zeros((n_messages, n_rows), dtype=np.int64)
    lengths = np.zeros((n_messages, n_rows), dtype=np.int64)
    skip_until = np.zeros(n_rows, dtype=np.int64)     # a row skips the ops before this index
    for k in range(ops.shape[0]):
        op, a, b, c = ops[k, 0], ops[k, 1], ops[k, 2], ops[k, 3]
        if op == OPEN:
            tag = _varint_size(a)
            for r in range(n_rows):
                if skip_until[r] <= k:
                    sizes[r] += tag
                    starts[b, r] = sizes[r]
        elif op == CLOSE:
            for r in range(n_rows):
                if skip_until[r] <= k:
                    length = sizes[r] - starts[a, r]
                    lengths[a, r] = length
                    sizes[r] += _varint_size(length)
        elif op == DOUBLE or op == FINITE:
            size = _varint_size(a) + 8
            for r in range(n_rows):
                v = f64[b, r]
                if skip_until[r] <= k and ((op == DOUBLE and v != 0.0) or (op == FINITE and math.isfinite(v))):
                    sizes[r] += size
        elif op == UINT:
            tag = _varint_size(a)
            for r in range(n_rows):
                v = i64[b, r]
                if skip_until[r] <= k and v != 0:
                    sizes[r] += tag + _varint_size(v)
        elif op == RAW or op == BYTES or op == BYTES_SET:
            tag = _varint_size(a)
            for r in range(n_rows):
                if skip_until[r] <= k:
                    blob = _blob(b, c, r, i64)
                    size = blob_offsets[blob + 1] - blob_offsets[blob]
                    if op == RAW:
                        sizes[r] += size
                    elif size > 0 or op == BYTES_SET:   # an empty proto3 string is left out
                        sizes[r] += tag + _varint_size(size) + size
        elif op == RANGE:
            for r in range(n_rows):
                if skip_until[r] <= k:
                    sizes[r] += i64[c, r] - i64[b, r]
        elif op == SKIP_UNLESS:                # skip the next b ops where i64[a] is 0
            for r in range(n_rows):
                if skip_until[r] <= k and i64[a, r] == 0:
                    skip_until[r] = k + 1 + b
    return sizes, lengths


@numba.njit(cache=True, nogil=True)
def program_write(ops, f64, f64_bytes, i64, blob_data, blob_offsets, n_rows, lengths, out, row_offsets):
    """The second pass: row r's bytes at out[row_offsets[r]:row_offsets[r + 1]] (the offsets
    and nested lengths of `program_sizes`; `out` exactly their total). f64 (columns, rows) with
    f64_bytes its (columns, rows, 8) bytes; i64 (columns, rows); blobs: blob b is
    blob_data[blob_offsets[b]:blob_offsets[b + 1]]."""
    pos = row_offsets[:n_rows].copy()
    skip_until = np.zeros(n_rows, dtype=np.int64)
    for k in range(ops.shape[0]):
        op, a, b, c = ops[k, 0], ops[k, 1], ops[k, 2], ops[k, 3]
        if op == OPEN:                           # a: tag, b: message number
            for r in range(n_rows):
                if skip_until[r] <= k:
                    p = _varint(out, pos[r], a)
                    pos[r] = _varint(out, p, lengths[b, r])
        elif op == DOUBLE or op == FINITE:       # a: tag, b: column
            # DOUBLE is left out when 0 (proto3), FINITE when not finite (an optional's null)
            for r in range(n_rows):
                v = f64[b, r]
                if skip_until[r] <= k and ((op == DOUBLE and v != 0.0) or (op == FINITE and math.isfinite(v))):
                    p = _varint(out, pos[r], a)
                    for i in range(8):
                        out[p + i] = f64_bytes[b, r, i]
                    pos[r] = p + 8
        elif op == UINT:                         # a: tag, b: column; left out when 0
            for r in range(n_rows):
                v = i64[b, r]
                if skip_until[r] <= k and v != 0:
                    p = _varint(out, pos[r], a)
                    pos[r] = _varint(out, p, v)
        elif op == RAW or op == BYTES or op == BYTES_SET:   # a: tag, b: first blob, c: key
            for r in range(n_rows):
                if skip_until[r] <= k:
                    blob = _blob(b, c, r, i64)
                    lo, hi = blob_offsets[blob], blob_offsets[blob + 1]
                    p = pos[r]
                    if op != RAW:
                        if hi == lo and op == BYTES:     # an empty proto3 string is left out
                            continue
                        p = _varint(out, p, a)
                        p = _varint(out, p, hi - lo)
                    pos[r] = _copy(out, p, blob_data, lo, hi)
        elif op == RANGE:                        # blob a's bytes [i64[b], i64[c])
            base = blob_offsets[a]
            for r in range(n_rows):
                if skip_until[r] <= k:
                    pos[r] = _copy(out, pos[r], blob_data, base + i64[b, r], base + i64[c, r])
        elif op == SKIP_UNLESS:
            for r in range(n_rows):
                if skip_until[r] <= k and i64[a, r] == 0:
                    skip_until[r] = k + 1 + b
    return row_offsets[n_rows]
