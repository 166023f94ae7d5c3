"""The compiled value check of a plain command (imported on first use: it imports numba).

Module-level, so numba caches the machine code on disk (`cache=True`). See
mvff/navigators/commands.py (`_plainly_sailable`) for where it is used and why it decides
exactly what the general check decides for the commands it accepts.
"""

from __future__ import annotations

import math

import numba


@numba.njit(cache=True, nogil=True)
def values_sailable(heading, speed, has_speed, mode, has_mode, mode_ok, max_speed):
    """Every heading finite; every speed NaN or in [0, max_speed] (NaN compares false); every
    mode an index of `mode_ok` that is True. `speed` / `mode` are read only when given."""
    for i in range(heading.size):
        if not math.isfinite(heading[i]):
            return False
    if has_speed:
        for i in range(speed.size):
            s = speed[i]
            if s < 0.0 or s > max_speed:
                return False
    if has_mode:
        n = mode_ok.size
        for i in range(mode.size):
            m = mode[i]
            if m < 0 or m >= n or not mode_ok[m]:
                return False
    return True
