"""Exchange with other tools: DNV maritime-schema TrafficSituation JSON in, TOML scenarios out."""

from harness.interop.export import write_scenario_toml
from harness.interop.maritime_schema import (
    SITUATION_ID_RE,
    ImportSettings,
    load_situation,
    situation_id_parts,
    situation_to_scenario,
)
from harness.interop.situation_forms import SchemaForm, detect_form

__all__ = [
    "SITUATION_ID_RE",
    "ImportSettings",
    "SchemaForm",
    "detect_form",
    "load_situation",
    "situation_id_parts",
    "situation_to_scenario",
    "write_scenario_toml",
]
