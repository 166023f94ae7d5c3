"""Scenario files: read and validate them (TOML, mvff's JSON form), write them, and the JSON Schema.

The model itself is mvff.scenario; this module sits above it (commonroad-io keeps its model
apart from its readers the same way) and resolves what the model only names: a scenario read
here has its navigator checked against the registry (`REGISTRY_CHECKS`). Reading a file runs no
plugin code: a spec's form is checked (a registered name is looked up in the installed metadata),
and the params only of a registered navigator; a module or file spec is imported when a run is
built, and only if the user allowed it (harness.inputs, --allow-plugin)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from mvff.errors import FieldsError, InputError, parse_json, parse_toml, read_input_bytes, validate_model
from mvff.navigators.registry import (NavigatorLoadError, check_spec_form, is_registered, params_errors,
                                      resolve_navigator)
from mvff.scenario import NAVIGATOR_CHECKS, NavigatorKind, Scenario, _spec_text

__all__ = ["REGISTRY_CHECKS", "SCENARIO_CONTEXT", "SCENARIO_JSON_SUFFIX", "RegistryChecks", "is_scenario_json", "load_scenario", "load_scenario_json", "scenario_from_dict",
           "scenario_json_schema", "scenario_to_toml", "with_navigator"]


class RegistryChecks:
    """The navigator checks of a scenario read here (mvff.scenario.NavigatorChecks) by the registry."""

    def check_kind(self, spec: str) -> None:
        try:
            check_spec_form(spec)
        except NavigatorLoadError as exc:
            raise ValueError(exc.expected) from None

    def check_params(self, spec: str, params: dict[str, Any]) -> None:
        if not is_registered(spec):
            return       # checked once the plugin is allowed and loaded (navigator_params_errors)
        navigator = resolve_navigator(spec)
        errors = params_errors(navigator, params)
        if errors:
            raise FieldsError(tuple(f for f, _ in errors),
                              f"the params of navigator {navigator.name!r} ({navigator.Params.__name__}): "
                              + "; ".join(f"{f}: {m}" for f, m in errors))


REGISTRY_CHECKS = RegistryChecks()
# The validation context of every scenario read from data (`Scenario.model_validate(data, context=...)`).
SCENARIO_CONTEXT = {NAVIGATOR_CHECKS: REGISTRY_CHECKS}


def with_navigator(scenario: Scenario, kind: NavigatorKind | str) -> Scenario:
    """`scenario.with_navigator(kind)` once kind has the form of a navigator spec (else NavigatorLoadError)."""
    check_spec_form(_spec_text(kind))
    return scenario.with_navigator(kind)


def scenario_from_dict(data: Any, source: str = "<dict>") -> Scenario:
    """Validate a parsed scenario; InputError (or InputErrors: all of them) names source and field."""
    if not isinstance(data, dict):
        raise InputError(source, "<root>", "a table / JSON object (a scenario)", type(data).__name__)
    return validate_model(Scenario, data, source, SCENARIO_CONTEXT)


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
