"""The COLREG encounter vocabulary, seen from own ship, and its integer codes for arrays.

Names follow DNV trafficgen's encounter types (head-on, overtaking-give-way, overtaking-stand-on,
crossing-give-way, crossing-stand-on) plus `static` (a fixed obstacle with risk of collision) and
`no-risk`. "give-way"/"stand-on" is own ship's role: in overtaking-give-way own ship overtakes, in
overtaking-stand-on own ship is overtaken.

Codes are stable (stored in Parquet and compared across runs): never renumber, only append.
`no-risk` is 0 so a zero-filled code array (padding, absent targets) reads as "no encounter".
"""

from __future__ import annotations

from enum import Enum
from types import MappingProxyType
from typing import Mapping

import numpy as np

from mvff.errors import InputError


class EncounterType(str, Enum):
    NO_RISK = "no-risk"
    HEAD_ON = "head-on"
    CROSSING_GIVE_WAY = "crossing-give-way"
    CROSSING_STAND_ON = "crossing-stand-on"
    OVERTAKING_GIVE_WAY = "overtaking-give-way"
    OVERTAKING_STAND_ON = "overtaking-stand-on"
    STATIC = "static"

    def __str__(self) -> str:
        return self.value


CODE_DTYPE = np.int8

ENCOUNTER_CODES: Mapping[EncounterType, int] = MappingProxyType(
    {
        EncounterType.NO_RISK: 0,
        EncounterType.HEAD_ON: 1,
        EncounterType.CROSSING_GIVE_WAY: 2,
        EncounterType.CROSSING_STAND_ON: 3,
        EncounterType.OVERTAKING_GIVE_WAY: 4,
        EncounterType.OVERTAKING_STAND_ON: 5,
        EncounterType.STATIC: 6,
    }
)

# Index = code; built from ENCOUNTER_CODES so the two can never disagree.
ENCOUNTER_TYPES_BY_CODE: tuple[EncounterType, ...] = tuple(
    sorted(ENCOUNTER_CODES, key=ENCOUNTER_CODES.__getitem__)
)
assert [ENCOUNTER_CODES[t] for t in ENCOUNTER_TYPES_BY_CODE] == list(range(len(EncounterType)))

# The five COLREG Rule 13-15 situations between two power-driven vessels.
COLREG_TYPES: tuple[EncounterType, ...] = (
    EncounterType.HEAD_ON,
    EncounterType.CROSSING_GIVE_WAY,
    EncounterType.CROSSING_STAND_ON,
    EncounterType.OVERTAKING_GIVE_WAY,
    EncounterType.OVERTAKING_STAND_ON,
)


def parse_encounter_type(
    value: object, *, source: str = "<input>", field: str = "encounter_type"
) -> EncounterType:
    """An EncounterType from its string name (or itself); InputError naming source and field."""
    if isinstance(value, EncounterType):
        return value
    try:
        return EncounterType(value)
    except ValueError:
        names = ", ".join(t.value for t in EncounterType)
        raise InputError(source, field, f"one of {names}", value) from None


def encounter_code(value: EncounterType | str) -> int:
    return ENCOUNTER_CODES[parse_encounter_type(value)]


def encounter_type(code: int) -> EncounterType:
    """The EncounterType of an integer code; InputError for an unknown code."""
    if isinstance(code, (bool, np.bool_)) or not isinstance(code, (int, np.integer)):
        raise InputError("<code>", "encounter_code", "an integer encounter code", code)
    if not 0 <= int(code) < len(ENCOUNTER_TYPES_BY_CODE):
        raise InputError(
            "<code>", "encounter_code", f"an integer in [0, {len(ENCOUNTER_TYPES_BY_CODE) - 1}]", code
        )
    return ENCOUNTER_TYPES_BY_CODE[int(code)]


def encode_types(values) -> np.ndarray:
    """Array of names (or EncounterType members) -> int8 code array of the same shape."""
    arr = np.asarray(values, dtype=object)
    flat = [encounter_code(v) for v in arr.ravel()]
    return np.asarray(flat, dtype=CODE_DTYPE).reshape(arr.shape)


def decode_codes(codes) -> np.ndarray:
    """int code array -> array of type names (numpy str) of the same shape, for the edges."""
    arr = np.asarray(codes)
    n_codes = len(ENCOUNTER_TYPES_BY_CODE)
    expected = f"integer encounter codes in [0, {n_codes - 1}]"
    if arr.size and not np.issubdtype(arr.dtype, np.integer):
        raise InputError("<codes>", "encounter_code", expected, arr.ravel()[0])
    bad = arr[(arr < 0) | (arr >= n_codes)]
    if bad.size:
        raise InputError("<codes>", "encounter_code", expected, bad.ravel()[0].item())
    names = np.array([t.value for t in ENCOUNTER_TYPES_BY_CODE])
    return names[arr.astype(np.intp)]
