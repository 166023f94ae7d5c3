"""Realism fields (ship sizes, environment, sensors, navigating targets) attached to a generated
scenario: the one place campaigns (harness.campaign.generation_profile) and the Hypothesis
strategies (harness.encounters.strategies) add them."""

from __future__ import annotations

import hashlib
import json
from typing import Any

from harness.encounters.situation import GENERATED_ID_RE
from mvff.errors import InputError
from mvff.scenario import Scenario
from mvff.scenario_io import scenario_from_dict

# A navigating target's `navigator` given as this marker gets own ship's navigator spec.
OWN_SHIP_NAVIGATOR = "own-ship"
SOURCE = "generation profile"


def _navigating(data: dict[str, Any], navigating: list[Any]) -> list[Any]:
    """Apply per-target navigator fields to the moving obstacles of `data`; return what was
    applied (None for an obstacle left scripted: static, at rest, or given None)."""
    if len(navigating) != len(data["obstacles"]):
        raise InputError(SOURCE, "navigating", f"one entry per obstacle ({len(data['obstacles'])})", len(navigating))
    applied = []
    for ob, extra in zip(data["obstacles"], navigating):
        if extra is None or ob["kind"] != "moving" or not ob.get("speed_kn"):
            applied.append(None)
            continue
        extra = dict(extra)
        if extra.get("navigator") == OWN_SHIP_NAVIGATOR:
            ob.update(extra, navigator=data["own_ship"]["navigator"])
        else:
            ob.update(extra)
        applied.append(extra)
    return applied


def with_realism(scenario: Scenario, fields: dict[str, Any]) -> Scenario:
    """The scenario with realism fields, validated, under an id whose hash covers them.

    fields: `environment` and `sensors` (scenario tables), `sizes`: (length_m, beam_m) of own
    ship, then of each target in order, `navigating`: per target, None or the obstacle fields
    that make it navigate (`navigator`, optional `model` and `controller`), applied to the moving
    targets only (a static or resting one stays as it is); a `navigator` of "own-ship" is own
    ship's navigator spec. The id's hash covers what was applied, with "own-ship" unresolved: like
    the scenario's own id, it names the encounter and its realism, not the navigator under test
    (run ids cover the whole content). A generated id `gen-<label>-<12 hex>` keeps its form."""
    if not fields:
        return scenario
    data = scenario.model_dump(mode="json", exclude_none=True)
    fields = dict(fields)
    if "navigating" in fields:
        applied = _navigating(data, list(fields.pop("navigating")))
        if any(a is not None for a in applied):
            fields["navigating"] = applied
        if not fields:
            return scenario
    sizes = fields.get("sizes")
    if sizes is not None:
        data["own_ship"]["length_m"], data["own_ship"]["beam_m"] = sizes[0]
        for ob, (length, beam) in zip(data["obstacles"], sizes[1:]):
            ob["length_m"], ob["beam_m"] = length, beam
    for key in ("environment", "sensors"):
        if key in fields:
            data[key] = fields[key]
    digest = hashlib.sha256(json.dumps([scenario.id, fields], sort_keys=True).encode()).hexdigest()[:12]
    match = GENERATED_ID_RE.match(scenario.id)
    data["id"] = f"gen-{match['label']}-{digest}" if match else f"{scenario.id[:100]}-r{digest}"
    return scenario_from_dict(data, source=SOURCE)
