"""mvff.errors: the one strict JSON reader, and parse_json's errors naming the file."""

import json

import pytest

from mvff.errors import DuplicateKeyError, InputError, NonFiniteNumberError, parse_json, strict_json_loads


def test_the_strict_reader_refuses_duplicate_keys_and_non_finite_numbers():
    assert strict_json_loads('{"a": [1, 2.5, {"b": null}]}') == {"a": [1, 2.5, {"b": None}]}
    with pytest.raises(DuplicateKeyError, match="duplicate key 'b'") as info:
        strict_json_loads('{"a": {"b": 1, "b": 2}}')
    assert info.value.key == "b" and isinstance(info.value, ValueError)
    for constant in ("NaN", "Infinity", "-Infinity"):
        with pytest.raises(NonFiniteNumberError, match=f"{constant} is not a JSON number"):
            strict_json_loads(f'{{"x": {constant}}}')
    with pytest.raises(json.JSONDecodeError):
        strict_json_loads('{"x": ')


@pytest.mark.parametrize("raw, field, expected", [
    (b'{"k": 1, "k": 2}', "k", "each key once"),
    (b'[NaN]', "<file>", "no NaN or Infinity"),
    (b'{"k": ', "<file>", "valid JSON"),
])
def test_parse_json_names_the_file_and_field(raw, field, expected):
    with pytest.raises(InputError) as info:
        parse_json(raw, "night.json")
    assert info.value.source == "night.json" and info.value.field == field
    assert expected in info.value.expected
