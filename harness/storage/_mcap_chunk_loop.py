"""The compiled loop of `mcap_container`: a chunk's message records laid out from messages already
encoded (imported on first use: it imports numba).

A module-level function, so numba caches the machine code on disk (`cache=True`). It only
copies bytes: every record is the MCAP specification's Message record, opcode 0x05, its length
(u64), then channel id (u16), sequence (u32), log time and publish time (u64 each, the same
value here) and the message's bytes, all little-endian.
"""

from __future__ import annotations

import numba
import numpy as np

MESSAGE_OPCODE = 0x05
MESSAGE_HEADER_BYTES = 31     # opcode 1, record length 8, channel 2, sequence 4, log and publish time 8 + 8


@numba.njit(cache=True, nogil=True)
def _le(out, pos, value, size):
    for b in range(size):
        out[pos + np.uint64(b)] = (value >> np.uint64(8 * b)) & np.uint64(0xFF)


@numba.njit(cache=True, nogil=True)
def lay_messages(blob, first, end, channel_id, sequence, log_time, out, start, record_offset):
    """Message i (blob[first[i]:end[i]]) as a record at out[record_offset[i]:], records one
    after another from `start`; returns the end. record_offset is filled here."""
    # Unsigned positions: with signed ones every index is checked for wrap-around, and the byte
    # copy below ran 19 times slower (0.93 against 0.05 ms for 2,000 messages of 0.9 MB).
    pos = np.uint64(start)
    header = np.uint64(MESSAGE_HEADER_BYTES)
    for i in range(channel_id.size):
        a = np.uint64(first[i])
        n = np.uint64(end[i]) - a
        record_offset[i] = pos
        out[pos] = MESSAGE_OPCODE
        _le(out, pos + np.uint64(1), header - np.uint64(9) + n, 8)
        _le(out, pos + np.uint64(9), np.uint64(channel_id[i]), 2)
        _le(out, pos + np.uint64(11), np.uint64(sequence[i]), 4)
        t = np.uint64(log_time[i])
        _le(out, pos + np.uint64(15), t, 8)
        _le(out, pos + np.uint64(23), t, 8)
        pos += header
        for j in range(n):
            out[pos + j] = blob[a + j]
        pos += n
    return pos
