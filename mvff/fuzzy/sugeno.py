"""Zero-order Sugeno inference over ordered fuzzy partitions, vectorised over a batch of inputs.

A rule base is a full table: one crisp consequent for every combination of input terms. At most
`max_firing` adjacent terms of input i fire (2 for a Ruspini partition, more where terms overlap
further), so only the prod_i max_firing_i "corner" rules around the input can have non-zero
strength (16 of 210 for the Ruspini reconstruction). The engine evaluates exactly those,
for a whole array of inputs at once, and defuzzifies by the weighted average of the singletons
(the standard zero-order Sugeno / singleton Mamdani defuzzifier). `evaluate_dense` runs the whole
table and is the reference the fast path is tested against.

Large batches are processed in blocks so memory stays bounded (REFERENCE section 7: a full
10^6 x 210 strength array is 1.7 GB): inputs are grouped by the position of their windows, and
each group is evaluated in chunks whose (corners x chunk) strengths stay about 2 MB. The
arithmetic per input (memberships, t-norm tree, sums in corner order) is that of the engine
before the grouping, so results are bit-identical to it and independent of the batch.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
import itertools
from enum import Enum

import numpy as np

from mvff.fuzzy.partition import Partition

BLOCK = 1 << 14
# Inputs grouped by window position at a time: large enough that each group is long (a Ruspini
# base has up to 48 positions) and the per-group numpy calls are amortised.
GROUP_BLOCK = 1 << 16
# Grouping pays once the groups are long: blocks with fewer inputs than this per window position
# gather each input's window and consequents instead.
GROUP_MIN = 256


class TNorm(str, Enum):
    MIN = "min"
    PRODUCT = "product"


@dataclass(frozen=True)
class SugenoController:
    inputs: tuple[Partition, ...]
    consequents: np.ndarray  # shape (n_terms_1, ..., n_terms_n)
    t_norm: TNorm = TNorm.MIN

    def __post_init__(self) -> None:
        shape = tuple(len(p.terms) for p in self.inputs)
        if self.consequents.shape != shape:
            raise ValueError(f"consequent table has shape {self.consequents.shape}, inputs need {shape}")
        if not np.all(np.isfinite(self.consequents)):
            raise ValueError("consequent table has non-finite entries")

    def evaluate(self, *xs: np.ndarray) -> np.ndarray:
        """Crisp output for arrays of inputs (broadcast together); same shape as the inputs."""
        if len(xs) != len(self.inputs):
            raise ValueError(f"expected {len(self.inputs)} inputs, got {len(xs)}")
        arrays = np.broadcast_arrays(*[np.asarray(x, dtype=float) for x in xs])
        shape = arrays[0].shape
        flat = [a.reshape(-1) for a in arrays]
        out = np.empty(flat[0].size)
        for start in range(0, out.size, GROUP_BLOCK):
            stop = min(start + GROUP_BLOCK, out.size)
            out[start:stop] = self._evaluate_block([x[start:stop] for x in flat])
        return out.reshape(shape)

    def _evaluate_block(self, xs: list[np.ndarray]) -> np.ndarray:
        corners = self._corners
        xs = [p.clip(x) for p, x in zip(self.inputs, xs)]
        n = xs[0].size
        chunks = [slice(lo, min(lo + corners.block, n)) for lo in range(0, n, corners.block)]
        if corners.table.shape[1] == 1:
            return np.concatenate([self._evaluate_group([x[c] for x in xs], 0) for c in chunks] or [np.empty(0)])
        starts = [part.window_start(x) for part, x in zip(self.inputs, xs)]
        position = np.zeros(n, dtype=corners.position_dtype)
        for start, stride in zip(starts, corners.position_strides):
            if stride:
                position += (start * stride).astype(corners.position_dtype)
        if n < GROUP_MIN * corners.table.shape[1]:
            return np.concatenate([self._evaluate_gathered([x[c] for x in xs], [s[c] for s in starts], position[c])
                                   for c in chunks] or [np.empty(0)])
        # Grouped by window position (a stable radix sort on a small integer): in a group every
        # window is a plain slice of terms and the corners' consequents one column of a table,
        # so the hot loop has no per-input gathers. Worth it when the groups are long.
        order = np.argsort(position, kind="stable")
        position = position[order]
        xs = [x[order] for x in xs]
        bounds = [0, *(np.flatnonzero(np.diff(position)) + 1).tolist(), position.size]
        out = np.empty(position.size)
        for lo, hi in zip(bounds[:-1], bounds[1:]):
            p = int(position[lo])
            for start in range(lo, hi, corners.block):
                stop = min(start + corners.block, hi)
                out[start:stop] = self._evaluate_group([x[start:stop] for x in xs], p)
        result = np.empty_like(out)
        result[order] = out
        return result

    def _evaluate_gathered(self, xs: list[np.ndarray], starts: list[np.ndarray], position: np.ndarray) -> np.ndarray:
        """Short blocks: each input's window and its corners' consequents gathered per input."""
        corners = self._corners
        windows = [part.window_memberships(x, start) for part, x, start in zip(self.inputs, xs, starts)]
        return self._weighted_average(self._strengths(windows), np.take(corners.table, position, axis=1))

    def _evaluate_group(self, xs: list[np.ndarray], position: int) -> np.ndarray:
        """Inputs that share one window position."""
        corners = self._corners
        windows = [part.window_at(x, start) for part, x, start in zip(self.inputs, xs, corners.starts[position])]
        return self._weighted_average(self._strengths(windows), corners.table[:, position, None])

    def _strengths(self, windows: list[np.ndarray]) -> np.ndarray:
        """Strengths of the corner rules, (corners, n) in lexicographic term order, from each
        input's (window, n) memberships combined pairwise (a tree)."""
        both = np.minimum if self.t_norm is TNorm.MIN else np.multiply
        while len(windows) > 1:
            merged = [both(a[:, None, :], b[None, :, :]).reshape(-1, a.shape[-1])
                      for a, b in zip(windows[0::2], windows[1::2])]
            windows = merged + ([windows[-1]] if len(windows) % 2 else [])
        return windows[0]

    @staticmethod
    def _weighted_average(strength: np.ndarray, consequents: np.ndarray) -> np.ndarray:
        # Sums over the corners add row after row in the corners' order, as the engine always
        # has (`sum` over the corner axis may sum pairwise, depending on the batch's shape): the
        # result does not depend on the batch, the block or the grouping.
        weighted = strength * consequents
        num, den = weighted[0].copy(), strength[0].copy()
        for k in range(1, strength.shape[0]):
            num += weighted[k]
            den += strength[k]
        return num / den

    @cached_property
    def _corners(self) -> "_Corners":
        return _Corners.of(self)

    def evaluate_dense(self, *xs: np.ndarray) -> np.ndarray:
        """Reference: fire every rule of the table (memory O(batch x rules))."""
        arrays = np.broadcast_arrays(*[np.asarray(x, dtype=float) for x in xs])
        mus = [p.memberships(a.reshape(-1)) for p, a in zip(self.inputs, arrays)]
        n = len(mus)
        strength = None
        for axis, mu in enumerate(mus):
            shaped = mu.reshape((mu.shape[0],) + tuple(mu.shape[1] if i == axis else 1 for i in range(n)))
            if strength is None:
                strength = shaped
            elif self.t_norm is TNorm.MIN:
                strength = np.minimum(strength, shaped)
            else:
                strength = strength * shaped
        strength = strength.reshape(strength.shape[0], -1)
        out = (strength @ self.consequents.reshape(-1)) / strength.sum(axis=1)
        return out.reshape(arrays[0].shape)


