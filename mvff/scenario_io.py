"""Scenario files: read and validate them (TOML, mvff's JSON form), write them, and the JSON Schema.

The model itself is mvff.scenario; this module sits above it (commonroad-io keeps its model
apart from its readers the same way)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from mvff.errors import InputError, parse_json, parse_toml, read_input_bytes, validate_model
from mvff.scenario import Scenario

__all__ = ["SCENARIO_JSON_SUFFIX", "is_scenario_json", "load_scenario", "load_scenario_json", "scenario_from_dict",
           "scenario_json_schema", "scenario_to_toml"]


def scenario_from_dict(data: Any, source: str = "<dict>") -> Scenario:
    """Validate a parsed scenario; InputError (or InputErrors: all of them) names source and field."""
    if not isinstance(data, dict):
        raise InputError(source, "<root>", "a table / JSON object (a scenario)", type(data).__name__)
    return validate_model(Scenario, data, source)


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a TOML scenario file; raise InputError naming the file and field."""
    path = Path(path)
    raw = read_input_bytes(path, "a scenario TOML file")
    return scenario_from_dict(parse_toml(raw, str(path)), str(path))


# The extension of a scenario in mvff's own JSON form (what the runs table's scenario_json holds);
# `.json` files are told apart by their keys (`is_scenario_json`).
SCENARIO_JSON_SUFFIX = ".scenario.json"


def is_scenario_json(data: Any) -> bool:
    """Whether parsed JSON is an mvff scenario (snake_case `own_ship`), not a TrafficSituation."""
    return isinstance(data, dict) and "own_ship" in data


def load_scenario_json(path: str | Path) -> Scenario:
    """Read a scenario in mvff's JSON form (`Scenario.canonical_json`, the stored scenario_json)."""
    path = Path(path)
    raw = read_input_bytes(path, "a scenario JSON file")
    return scenario_from_dict(parse_json(raw, str(path)), str(path))


def scenario_to_toml(scenario: Scenario) -> str:
    """Serialise a scenario as a TOML file that `load_scenario` reads back to an equal object."""
    import tomli_w

    data = scenario.model_dump(mode="json", exclude_none=True)
    return tomli_w.dumps(data)


def scenario_json_schema() -> dict[str, Any]:
    return Scenario.model_json_schema()
