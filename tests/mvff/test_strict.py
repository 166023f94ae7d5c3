"""mvff.strict: the model bases, and the rule that no other module writes the strict config again."""

import ast
from pathlib import Path

import pytest
from pydantic import ValidationError

from mvff.strict import FrozenModel, StrictModel, StrictTypesModel

ROOT = Path(__file__).resolve().parents[2]


class Frozen(FrozenModel):
    x: float


class Strict(StrictModel):
    x: float


class StrictTypes(StrictTypesModel):
    x: float


@pytest.mark.parametrize("model", [Frozen, Strict, StrictTypes])
def test_every_base_is_immutable_and_refuses_unknown_keys(model):
    value = model(x=1.0)
    with pytest.raises(ValidationError):
        value.x = 2.0
    with pytest.raises(ValidationError, match="Extra inputs are not permitted"):
        model(x=1.0, y=2.0)


def test_non_finite_numbers_and_converted_types_are_refused_where_said():
    assert Frozen(x=float("nan")).x != Frozen(x=float("nan")).x       # FrozenModel takes NaN
    for model in (Strict, StrictTypes):
        with pytest.raises(ValidationError):
            model(x=float("inf"))
    assert Strict(x="1.5").x == 1.5                                    # StrictModel converts
    with pytest.raises(ValidationError):
        StrictTypes(x="1.5")


def test_no_module_writes_the_frozen_forbid_config_itself():
    written = []
    for path in sorted([*(ROOT / "mvff").rglob("*.py"), *(ROOT / "harness").rglob("*.py")]):
        if path == ROOT / "mvff" / "strict.py":
            continue
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "ConfigDict":
                keys = {k.arg for k in node.keywords}
                if {"frozen", "extra"} <= keys:
                    written.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert written == []
