"""The compiled loop of `pbprog`: a protobuf encoding program run once per row (imported on
first use: it imports numba).

Module-level functions, so numba caches the machine code on disk (`cache=True`). The loop does
no arithmetic on the values: every double arrives with its 8 little-endian bytes computed by
numpy (so the bytes are numpy's, not a second libm's), and the loop only copies bytes and
writes tags and varints. Each row takes two passes over the ops: the first computes the length
of every nested message, the second writes each length before its body (no byte is moved).
"""

from __future__ import annotations

import numba
import numpy as np

# Opcodes (see pbprog.Program, which writes them): a row of `ops` is (opcode, a, b, c).
OPEN, CLOSE, DOUBLE, UINT, BLOB, RANGE, SKIP_UNLESS = range(7)
ROW_KEY, NO_KEY = -2, -1       # BLOB's key column: the row itself, or one blob for every row
_MAX_DEPTH = 32          # pbprog.Program refuses deeper nesting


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
def _blob_of(b, c, r, i64):
    if c == ROW_KEY:
        return b + r
    if c == NO_KEY:
        return b
    return b + i64[c, r]


@numba.njit(cache=True, nogil=True)
def _lengths(ops, f64, i64, blob_offsets, r, lengths, stack):
    """Row r's nested message lengths, in the order the messages open (a first pass over the
    ops that writes nothing, so the second writes each length before its body)."""
    n_ops = ops.shape[0]
    pos, depth, seq, k = 0, 0, 0, 0
    while k < n_ops:
        op, a, b, c = ops[k, 0], ops[k, 1], ops[k, 2], ops[k, 3]
        k += 1
        if op == OPEN:
            pos += 1
            stack[depth] = seq
            stack[depth + 1] = pos
            depth += 2
            seq += 1
        elif op == CLOSE:
            depth -= 2
            length = pos - stack[depth + 1]
            lengths[stack[depth]] = length
            pos += _varint_size(length)
        elif op == DOUBLE:
            if f64[b, r] != 0.0:
                pos += 9
        elif op == UINT:
            v = i64[b, r]
            if v != 0:
                pos += 1 + _varint_size(v)
        elif op == BLOB:
            blob = _blob_of(b, c, r, i64)
            size = blob_offsets[blob + 1] - blob_offsets[blob]
            if a >= 0:
                if size == 0:
                    continue
                pos += 1 + _varint_size(size)
            pos += size
        elif op == RANGE:
            pos += i64[c, r] - i64[b, r]
        elif op == SKIP_UNLESS:
            if i64[a, r] == 0:
                k += b
    return pos


@numba.njit(cache=True, nogil=True)
def run_program(ops, f64, f64_bytes, i64, blob_data, blob_offsets, n_rows, out, row_offsets):
    """Run `ops` for each row, writing row r's bytes at out[row_offsets[r]:row_offsets[r + 1]];
    returns the bytes written. f64 (columns, rows) with f64_bytes its (columns, rows, 8) bytes;
    i64 (columns, rows); blobs: blob b is blob_data[blob_offsets[b]:blob_offsets[b + 1]]."""
    n_ops = ops.shape[0]
    stack = np.empty(2 * _MAX_DEPTH, dtype=np.int64)
    lengths = np.empty(max(1, n_ops), dtype=np.int64)
    pos = 0
    for r in range(n_rows):
        row_offsets[r] = pos
        _lengths(ops, f64, i64, blob_offsets, r, lengths, stack)
        seq, k = 0, 0
        while k < n_ops:
            op, a, b, c = ops[k, 0], ops[k, 1], ops[k, 2], ops[k, 3]
            k += 1
            if op == OPEN:                       # a: tag byte
                out[pos] = a
                pos = _varint(out, pos + 1, lengths[seq])
                seq += 1
            elif op == DOUBLE:                   # a: tag byte, b: column; left out when 0 (proto3)
                if f64[b, r] != 0.0:
                    out[pos] = a
                    out[pos + 1:pos + 9] = f64_bytes[b, r]
                    pos += 9
            elif op == UINT:                     # a: tag byte, b: column; left out when 0
                v = i64[b, r]
                if v != 0:
                    out[pos] = a
                    pos = _varint(out, pos + 1, v)
            elif op == BLOB:                     # a: tag byte or -1 (raw), b: first blob, c: key
                blob = _blob_of(b, c, r, i64)
                lo, hi = blob_offsets[blob], blob_offsets[blob + 1]
                if a >= 0:
                    if hi == lo:                 # an empty string or bytes field is left out
                        continue
                    out[pos] = a
                    pos = _varint(out, pos + 1, hi - lo)
                out[pos:pos + hi - lo] = blob_data[lo:hi]
                pos += hi - lo
            elif op == RANGE:                    # blob a's bytes [i64[b, r], i64[c, r])
                lo, hi = blob_offsets[a] + i64[b, r], blob_offsets[a] + i64[c, r]
                out[pos:pos + hi - lo] = blob_data[lo:hi]
                pos += hi - lo
            elif op == SKIP_UNLESS:              # skip the next b ops unless i64[a, r]
                if i64[a, r] == 0:
                    k += b
    row_offsets[n_rows] = pos
    return pos
