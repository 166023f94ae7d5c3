"""`mvff schema`: print the JSON Schema of scenario files."""

from __future__ import annotations

import json


def register(sub) -> None:
    p = sub.add_parser("schema", help="print the JSON Schema of scenario files",
                       description="Print the JSON Schema that scenario TOML files are validated against.")
    p.set_defaults(handler=main)


def main(args) -> int:
    from mvff.scenario_io import scenario_json_schema

    print(json.dumps(scenario_json_schema(), indent=2))
    return 0
