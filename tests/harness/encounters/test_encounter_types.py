import numpy as np
import pytest

from harness.encounters import (
    ENCOUNTER_CODES,
    ENCOUNTER_TYPES_BY_CODE,
    EncounterType,
    decode_codes,
    encode_types,
    encounter_code,
    encounter_type,
    parse_encounter_type,
)
from mvff.errors import InputError


def test_values_are_exactly_the_vocabulary():
    assert {t.value for t in EncounterType} == {
        "head-on", "crossing-give-way", "crossing-stand-on", "overtaking-give-way",
        "overtaking-stand-on", "static", "no-risk",
    }
    assert str(EncounterType.HEAD_ON) == "head-on"


def test_codes_are_stable():
    # Stored codes must never change meaning: this literal is the contract.
    assert {t.value: c for t, c in ENCOUNTER_CODES.items()} == {
        "no-risk": 0, "head-on": 1, "crossing-give-way": 2, "crossing-stand-on": 3,
        "overtaking-give-way": 4, "overtaking-stand-on": 5, "static": 6,
    }
    assert [ENCOUNTER_CODES[t] for t in ENCOUNTER_TYPES_BY_CODE] == list(range(7))


def test_round_trip_arrays_keep_shape():
    names = np.array([["head-on", "static"], ["no-risk", "crossing-stand-on"]])
    codes = encode_types(names)
    assert codes.dtype == np.int8 and codes.shape == (2, 2)
    assert codes.tolist() == [[1, 6], [0, 3]]
    assert decode_codes(codes).tolist() == names.tolist()
    assert encounter_type(encounter_code("overtaking-give-way")) is EncounterType.OVERTAKING_GIVE_WAY


@pytest.mark.parametrize("bad", ["headon", "", 3])
def test_parse_rejects_unknown_names(bad):
    with pytest.raises(InputError) as err:
        parse_encounter_type(bad, source="suite.toml", field="expect.encounter")
    assert err.value.source == "suite.toml" and err.value.field == "expect.encounter"
    assert "head-on" in err.value.expected


@pytest.mark.parametrize("bad", [[7], [-1], [1.0]])
def test_decode_rejects_unknown_codes(bad):
    with pytest.raises(InputError):
        decode_codes(np.array(bad))


def test_encounter_type_rejects_bad_codes():
    with pytest.raises(InputError):
        encounter_type(7)
    with pytest.raises(InputError):
        encounter_type(True)
