"""The frozen suites: every subdirectory of the scenarios root holding scenario TOML files."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from harness.storage.schema import PATH_TOKEN_PATTERN
from mvff.errors import InputError

__all__ = ["SUITE_PREFIX", "Suite", "discover_suites"]

SUITE_PREFIX = "suite-"


@dataclass(frozen=True)
class Suite:
    name: str                  # the directory name, e.g. "paper"
    directory: Path
    files: tuple[Path, ...]    # sorted *.toml

    @property
    def campaign(self) -> str:
        return f"{SUITE_PREFIX}{self.name}"


def discover_suites(scenarios_root: str | Path) -> tuple[Suite, ...]:
    """Suites in name order; a directory without TOML files (e.g. an empty regressions/) is no
    suite. Only the directory's own files count, so a suite is one flat, reviewable folder."""
    root = Path(scenarios_root)
    if not root.is_dir():
        raise InputError(str(root), "<directory>", "a directory of suite folders of scenario TOML files",
                         "no such directory")
    suites = []
    for sub in sorted(p for p in root.iterdir() if p.is_dir() and not p.name.startswith(".")):
        files = tuple(sorted(sub.glob("*.toml")))
        if not files:
            continue
        if not PATH_TOKEN_PATTERN.match(SUITE_PREFIX + sub.name):
            raise InputError(str(sub), "<directory name>", "letters, digits, '.', '_' or '-'", sub.name)
        suites.append(Suite(sub.name, sub, files))
    return tuple(suites)
