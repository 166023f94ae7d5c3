"""Write scenarios as TOML files, atomically."""

from __future__ import annotations

import tomllib
from pathlib import Path

from harness.atomic_files import write_text_atomic
from mvff.scenario import Scenario
from mvff.scenario_io import scenario_from_dict, scenario_to_toml


def write_scenario_toml(scenario: Scenario, path: str | Path) -> Path:
    """Write `scenario` to `path` as a TOML scenario file; return the path.

    The text is checked to read back to an equal Scenario before anything touches the disk, then
    written by `harness.atomic_files` (a reader sees the old file or the whole new one; a device
    or directory at `path` is refused, never replaced).
    """
    path = Path(path)
    text = scenario_to_toml(scenario)
    if scenario_from_dict(tomllib.loads(text), str(path)) != scenario:
        raise ValueError(f"{path}: the TOML form of scenario {scenario.id!r} does not read back equal")
    return write_text_atomic(path, text, make_parents=False)
