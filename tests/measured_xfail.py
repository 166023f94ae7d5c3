"""Strict xfails that can fail only the way they claim, at the numbers they quote.

A known failure of a navigator is a `Measured`: a reason whose numbers are quoted values with a
stated tolerance. Its mark is `xfail(strict=True, raises=KnownFailure)`. The test measures the
quoted quantities and calls `confirm`:

- every quoted number within its tolerance: `KnownFailure` is raised, the one failure the
  mark accepts (the property's check failing as documented);
- a quantity measured outside its tolerance, or not measured at all: a plain AssertionError
  that names it, which the mark does not accept, so the test fails and asks for the quote to
  be re-measured;
- anything else (a TypeError from a refactor, a wrong oracle name): not KnownFailure either,
  so the test fails.

When the navigator is fixed, the check passes and the strict mark reports XPASS.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import NoReturn

import pytest


class KnownFailure(Exception):
    """A documented failure, confirmed at its quoted numbers."""


@dataclass(frozen=True)
class Quote:
    value: float
    tolerance: float
    units: str

    def holds(self, measured: float) -> bool:
        return math.isfinite(measured) and abs(measured - self.value) <= self.tolerance


@dataclass(frozen=True)
class Measured:
    """A known failure: `text` is a str.format template over the names of `quotes`."""

    text: str
    quotes: Mapping[str, Quote] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.quotes:
            raise ValueError(f"a measured xfail quotes at least one number: {self.text!r}")
        self.reason  # a placeholder without a quote is an error when the module is imported

    @property
    def reason(self) -> str:
        text = self.text.format(**{name: q.value for name, q in self.quotes.items()})
        checked = ", ".join(f"{name} ± {q.tolerance:g} {q.units}" for name, q in self.quotes.items())
        return f"{text} [asserted: {checked}]"

    def mark(self) -> pytest.MarkDecorator:
        return pytest.mark.xfail(strict=True, raises=KnownFailure, reason=self.reason)

    def confirm(self, measured: Mapping[str, float], where: str) -> NoReturn:
        """Raise KnownFailure if every quote holds for `measured`, else AssertionError naming the rest."""
        wrong = [f"{name}: measured {measured.get(name)!r}, quoted {q.value:g} ± {q.tolerance:g} {q.units}"
                 for name, q in self.quotes.items()
                 if name not in measured or measured[name] is None or not q.holds(float(measured[name]))]
        if wrong:
            raise AssertionError(f"{where}: the known failure no longer measures as quoted ({'; '.join(wrong)}); "
                                 f"re-measure and update its quote. Quoted: {self.reason}")
        raise KnownFailure(f"{where}: {self.reason}")


def quote(value: float, tolerance: float, units: str) -> Quote:
    return Quote(float(value), float(tolerance), units)
