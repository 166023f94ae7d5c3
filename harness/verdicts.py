"""One oracle's verdict on one run: the one rule that folds an oracle's results into a verdict.

A per-target oracle gives one result per target, and a stored run, a campaign summary, the
nightly baseline and the MCAP selection each need one verdict per oracle. They all take it from
`oracle_verdicts`:

- results marked `applicable: false` are left out; an oracle with no applicable result has no
  verdict (NULL columns in the runs table, no entry in the baseline, an empty matrix cell);
- passed = every applicable result passed;
- margin = the smallest finite margin (signed, in the oracle's units), None when none is finite;
- t_min and target = those of the decisive result: the one with that margin (the first of
  equal ones), else the first failure, else the first result.

Works on result dicts (`OracleResult.to_dict`, or the stored `oracles_json` list).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

__all__ = ["OracleVerdict", "finite_or_none", "oracle_verdicts", "verdicts_passed"]


@dataclass(frozen=True, slots=True)
class OracleVerdict:
    """One oracle's verdict on one run (see the module for how it is decided)."""

    name: str
    passed: bool
    margin: float | None
    units: str
    t_min: float | None
    target: str | None


def finite_or_none(value: Any) -> float | None:
    """A stored or computed number as a float, None when it is missing, not a number or not
    finite (NaN and infinities are stored as null)."""
    if value is None:
        return None
    try:
        x = float(value)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def oracle_verdicts(results: Iterable[Mapping[str, Any]]) -> tuple[OracleVerdict, ...]:
    """Per-oracle verdicts, in the order the oracles first appear among the results."""
    grouped: dict[str, list[Mapping[str, Any]]] = {}
    for r in results:
        if r.get("applicable", True) is False:
            continue
        grouped.setdefault(str(r["name"]), []).append(r)
    out = []
    for name, rs in grouped.items():
        failing = [r for r in rs if not bool(r["passed"])]
        finite = [r for r in rs if finite_or_none(r.get("margin")) is not None]
        decisive = min(finite, key=lambda r: finite_or_none(r["margin"])) if finite else (failing or rs)[0]
        out.append(OracleVerdict(
            name=name, passed=not failing,
            margin=finite_or_none(decisive.get("margin")) if finite else None,
            units=str(rs[0].get("units", "")), t_min=finite_or_none(decisive.get("t_min")),
            target=decisive.get("target")))
    return tuple(out)


def verdicts_passed(results: Iterable[Mapping[str, Any]]) -> bool:
    """Whether a run passed: every oracle's verdict passed (True with no applicable result)."""
    return all(v.passed for v in oracle_verdicts(results))
