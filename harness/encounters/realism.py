"""Realism fields (ship sizes, environment, sensors) attached to a generated scenario: the one
place campaigns (harness.campaign.generation_profile) and the Hypothesis strategies
(harness.encounters.strategies) add them."""

from __future__ import annotations

import hashlib
import json
from typing import Any

from harness.encounters.situation import GENERATED_ID_RE
from mvff.scenario import Scenario, scenario_from_dict


def with_realism(scenario: Scenario, fields: dict[str, Any]) -> Scenario:
    """The scenario with realism fields, validated, under an id whose hash covers them.

    fields: `environment` and `sensors` (scenario tables), `sizes`: (length_m, beam_m) of own
    ship, then of each target in order. A generated id `gen-<label>-<12 hex>` keeps its form."""
    if not fields:
        return scenario
    data = scenario.model_dump(mode="json", exclude_none=True)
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
    return scenario_from_dict(data, source="generation profile")
