"""Piecewise-linear fuzzy partitions of unity (Ruspini partitions).

Every input variable of mvff's fuzzy controllers is a Ruspini partition: terms in order, each with
a flat core [lo, hi]; between the core of term k and that of term k+1 the two memberships are
complementary ramps, and outside the first and last cores the end terms are shoulders. So at any
input at most two adjacent terms are non-zero and their memberships sum to one. That property is
what the vectorised engine exploits (2**n active rules instead of the full table), and it is
checked when a partition is built, so a data file that breaks it is rejected with its name.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Partition:
    name: str
    units: str
    terms: tuple[str, ...]
    cores: tuple[tuple[float, float], ...]

    def __post_init__(self) -> None:
        if len(self.terms) != len(self.cores) or len(self.terms) < 2:
            raise ValueError(f"partition {self.name}: needs >= 2 terms, each with one core")
        if len(set(self.terms)) != len(self.terms):
            raise ValueError(f"partition {self.name}: duplicate term names {self.terms}")
        flat = [x for core in self.cores for x in core]
        if not all(np.isfinite(flat)):
            raise ValueError(f"partition {self.name}: core bounds must be finite, got {self.cores}")
        if any(b <= a for a, b in zip(flat[1::2], flat[2::2])) or any(b < a for a, b in self.cores):
            raise ValueError(
                f"partition {self.name}: cores must be ordered and separated by ramps, got {self.cores}"
            )

    @property
    def breakpoints(self) -> np.ndarray:
        return np.array([x for core in self.cores for x in core], dtype=float)

    def locate(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(lower term index, membership of the next term) for each input.

        The lower term has membership 1 - w and term index + 1 has w; w = 0 inside a core.
        """
        b = self.breakpoints
        x = np.clip(np.asarray(x, dtype=float), b[0], b[-1])
        seg = np.clip(np.searchsorted(b, x, side="right") - 1, 0, b.size - 2)
        on_ramp = (seg % 2) == 1
        lo = seg // 2
        left = b[seg]
        right = b[seg + 1]
        w = np.where(on_ramp, (x - left) / np.where(on_ramp, right - left, 1.0), 0.0)
        return lo.astype(np.intp), w

    def memberships(self, x: np.ndarray) -> np.ndarray:
        """Dense memberships, shape x.shape + (n_terms,): the reference the fast path is tested on."""
        lo, w = self.locate(x)
        k = len(self.terms)
        out = np.zeros(np.shape(lo) + (k,))
        np.put_along_axis(out, lo[..., None], (1.0 - w)[..., None], axis=-1)
        # w is 0 whenever lo is the last term, so clipping the upper index adds nothing there.
        hi = np.minimum(lo + 1, k - 1)[..., None]
        np.put_along_axis(out, hi, np.take_along_axis(out, hi, axis=-1) + w[..., None], axis=-1)
        return out
