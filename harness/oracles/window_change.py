"""The window-change check: the largest change over an obligation window against a tolerance.

One algorithm behind three oracles of Rule 17: the stand-on course and speed kept while the
obligation holds (17(a)(i)), and no turn to port once it ends (17(c), the change being the port
alteration).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from harness.trajectory_geometry import first_true, masked_max

__all__ = ["WindowChange", "largest_change"]


@dataclass(frozen=True)
class WindowChange:
    largest: np.ndarray     # (N, M) the largest change over the window (NaN where the window is empty)
    passed: np.ndarray      # (N, M) largest <= tolerance
    t_index: np.ndarray     # (N, M) where the largest change occurred when passed, else the first step beyond


def largest_change(change: np.ndarray, window: np.ndarray, tolerance: float) -> WindowChange:
    """The check of `change` (N, M, T) over `window` (N, M, T bool) against `tolerance`."""
    largest, i_largest = masked_max(change, window)
    _, i_beyond = first_true(window & (change > tolerance))
    passed = largest <= tolerance
    return WindowChange(largest, passed, np.where(passed, i_largest, i_beyond))
