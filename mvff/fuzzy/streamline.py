"""Streamlined rule bases: neighbouring terms of an input merged into one, and their rules with them.

The paper's conclusion foresees a smaller rule set. Merging a contiguous group of terms of one
input gives one term whose trapezoid spans the group (the first term's rise, the last term's
fall), and merges the rules that differ only in that input into one rule whose consequent is
the mean of theirs (the least-squares single value for those cells when the merged terms are
equally likely). Merges are fixed in advance (`VARIANTS`), from the structure of Table 1
(the side-and-back terms of phi and theta, and the slow and medium v_rel), not fitted.

This compact form has other term sets than the paper's, so it does not stack with the paper's
bases (mvff.fuzzy.stack needs shared term sets); it is built in memory, to measure what an
N-rule engine costs. The packaged `streamlined-N` bases keep the paper's term sets instead, the
cells of a merged group sharing one output (mvff.fuzzy.consequents.merge_cells).
"""

from __future__ import annotations

import dataclasses
import hashlib

import numpy as np

from mvff.fuzzy.partition import Partition
from mvff.fuzzy.rulebase import CA_INPUTS, RuleBase
from mvff.fuzzy.sugeno import SugenoController

__all__ = ["VARIANTS", "merge_partition", "streamline"]

# name -> {input: groups of its terms, in order}; inputs not named keep their terms.
_PHI3 = (("LB", "LS"), ("F",), ("RS", "RB"))
_V2 = (("S", "M"), ("B",))
VARIANTS: dict[str, dict[str, tuple[tuple[str, ...], ...]]] = {
    "streamlined-126": {"phi": _PHI3},
    "streamlined-84": {"phi": _PHI3, "v_rel": _V2},
    "streamlined-60": {"phi": _PHI3, "v_rel": _V2,
                       "theta": (("LB", "LS"), ("LF",), ("F",), ("RF",), ("RS", "RB"))},
    "streamlined-36": {"phi": _PHI3, "v_rel": _V2, "theta": (("LB", "LS", "LF"), ("F",), ("RF", "RS", "RB"))},
}


def merge_partition(part: Partition, groups: tuple[tuple[str, ...], ...]) -> Partition:
    flat = [t for g in groups for t in g]
    if flat != list(part.terms):
        raise ValueError(f"{part.name}: groups {groups} must cover its terms {part.terms} in order")
    traps = []
    for g in groups:
        first, last = part.trapezoids[part.terms.index(g[0])], part.trapezoids[part.terms.index(g[-1])]
        traps.append((first[0], first[1], last[2], last[3]))
    return Partition(part.name, part.units, tuple("+".join(g) for g in groups), tuple(traps))


def streamline(rb: RuleBase, merges: dict[str, tuple[tuple[str, ...], ...]], name: str) -> RuleBase:
    unknown = set(merges) - set(CA_INPUTS)
    if unknown:
        raise ValueError(f"merges name unknown inputs {sorted(unknown)}, expected some of {CA_INPUTS}")
    consequents = rb.collision.consequents
    inputs = list(rb.collision.inputs)
    for axis, part in enumerate(rb.collision.inputs):
        groups = merges.get(part.name)
        if groups is None:
            continue
        inputs[axis] = merge_partition(part, groups)
        slices = [[part.terms.index(t) for t in g] for g in groups]
        consequents = np.stack([np.take(consequents, s, axis=axis).mean(axis=axis) for s in slices], axis=axis)
    collision = SugenoController(tuple(inputs), np.ascontiguousarray(consequents), rb.collision.t_norm)
    digest = hashlib.sha256(rb.hash.encode() + repr(sorted(merges.items())).encode()).hexdigest()[:16]
    return dataclasses.replace(rb, collision=collision, name=name, hash=digest)
