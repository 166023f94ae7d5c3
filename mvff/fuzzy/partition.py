"""Piecewise-linear fuzzy partitions: ordered trapezoidal terms with free overlap.

Each term is a trapezoid (a, b, c, d): membership rises from 0 at a to 1 at b, stays 1 on the
core [b, c] and falls to 0 at d (a = b or c = d make a vertical side; the end terms are shoulders
because inputs are clipped to the domain [b of the first term, c of the last]).

Terms are *ordered*: each of a, b, c, d is non-decreasing from term to term and the cores' mid
points strictly increase. So the terms firing at any input are contiguous, and the engine needs
only a window of `max_firing` adjacent terms per input (2 for a Ruspini partition, more when a
term reaches across its neighbour's core, e.g. theta's LF and RF across the bow). Every point of
the domain must be covered by some term, else the weighted average is undefined there; both
properties are checked when a partition is built, so a data file that breaks them is rejected.

`Partition.from_cores` builds the Ruspini partition of the first reconstruction: neighbouring
terms are complementary ramps between their cores (memberships sum to one).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


COUNT_BLOCK = 1 << 14


def _count(points: np.ndarray, x: np.ndarray, mask: np.ndarray, strict: bool) -> np.ndarray:
    """How many of the (sorted) points are < x (strict) or <= x, per input: searchsorted's
    side="left" / "right" (a NaN input counts 0 points)."""
    count = np.zeros(x.size, dtype=np.int16)
    compare = np.greater if strict else np.greater_equal
    for p in points.tolist():
        compare(x, p, out=mask)
        count += mask
    return count


def trapezoid_memberships(x: np.ndarray, traps: np.ndarray) -> np.ndarray:
    """Memberships, shape x.shape + (k,), of inputs x under trapezoids `traps` (..., k, 4).

    traps broadcasts against x[..., None]: one set of terms for all inputs, or one per input.
    """
    x = np.asarray(x, dtype=float)[..., None]
    a, b, c, d = (traps[..., i] for i in range(4))
    with np.errstate(divide="ignore", invalid="ignore"):
        rise = np.where(b > a, (x - a) / np.where(b > a, b - a, 1.0), np.where(x >= b, 1.0, 0.0))
        fall = np.where(d > c, (d - x) / np.where(d > c, d - c, 1.0), np.where(x <= c, 1.0, 0.0))
    return np.clip(np.minimum(rise, fall), 0.0, 1.0)


@dataclass(frozen=True)
class Partition:
    name: str
    units: str
    terms: tuple[str, ...]
    trapezoids: tuple[tuple[float, float, float, float], ...]
    max_firing: int = field(init=False)
    _fast: tuple = field(init=False, repr=False, compare=False)
    _support: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if len(self.terms) != len(self.trapezoids) or len(self.terms) < 2:
            raise ValueError(f"partition {self.name}: needs >= 2 terms, each with one trapezoid")
        if len(set(self.terms)) != len(self.terms):
            raise ValueError(f"partition {self.name}: duplicate term names {self.terms}")
        t = np.asarray(self.trapezoids, dtype=float)
        if t.shape != (len(self.terms), 4) or not np.all(np.isfinite(t)):
            raise ValueError(f"partition {self.name}: each term needs 4 finite numbers a <= b <= c <= d, "
                             f"got {self.trapezoids}")
        if np.any(np.diff(t, axis=1) < 0):
            raise ValueError(f"partition {self.name}: each term must have a <= b <= c <= d, got {self.trapezoids}")
        mids = t[:, 1:3].mean(axis=1)
        if np.any(np.diff(t, axis=0) < 0) or np.any(np.diff(mids) <= 0):
            raise ValueError(f"partition {self.name}: terms must be ordered (a, b, c, d non-decreasing from "
                             f"term to term, cores' mid points increasing), got {self.trapezoids}")
        pts = self.breakpoints
        probes = np.union1d(pts, (pts[:-1] + pts[1:]) / 2.0)
        mu = self.memberships(probes)
        if np.any(mu.sum(axis=-1) <= 0.0):
            gap = probes[mu.sum(axis=-1) <= 0.0]
            raise ValueError(f"partition {self.name}: no term covers {gap.tolist()} (terms {self.trapezoids})")
        object.__setattr__(self, "max_firing", int((mu > 0).sum(axis=-1).max()))
        # The window's fast form: mu = clip(min((x - a') r, (d' - x) f), 0, 1), a vertical side
        # replaced by a ramp 1e-12 of the domain wide (so the side's own point still has mu = 1).
        eps = 1e-12 * max(1.0, float(np.ptp(t)))
        a_eff = np.where(t[:, 1] > t[:, 0], t[:, 0], t[:, 1] - eps)
        d_eff = np.where(t[:, 3] > t[:, 2], t[:, 3], t[:, 2] + eps)
        last = np.where(t[:, 3] > t[:, 2], t[:, 3], t[:, 2])
        object.__setattr__(self, "_fast", (a_eff, 1.0 / (t[:, 1] - a_eff), d_eff, 1.0 / (d_eff - t[:, 2]), last))
        # Monotone envelopes of the fast form's supports (a_eff need not be monotone within eps
        # of a vertical side): term k can be non-zero in the fast form only where
        # support_lo[k] < x < support_hi[k].
        object.__setattr__(self, "_support", (np.minimum.accumulate(a_eff[::-1])[::-1],
                                              np.maximum.accumulate(d_eff)))

    @staticmethod
    def from_cores(name: str, units: str, terms: tuple[str, ...],
                   cores: tuple[tuple[float, float], ...]) -> "Partition":
        """The Ruspini partition with these cores: ramps between neighbouring cores, shoulders at the ends."""
        flat = [x for core in cores for x in core]
        if len(cores) != len(terms) or not all(np.isfinite(flat)):
            raise ValueError(f"partition {name}: one finite core per term, got {cores}")
        if any(b <= a for a, b in zip(flat[1::2], flat[2::2])) or any(b < a for a, b in cores):
            raise ValueError(f"partition {name}: cores must be ordered and separated by ramps, got {cores}")
        traps = []
        for k, (lo, hi) in enumerate(cores):
            a = cores[k - 1][1] if k > 0 else lo
            d = cores[k + 1][0] if k + 1 < len(cores) else hi
            traps.append((float(a), float(lo), float(hi), float(d)))
        return Partition(name=name, units=units, terms=tuple(terms), trapezoids=tuple(traps))

    @property
    def array(self) -> np.ndarray:
        return np.asarray(self.trapezoids, dtype=float)

    @property
    def cores(self) -> tuple[tuple[float, float], ...]:
        return tuple((b, c) for _, b, c, _ in self.trapezoids)

    @property
    def domain(self) -> tuple[float, float]:
        return self.trapezoids[0][1], self.trapezoids[-1][2]

    @property
    def breakpoints(self) -> np.ndarray:
        """Every corner of every trapezoid inside the domain, sorted, unique: where memberships kink."""
        lo, hi = self.domain
        pts = np.unique(self.array.reshape(-1))
        return pts[(pts >= lo) & (pts <= hi)]

    @property
    def is_ruspini(self) -> bool:
        pts = self.breakpoints
        probes = np.union1d(pts, (pts[:-1] + pts[1:]) / 2.0)
        return bool(np.allclose(self.memberships(probes).sum(axis=-1), 1.0))

    def memberships(self, x: np.ndarray) -> np.ndarray:
        """Dense memberships, shape x.shape + (n_terms,)."""
        lo, hi = self.domain
        return trapezoid_memberships(np.clip(np.asarray(x, dtype=float), lo, hi), self.array)

    def clip(self, x: np.ndarray) -> np.ndarray:
        """Inputs clipped to the domain (the end terms are shoulders)."""
        return np.clip(np.asarray(x, dtype=float), *self.domain)

    def window_start(self, x: np.ndarray) -> np.ndarray:
        """First term of each (clipped) input's window of `max_firing` adjacent terms.

        Every term outside the window has membership 0 (the firing terms are contiguous and at
        most `max_firing` of them fire), so a rule outside it cannot contribute. A window that
        spans every term never moves (0).
        """
        if self.max_firing == len(self.terms):
            return np.zeros(np.shape(x), dtype=np.intp)
        # Term k is zero right of its last non-zero point (d, or c for a vertical right side);
        # those points are non-decreasing, so the first possibly firing term is a binary search.
        last = self._fast[4]
        return np.minimum(np.searchsorted(last, x, side="left"), len(self.terms) - self.max_firing)

    def firing_pair(self, x: np.ndarray, narrow: bool) -> np.ndarray:
        """first * n_terms + last per clipped input: the terms of its window to evaluate.

        Not narrow: the whole window (`window_start` .. + max_firing - 1). Narrow: the part of
        the window that may fire at x, which holds every term whose window membership is
        non-zero (it may also hold terms that are zero there, and is never empty). A rule
        outside it has strength exactly 0 in the window engine (min or product with a zero
        membership), so leaving it out of the weighted average's sums changes no bit of them.
        """
        n_terms, width = len(self.terms), self.max_firing
        lo, hi = self._support
        out = np.empty(np.shape(x), dtype=np.int16)
        below = np.empty(min(out.size, COUNT_BLOCK), dtype=bool)
        # Counting the points below x, comparison by comparison, beats a binary search over a
        # handful of points on unsorted inputs (no branch to mispredict), block by block in cache.
        for begin in range(0, out.size, COUNT_BLOCK):
            xb = x[begin:begin + COUNT_BLOCK]
            mask = below[:xb.size]
            start = _count(self._fast[4], xb, mask, strict=True) if width < n_terms else np.zeros(xb.size, np.int16)
            np.minimum(start, n_terms - width, out=start)
            if not narrow:
                np.add(start * n_terms, start + (width - 1), out=out[begin:begin + COUNT_BLOCK])
                continue
            first = _count(hi, xb, mask, strict=False)
            last = _count(lo, xb, mask, strict=True)
            last -= 1
            np.clip(first, start, start + (width - 1), out=first)
            np.clip(last, first, start + (width - 1), out=last)
            first *= n_terms
            np.add(first, last, out=out[begin:begin + COUNT_BLOCK])
        return out

    def window_memberships(self, x: np.ndarray, start: np.ndarray) -> np.ndarray:
        """Memberships (max_firing, n) of each clipped input's own window (first terms `start`)."""
        if self.max_firing == len(self.terms):
            return self.rows(x, 0, self.max_firing)
        rows = start + np.arange(self.max_firing)[:, None]
        return np.take_along_axis(self.rows(x, 0, len(self.terms)), rows, axis=0)

    def window(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(first term per input, memberships (max_firing, n) of its window) for 1-D inputs x."""
        x = self.clip(x)
        start = self.window_start(x)
        return start, self.window_memberships(x, start)

    def rows(self, x: np.ndarray, lo: int, hi: int) -> np.ndarray:
        """Memberships (hi - lo, n) of terms lo .. hi - 1 at clipped inputs x, in the window's
        fast form, one row per term (a contiguous pass over the batch)."""
        a, rise, d, fall = (v[lo:hi, None] for v in self._fast[:4])
        mu = np.minimum((x - a) * rise, (d - x) * fall)
        return np.clip(mu, 0.0, 1.0, out=mu)
