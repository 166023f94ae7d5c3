"""Zero-order Sugeno inference over Ruspini partitions, vectorised over a batch of inputs.

A rule base is a full table: one crisp consequent for every combination of input terms. With
Ruspini partitions at most two adjacent terms of each input fire, so for n inputs only the 2**n
"corner" rules around the input can have non-zero strength. The engine evaluates exactly those,
for a whole array of inputs at once, and defuzzifies by the weighted average of the singletons
(the standard zero-order Sugeno / singleton Mamdani defuzzifier). `evaluate_dense` runs the whole
table and is the reference the fast path is tested against.

Large batches are processed in blocks so memory stays bounded (REFERENCE section 7: a full
10^6 x 210 strength array is 1.7 GB).
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from mvff.fuzzy.partition import Partition

BLOCK = 1 << 16


class TNorm(str, Enum):
    MIN = "min"
    PRODUCT = "product"


@dataclass(frozen=True)
class SugenoController:
    inputs: tuple[Partition, ...]
    consequents: np.ndarray  # shape (n_terms_1, ..., n_terms_n)
    t_norm: TNorm = TNorm.MIN
    _corners: tuple[tuple[int, ...], ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        shape = tuple(len(p.terms) for p in self.inputs)
        if self.consequents.shape != shape:
            raise ValueError(f"consequent table has shape {self.consequents.shape}, inputs need {shape}")
        if not np.all(np.isfinite(self.consequents)):
            raise ValueError("consequent table has non-finite entries")
        object.__setattr__(self, "_corners", tuple(itertools.product((0, 1), repeat=len(self.inputs))))

    def evaluate(self, *xs: np.ndarray) -> np.ndarray:
        """Crisp output for arrays of inputs (broadcast together); same shape as the inputs."""
        if len(xs) != len(self.inputs):
            raise ValueError(f"expected {len(self.inputs)} inputs, got {len(xs)}")
        arrays = np.broadcast_arrays(*[np.asarray(x, dtype=float) for x in xs])
        shape = arrays[0].shape
        flat = [a.reshape(-1) for a in arrays]
        out = np.empty(flat[0].size)
        for start in range(0, out.size, BLOCK):
            stop = min(start + BLOCK, out.size)
            out[start:stop] = self._evaluate_block([a[start:stop] for a in flat])
        return out.reshape(shape)

    def _evaluate_block(self, xs: list[np.ndarray]) -> np.ndarray:
        located = [p.locate(x) for p, x in zip(self.inputs, xs)]
        sizes = self.consequents.shape
        strides = np.array(self.consequents.strides) // self.consequents.itemsize
        table = self.consequents.reshape(-1)
        num = np.zeros(xs[0].size)
        den = np.zeros(xs[0].size)
        for corner in self._corners:
            flat_index = np.zeros(xs[0].size, dtype=np.intp)
            strength = None
            for (lo, w), up, size, stride in zip(located, corner, sizes, strides):
                mu = w if up else 1.0 - w
                index = np.minimum(lo + up, size - 1)
                flat_index += index * stride
                if strength is None:
                    strength = mu
                elif self.t_norm is TNorm.MIN:
                    strength = np.minimum(strength, mu)
                else:
                    strength = strength * mu
            num += strength * table[flat_index]
            den += strength
        return num / den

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
