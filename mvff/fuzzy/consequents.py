"""Learned consequents: Table 1's cells shifted by a few grouped offsets, and merged cells sharing one output.

Learning (issue 30). Table 1 has 210 cells; learning each alone is a 210-dimensional search that
a budget of a few hundred simulated candidates cannot explore (CMA-ES needs of the order of ten
times the dimension in generations). The cells are instead shifted by additive offsets shared by
groups, chosen from how the inputs act on the turn: one offset per (d_obs, theta) pair (how
strongly to turn for an obstacle at that distance and bearing, 2 x 7) plus one per (d_obs, phi)
pair (how the obstacle's heading modulates it, 2 x 5): 24 numbers. A cell's angle is
clip(Table 1 cell + offset[d, theta] + offset[d, phi], 0, 90) degrees, rounded to 0.1 degree (the
rules file's precision, so the packaged file is the learned member exactly). The clip keeps every
consequent a starboard turn of at most 90 degrees, Table 1's own range: the learned base turns to
starboard by construction (Rule 14/15's side), as Table 1 does.

The v_rel groups (stage 3 of the learning, N_OFFSETS_VREL = 60 numbers): the 24 above plus one
offset per (v_rel, theta) pair (3 x 7) and one per (v_rel, phi) pair (3 x 5). The 24 groups leave
v_rel out, so a learned turn could depend on the relative speed only through Table 1's own
columns; the training-side diagnosis found the remaining too-close passings split by it (slow
converging crossings from port fail most, fast crossings from starboard next), so the v_rel
pairs give the cells that freedom. Table 1 is a table of free cells (the consequents are what
the learning optimises), so these groups add no parameter the method fixes: they only let more
of the 210 cells move apart. A cell's angle is then clip(cell + offset[d, theta] + offset[d, phi]
+ offset[v, theta] + offset[v, phi], 0, 90), rounded to 0.1 degree as above.

Streamlining on the paper's term sets. A group of neighbouring terms of one input (e.g. phi's
LB and LS) is merged by giving every cell that differs only in that input one shared output,
the mean of the cells it replaces (rounded to 0.1 degree): the rule "phi is LB or LS" fires
with the sum of the two cells' strengths (the weighted mean of a zero-order Sugeno system adds
them). The term sets stay the paper's, so such a base stacks with every other packaged base,
and its distinct rules are the product of the group counts (`rule_count`).
"""

from __future__ import annotations

import numpy as np

from mvff.fuzzy.rulebase import CA_INPUTS

__all__ = ["ANGLE_RANGE_DEG", "N_OFFSETS", "N_OFFSETS_VREL", "OFFSET_BOUND_DEG", "merge_cells", "merged_cells_share_outputs",
           "offset_consequents", "rule_count"]

ANGLE_RANGE_DEG = (0.0, 90.0)
OFFSET_BOUND_DEG = 45.0     # each offset in [-45, 45]: two Table 1 steps of 22.5 either way
_SHAPE = (2, 3, 7, 5)       # (d_obs, v_rel, theta, phi) term counts of the paper
N_OFFSETS = _SHAPE[0] * _SHAPE[2] + _SHAPE[0] * _SHAPE[3]
N_OFFSETS_VREL = N_OFFSETS + _SHAPE[1] * _SHAPE[2] + _SHAPE[1] * _SHAPE[3]


def offset_consequents(table: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Table 1's cells (d_obs, v_rel, theta, phi) shifted by the 24 grouped offsets z (degrees), or
    by the 60 of the v_rel groups (the 24, then (v_rel, theta) 3 x 7, then (v_rel, phi) 3 x 5)."""
    table = np.asarray(table, dtype=float)
    z = np.asarray(z, dtype=float).reshape(-1)
    if table.shape != _SHAPE or z.size not in (N_OFFSETS, N_OFFSETS_VREL):
        raise ValueError(f"expected a {_SHAPE} table and {N_OFFSETS} or {N_OFFSETS_VREL} offsets, got "
                         f"{table.shape} and {z.size}")
    shift = z[:14].reshape(2, 7)[:, None, :, None] + z[14:24].reshape(2, 5)[:, None, None, :]
    if z.size == N_OFFSETS_VREL:
        shift = (shift + z[24:45].reshape(3, 7)[None, :, :, None] + z[45:60].reshape(3, 5)[None, :, None, :])
    out = np.clip(table + shift, *ANGLE_RANGE_DEG)
    return np.ascontiguousarray(np.round(out, 1))


def _slices(terms: tuple[str, ...], groups) -> list[list[int]]:
    flat = [t for g in groups for t in g]
    if flat != list(terms):
        raise ValueError(f"groups {[list(g) for g in groups]} must cover the terms {list(terms)} in order")
    return [[terms.index(t) for t in g] for g in groups]


def merge_cells(consequents: np.ndarray, terms: dict[str, tuple[str, ...]],
                merges: dict[str, tuple[tuple[str, ...], ...]]) -> np.ndarray:
    """Every cell of a merged group gets the group's mean (rounded to 0.1 degree); shape kept."""
    unknown = set(merges) - set(CA_INPUTS)
    if unknown:
        raise ValueError(f"merges name unknown inputs {sorted(unknown)}, expected some of {CA_INPUTS}")
    out = np.array(consequents, dtype=float)
    for axis, name in enumerate(CA_INPUTS):
        if name not in merges:
            continue
        for s in _slices(terms[name], merges[name]):
            mean = np.take(out, s, axis=axis).mean(axis=axis, keepdims=True)
            index = [slice(None)] * out.ndim
            index[axis] = s
            out[tuple(index)] = np.broadcast_to(mean, np.take(out, s, axis=axis).shape)
    return np.ascontiguousarray(np.round(out, 1))


def merged_cells_share_outputs(consequents: np.ndarray, terms: dict[str, tuple[str, ...]],
                               merges: dict[str, tuple[tuple[str, ...], ...]]) -> list[str]:
    """Cells of a merged group whose outputs differ (empty: the merges hold), as readable names."""
    bad = []
    for axis, name in enumerate(CA_INPUTS):
        for s in _slices(terms[name], merges.get(name, tuple((t,) for t in terms[name]))):
            block = np.take(consequents, s, axis=axis)
            spread = block.max(axis=axis) - block.min(axis=axis)
            for idx in zip(*np.nonzero(spread > 1e-9)):
                cell = [terms[n][i] for n, i in zip(CA_INPUTS[:axis] + CA_INPUTS[axis + 1:], idx)]
                bad.append(f"{name} in {[terms[name][i] for i in s]} at {'/'.join(cell)}")
    return bad


def rule_count(terms: dict[str, tuple[str, ...]], merges: dict[str, tuple[tuple[str, ...], ...]]) -> int:
    """Distinct rules: the product over inputs of their (merged) term groups."""
    return int(np.prod([len(merges.get(n, terms[n])) for n in CA_INPUTS]))

