"""Write scenarios as TOML files, atomically."""

from __future__ import annotations

import os
import tempfile
import tomllib
from pathlib import Path

from mvff.scenario import Scenario, scenario_from_dict, scenario_to_toml


def write_scenario_toml(scenario: Scenario, path: str | Path) -> Path:
    """Write `scenario` to `path` as a TOML scenario file; return the path.

    The text is checked to read back to an equal Scenario before anything touches the disk, then
    written to a temporary file in the target directory and moved into place with os.replace,
    so a reader sees either the old file or the whole new one, never part of it.
    """
    path = Path(path)
    text = scenario_to_toml(scenario)
    if scenario_from_dict(tomllib.loads(text), str(path)) != scenario:
        raise ValueError(f"{path}: the TOML form of scenario {scenario.id!r} does not read back equal")
    fd, tmp_name = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as tmp:
            tmp.write(text)
            tmp.flush()
            os.fsync(tmp.fileno())
        os.replace(tmp_name, path)
    except BaseException:
        Path(tmp_name).unlink(missing_ok=True)
        raise
    return path
