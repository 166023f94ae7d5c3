"""The model bases every file format and spec of mvff and its harness builds on (one place for the rule).

- `FrozenModel`: immutable, and an unknown key is an error (a typo is never a default).
- `StrictModel`: as FrozenModel, and NaN or infinite numbers are errors too.
- `StrictTypesModel`: as StrictModel, and types are not converted (a number field takes a number,
  never a numeric string or a boolean): for wire messages and foreign formats read as they came.
"""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict

__all__ = ["FrozenModel", "StrictModel", "StrictTypesModel"]


class FrozenModel(BaseModel):
    model_config = ConfigDict(frozen=True, extra="forbid")


class StrictModel(FrozenModel):
    model_config = ConfigDict(allow_inf_nan=False)


class StrictTypesModel(StrictModel):
    model_config = ConfigDict(strict=True)
