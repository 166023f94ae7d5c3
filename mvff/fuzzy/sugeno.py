"""Zero-order Sugeno inference over ordered fuzzy partitions, vectorised over a batch of inputs.

`SugenoController.evaluate` runs controllers of up to 4 inputs (all of mvff's) as one compiled
loop per input (mvff/fuzzy/compiled.py). The numpy engine described here
(`evaluate_windowed`) runs the others and defines the arithmetic: the compiled loop gives its
results to the last bit.

A rule base is a full table: one crisp consequent for every combination of input terms. At most
`max_firing` adjacent terms of input i fire (2 for a Ruspini partition, more where terms overlap
further), so only the prod_i max_firing_i "corner" rules around the input can have non-zero
strength (16 of 210 for the Ruspini reconstruction). The engine evaluates only those, for a whole
array of inputs at once, and defuzzifies by the weighted average of the singletons (the standard
zero-order Sugeno / singleton Mamdani defuzzifier). `evaluate_dense` runs the whole table and is
the reference the fast path is tested against.

Large batches are processed in blocks so memory stays bounded (REFERENCE section 7: a full
10^6 x 210 strength array is 1.7 GB). Inputs are grouped by *cell*: the position of their
windows and, for inputs whose window is wide (BOX_WIDTH terms or more), the range of terms that
actually fire inside it (`Partition.firing_pair`; theta's window of 5 under `identified` mostly
holds 1 or 2 firing terms). In a group every window is a plain slice of terms and the corners'
consequents one slice of the table, and each group is evaluated in chunks whose (corners x chunk)
strengths stay about 2 MB. Rules left out of a narrowed window have strength exactly 0, which adds
nothing to either sum, and the arithmetic per input (memberships, t-norm tree, sums in corner
order) is that of the engine before the grouping: results are bit-identical to it and
independent of the batch (tests/mvff/fuzzy/test_fuzzy.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
import itertools
from enum import Enum

import numpy as np

from mvff.fuzzy.compiled import MAX_COMPILED_INPUTS, PackedController
from mvff.fuzzy.partition import Partition

BLOCK = 1 << 14
# Inputs sorted into cells at a time: large enough that the cells are long (uniform inputs fall
# in 48 cells under `ruspini`, 52 under `identified`, 63 under overlap-4) so the per-cell numpy
# calls are amortised; about 115 bytes of temporaries per input (111 MiB at 2^20 inputs, and
# 2^20 was no faster than this in benchmarks/fuzzy_engines.py's comparison).
GROUP_BLOCK = 1 << 18
# Grouping pays once the groups are long: blocks with fewer inputs than this per window position,
# and the inputs of cells shorter than this, gather each input's window and consequents instead.
GROUP_MIN = 256
# Inputs whose window holds this many terms or more are narrowed to their firing terms: fewer
# corners (60 -> about 20 under `identified`) for more, shorter cells. Measured in
# benchmarks/fuzzy_engines.py: narrowing windows of 2 or 3 terms costs more cells than it saves.
BOX_WIDTH = 4


class TNorm(str, Enum):
    MIN = "min"
    PRODUCT = "product"


def sequential_weighted_average(strength: np.ndarray, consequents: np.ndarray) -> np.ndarray:
    """Sum of strength x consequent over sum of strength per column of (corners, n) arrays,
    added row after row in the corners' order: the arithmetic every engine's result is defined
    by (and bit-compared against)."""
    weighted = strength * consequents
    num, den = weighted[0].copy(), strength[0].copy()
    for k in range(1, strength.shape[0]):
        num += weighted[k]
        den += strength[k]
    return num / den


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
        """Crisp output for arrays of inputs (broadcast together); same shape as the inputs.

        Controllers of up to MAX_COMPILED_INPUTS inputs run the compiled loop
        (`mvff.fuzzy.compiled`), the others the numpy engine; both give the same bits.
        """
        shape, flat = self._flat_inputs(xs)
        if len(self.inputs) <= MAX_COMPILED_INPUTS:
            return self._packed.evaluate(flat).reshape(shape)
        return self._evaluate_windowed(flat).reshape(shape)

    def evaluate_windowed(self, *xs: np.ndarray) -> np.ndarray:
        """The numpy engine (windows, cells, corner rules as arrays), for any number of inputs."""
        shape, flat = self._flat_inputs(xs)
        return self._evaluate_windowed(flat).reshape(shape)

    def _flat_inputs(self, xs) -> tuple[tuple[int, ...], list[np.ndarray]]:
        if len(xs) != len(self.inputs):
            raise ValueError(f"expected {len(self.inputs)} inputs, got {len(xs)}")
        arrays = np.broadcast_arrays(*[np.asarray(x, dtype=float) for x in xs])
        return arrays[0].shape, [np.ascontiguousarray(a.reshape(-1)) for a in arrays]

    @cached_property
    def _packed(self) -> PackedController:
        return PackedController.of(self)

    @cached_property
    def one_input_form(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """A one-input controller as the compiled guidance loops evaluate it inline
        (mvff.guidance._track_keeping_loop, _sbmpc_loop): (n_terms, table stride, lo, hi) of
        its input, the fast-form coefficients (a, rise, d, fall) x terms, the flat table."""
        if len(self.inputs) != 1:
            raise ValueError(f"a one-input form needs a controller of one input, got {len(self.inputs)}")
        packed = self._packed
        header = np.array([packed.n_terms[0], packed.strides[0], packed.lo[0], packed.hi[0]], dtype=float)
        return header, np.ascontiguousarray(np.stack([packed.a, packed.rise, packed.d, packed.fall])), packed.table

    def _evaluate_windowed(self, flat: list[np.ndarray]) -> np.ndarray:
        out = np.empty(flat[0].size)
        for start in range(0, out.size, GROUP_BLOCK):
            stop = min(start + GROUP_BLOCK, out.size)
            out[start:stop] = self._evaluate_block([x[start:stop] for x in flat])
        return out

    def _evaluate_block(self, xs: list[np.ndarray]) -> np.ndarray:
        corners = self._corners
        xs = [p.clip(x) for p, x in zip(self.inputs, xs)]
        n = xs[0].size
        if corners.single_cell:
            return self._chunked(xs, corners.boxes_at(0), self._box_consequents(corners.boxes_at(0)), 0, n)
        if n < GROUP_MIN * corners.table.shape[1]:
            return self._evaluate_gathered(xs)
        return self._evaluate_cells(xs)

    def _evaluate_cells(self, xs: list[np.ndarray]) -> np.ndarray:
        """Inputs grouped by cell (a stable radix sort on a small integer); the inputs of short
        cells are gathered instead."""
        corners = self._corners
        n = xs[0].size
        cell = np.zeros(n, dtype=corners.cell_dtype)
        for part, x, stride in zip(self.inputs, xs, corners.cell_strides):
            pair = part.firing_pair(x, narrow=part.max_firing >= BOX_WIDTH).astype(corners.cell_dtype)
            pair *= stride
            cell += pair
        order = np.argsort(cell, kind="stable")
        cell = cell[order]
        edges = np.flatnonzero(np.diff(cell)) + 1
        lows, highs = np.r_[0, edges], np.r_[edges, n]
        long = (highs - lows) >= GROUP_MIN
        # One gather of whole rows: one cache miss per input rather than one per input variable.
        xs_sorted = list(np.stack(xs, axis=1).take(order, axis=0).T.copy())
        out = np.empty(n)
        for lo, hi in zip(lows[long].tolist(), highs[long].tolist()):
            boxes = corners.boxes_of(int(cell[lo]))
            out[lo:hi] = self._chunked(xs_sorted, boxes, self._box_consequents(boxes), lo, hi)
        result = np.empty(n)
        result[order] = out
        if not long.all():
            rest = np.sort(order[np.repeat(~long, highs - lows)])
            result[rest] = self._evaluate_gathered([x[rest] for x in xs])
        return result

    def _chunked(self, xs: list[np.ndarray], boxes, consequents: np.ndarray, lo: int, hi: int) -> np.ndarray:
        """Inputs lo .. hi - 1, all of one cell: terms boxes[i] = (first, last) of input i."""
        block = max(1024, CORNER_BLOCK_ELEMENTS // consequents.shape[0])
        # A rule whose consequent is +0 adds +0 to the numerator: left out of its sum (about half
        # of Table 1's rules), with the sign of a zero numerator restored (_weighted_average).
        c = consequents[:, 0]
        numerator_rules = np.flatnonzero((c != 0) | np.signbit(c))
        out = np.empty(hi - lo)
        for start in range(lo, hi, block):
            stop = min(start + block, hi)
            windows = [part.rows(x[start:stop], first, last + 1)
                       for part, x, (first, last) in zip(self.inputs, xs, boxes)]
            out[start - lo:stop - lo] = self._weighted_average(self._strengths(windows), consequents,
                                                               numerator_rules)
        return out

    def _box_consequents(self, boxes) -> np.ndarray:
        """Consequents (corners, 1) of the rules of boxes, in lexicographic term order."""
        return self.consequents[tuple(slice(first, last + 1) for first, last in boxes)].reshape(-1, 1)

    def _evaluate_gathered(self, xs: list[np.ndarray]) -> np.ndarray:
        """Short blocks: each input's whole window and its corners' consequents gathered per input."""
        corners = self._corners
        n = xs[0].size
        starts = [part.window_start(x) for part, x in zip(self.inputs, xs)]
        position = np.zeros(n, dtype=corners.position_dtype)
        for start, stride in zip(starts, corners.position_strides):
            if stride:
                position += (start * stride).astype(corners.position_dtype)
        out = np.empty(n)
        for lo in range(0, n, corners.block):
            c = slice(lo, min(lo + corners.block, n))
            windows = [part.window_memberships(x[c], start[c]) for part, x, start in zip(self.inputs, xs, starts)]
            out[c] = self._weighted_average(self._strengths(windows), np.take(corners.table, position[c], axis=1))
        return out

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
    def _weighted_average(strength: np.ndarray, consequents: np.ndarray,
                          numerator_rules: np.ndarray | None = None) -> np.ndarray:
        """Sum of strength x consequent over sum of strength, per input (column).

        The sums add row after row in the corners' order, as the engine always has, so a result
        does not depend on the batch, the block or the grouping. Over axis 0 of a (corners, n)
        array numpy's reduction does exactly that when n > 1; with n == 1 it would sum the
        single column pairwise, so that case adds explicitly. numerator_rules: the rows whose
        products can be non-zero (the others have consequent +0); leaving +0 terms out changes
        a partial sum only where it is a zero of the other sign, which `+ 0.0` undoes at the end.
        """
        if strength.shape[1] > 1:
            den = np.add.reduce(strength, axis=0)
            if numerator_rules is not None and numerator_rules.size < strength.shape[0]:
                weighted = strength[numerator_rules]
                weighted *= consequents[numerator_rules]
                num = np.add.reduce(weighted, axis=0)
                num += 0.0
            else:
                num = np.add.reduce(strength * consequents, axis=0)
            return np.divide(num, den, out=num)
        return sequential_weighted_average(strength, consequents)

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
    A cell is sum_i (first_i * n_terms_i + last_i) * cell_strides[i], (first_i, last_i) the
    terms of input i's window that are evaluated (`Partition.firing_pair`).
    """

    table: np.ndarray
    starts: tuple[tuple[int, ...], ...]
    position_strides: tuple[int, ...]
    block: int
    term_counts: tuple[int, ...]
    widths: tuple[int, ...]
    cell_strides: tuple[int, ...]

    @property
    def position_dtype(self) -> type:
        # uint8 / uint16 positions sort by radix (numpy's stable sort on small integers).
        return np.uint8 if self.table.shape[1] <= 256 else np.uint16 if self.table.shape[1] <= 65536 else np.intp

    @property
    def cell_dtype(self) -> type:
        cells = int(np.prod([k * k for k in self.term_counts]))
        return np.uint16 if cells <= 65536 else np.intp

    @property
    def single_cell(self) -> bool:
        """No window moves and none is narrowed: every input falls in the one cell."""
        return self.table.shape[1] == 1 and all(w < BOX_WIDTH for w in self.widths)

    def boxes_of(self, cell: int) -> tuple[tuple[int, int], ...]:
        return tuple(divmod(cell // stride % (size * size), size)
                     for size, stride in zip(self.term_counts, self.cell_strides))

    def boxes_at(self, position: int) -> tuple[tuple[int, int], ...]:
        """The whole windows at a window position."""
        return tuple((s, s + w - 1) for s, w in zip(self.starts[position], self.widths))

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
        counts = tuple(len(p.terms) for p in controller.inputs)
        cell_strides, acc = [], 1
        for k in reversed(counts):
            cell_strides.append(acc)
            acc *= k * k
        cell_strides.reverse()
        return _Corners(np.ascontiguousarray(table), starts, tuple(strides), block, counts, tuple(windows),
                        tuple(cell_strides))