# Elements of one (corner rules x block) array: ~2 MB of float64, so a block's temporaries stay in cache.
CORNER_BLOCK_ELEMENTS = 1 << 18


@dataclass(frozen=True)
class _Corners:
    """What the fast path precomputes once per controller.

    table[k, p]: consequent of corner rule k (lexicographic over each input's window offsets)
    when the windows stand at position p = sum_i start_i * position_strides[i], starts[p] those
    window starts; inputs whose window spans all their terms never move (stride 0).
    """

    table: np.ndarray
    starts: tuple[tuple[int, ...], ...]
    position_strides: tuple[int, ...]
    block: int

    @property
    def position_dtype(self) -> type:
        # uint8 / uint16 positions sort by radix (numpy's stable sort on small integers).
        return np.uint8 if self.table.shape[1] <= 256 else np.uint16 if self.table.shape[1] <= 65536 else np.intp

    @staticmethod
    def of(controller: "SugenoController") -> "_Corners":
        windows = [p.max_firing for p in controller.inputs]
        positions = [len(p.terms) - k + 1 for p, k in zip(controller.inputs, windows)]
        strides, acc = [], 1
        for n in reversed(positions):
            strides.append(acc if n > 1 else 0)
            acc *= n
        strides.reverse()
        starts = tuple(itertools.product(*(range(n) for n in positions)))
        table = np.empty((int(np.prod(windows)), len(starts)))
        for p, first in enumerate(starts):
            for k, offsets in enumerate(itertools.product(*(range(w) for w in windows))):
                table[k, p] = controller.consequents[tuple(s + o for s, o in zip(first, offsets))]
        block = max(1024, min(BLOCK, CORNER_BLOCK_ELEMENTS // table.shape[0]))
        return _Corners(np.ascontiguousarray(table), starts, tuple(strides), block)
