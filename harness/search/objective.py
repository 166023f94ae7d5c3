"""What a search minimises: one unit-free number per run, smaller = worse for the navigator.

`severity` (the default) keeps the order of `harness.severity` exactly: the severity class
rank (collision 0, near miss 1, then each failed oracle kind, passed last) plus the class's
normalised margin squashed into [0, 1) by (tanh(ratio) + 1) / 2. Two runs compare under this
number as their `Severity.key` compares, so driving it down drives toward the worst failure.

An oracle name: the oracle's smallest normalised margin (margin / |threshold|, as severity
normalises it) over its applicable results, squashed the same way into (-1, 1); a run where the
oracle does not apply scores 1, the value of a pass by a wide margin (the search learns to
leave such geometries).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from harness.oracles import OracleName
from harness.severity import Severity, normalised_margin, run_severity
from mvff.errors import InputError

__all__ = ["SEVERITY_OBJECTIVE", "objective_value", "parse_objective"]

SEVERITY_OBJECTIVE = "severity"


def parse_objective(text: str) -> str:
    names = [o.value for o in OracleName]
    if text != SEVERITY_OBJECTIVE and text not in names:
        raise InputError("mvff search", "--objective", f"severity or an oracle name ({', '.join(names)})", text)
    return text


def _squash(ratio: float | None) -> float:
    # ratio None: nothing finite to normalise (ranks last within its class, like Severity.key).
    return 1.0 if ratio is None else (math.tanh(ratio) + 1.0) / 2.0


def severity_value(sev: Severity) -> float:
    return sev.rank + min(_squash(sev.ratio), math.nextafter(1.0, 0.0))


def objective_value(objective: str, oracles: Sequence[Any], near_miss_dist_nm: float = 0.25) -> float:
    """The objective of one run from its oracle results (objects or stored dicts)."""
    if objective == SEVERITY_OBJECTIVE:
        return severity_value(run_severity(oracles, near_miss_dist_nm))
    ratios = []
    for r in oracles:
        name = r.get("name") if isinstance(r, dict) else getattr(getattr(r, "name", None), "value", None)
        applicable = r.get("applicable", True) if isinstance(r, dict) else r.applicable
        if name == objective and applicable is not False:
            ratio = normalised_margin(r)
            if ratio is not None:
                ratios.append(ratio)
    return math.tanh(min(ratios)) if ratios else 1.0
