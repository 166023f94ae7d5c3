"""The Sugeno engine as one compiled loop per input (numba), bit-identical to the numpy engine.

The numpy engine (`SugenoController.evaluate_windowed`) is bounded by memory traffic and call
overhead: every corner rule is a pass over a (corners, chunk) array, and with terms that overlap
widely (4 firing per input) it falls below 2 M evaluations per second. Here each input is
evaluated in registers: memberships of every term in the fast form of `Partition.rows`, then the
corner rules of its firing terms in lexicographic order, so nothing is allocated per input and
nothing depends on the batch.

Bit-identity with the numpy engine (checked in tests/mvff/fuzzy/test_fuzzy.py on every packaged rule
base, both t-norms and a wide-overlap base) follows from doing the same floating-point
operations in the same order:
- memberships clip(min((x - a') r, (d - x) f), 0, 1), as in `Partition.rows`;
- strengths combined by the numpy engine's pairwise tree, t(t(m0, m1), t(m2, m3)); controllers
  with fewer than 4 inputs are padded with inputs of one term whose membership is exactly 1,
  which leaves min and product unchanged (t(m, 1) = m exactly);
- both sums added term after term in the corners' lexicographic order. Rules of zero strength
  are left out (adding +0 changes no non-zero partial sum; a numerator that is zero is made +0
  at the end, as the numpy engine's long-batch path does, so the sign of a zero result is the
  one place the two may differ), so only the firing terms of each input are visited.
No fast-math: numba compiles IEEE operations without contraction into fused multiply-adds.

numba is imported on first use, so commands that never infer do not pay its import, and the
kernel is cached on disk (`cache=True`) so a new process loads it instead of compiling it.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

# The tree of the compiled loop: t(t(m0, m1), t(m2, m3)). Controllers with more inputs use the
# numpy engine.
MAX_COMPILED_INPUTS = 4
# The padding input's fast form at x = 0: (0 - (-1)) * 2 = 2 and (1 - 0) * 2 = 2, clipped to 1.
_PAD = (-1.0, 2.0, 1.0, 2.0)


@dataclass(frozen=True)
class PackedController:
    """A controller's partitions and table as flat arrays, padded to MAX_COMPILED_INPUTS inputs."""

    n_inputs: int              # the controller's own inputs (the rest are padding)
    lo: np.ndarray             # (4,) domain per input: inputs are clipped to it
    hi: np.ndarray
    a: np.ndarray              # (terms,) fast-form coefficients of every term, input after input
    rise: np.ndarray
    d: np.ndarray
    fall: np.ndarray
    n_terms: np.ndarray        # (4,) int64
    offsets: np.ndarray        # (4,) int64: first term of each input in a, rise, d, fall
    strides: np.ndarray        # (4,) int64: table strides in elements
    table: np.ndarray          # consequents, flat, C order
    product: bool

    @staticmethod
    def of(controller) -> "PackedController":
        parts = controller.inputs
        if len(parts) > MAX_COMPILED_INPUTS:
            raise ValueError(f"the compiled engine takes at most {MAX_COMPILED_INPUTS} inputs, got {len(parts)}")
        pad = MAX_COMPILED_INPUTS - len(parts)
        fast = [np.concatenate([p._fast[i] for p in parts] + [np.full(pad, _PAD[i])]) for i in range(4)]
        n_terms = np.array([len(p.terms) for p in parts] + [1] * pad, dtype=np.int64)
        table = np.ascontiguousarray(controller.consequents, dtype=float)
        strides = np.array([s // table.itemsize for s in table.strides] + [0] * pad, dtype=np.int64)
        return PackedController(
            n_inputs=len(parts),
            lo=np.array([p.domain[0] for p in parts] + [0.0] * pad),
            hi=np.array([p.domain[1] for p in parts] + [0.0] * pad),
            a=fast[0], rise=fast[1], d=fast[2], fall=fast[3],
            n_terms=n_terms, offsets=np.r_[0, np.cumsum(n_terms)[:-1]].astype(np.int64),
            strides=strides, table=table.reshape(-1), product=controller.t_norm.value == "product")

    def evaluate(self, xs: list[np.ndarray]) -> np.ndarray:
        """Crisp outputs for contiguous 1-D float arrays xs of one length (one per controller input)."""
        n = xs[0].size
        padding = [np.zeros(n)] * (MAX_COMPILED_INPUTS - len(xs))
        out = np.empty(n)
        _kernel()(*xs, *padding, self.lo, self.hi, self.a, self.rise, self.d, self.fall, self.n_terms,
                  self.offsets, self.strides, self.table, self.product, out)
        return out


@lru_cache(maxsize=1)
def _kernel():
    """The compiled loop, built (or loaded from numba's cache) on first use."""
    from mvff.fuzzy._loop import sugeno_loop
    return sugeno_loop
