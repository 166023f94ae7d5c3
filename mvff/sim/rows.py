"""Rows of a batch: take and put the rows of every array in a (nested) frozen dataclass, and
read-only views of the batch's arrays for code that must not write into them."""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["put", "read_only", "take"]


def take(obj, index: np.ndarray):
    """The rows `index` of every array in a (nested) frozen dataclass of batch arrays."""
    if isinstance(obj, np.ndarray):
        return obj[index]
    values = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        values[f.name] = None if value is None else take(value, index)
    return type(obj)(**values)


def put(whole, index: np.ndarray, part) -> None:
    """Write the rows of `part` into rows `index` of every array of `whole` (in place)."""
    if isinstance(whole, np.ndarray):
        whole[index] = part
        return
    for f in dataclasses.fields(whole):
        value = getattr(whole, f.name)
        if value is not None:
            put(value, index, getattr(part, f.name))


def read_only(a: np.ndarray) -> np.ndarray:
    """A read-only view of `a` (the array itself stays writeable)."""
    view = a.view()
    view.flags.writeable = False
    return view
