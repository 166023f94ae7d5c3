"""Helpers of the nightly tests: the `mvff` command line in-process, a tiny suite folder."""

from __future__ import annotations

import contextlib
import io
import shutil
from dataclasses import dataclass
from pathlib import Path

from harness.cli import main

REPO = Path(__file__).resolve().parents[3]
SUITE_FILES = ("paper-c-fig24.toml", "paper-c-fig26.toml")   # crossing and overtaking give-way


@dataclass(frozen=True)
class Cli:
    code: int
    out: str
    err: str


def run_cli(*argv: str) -> Cli:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(list(argv))
    return Cli(code, out.getvalue(), err.getvalue())


def make_suite_root(base: Path) -> Path:
    root = base / "scenarios"
    (root / "simc").mkdir(parents=True)
    (root / "empty").mkdir()                       # a folder without TOML files is no suite
    for name in SUITE_FILES:
        shutil.copy(REPO / "scenarios" / "paper" / name, root / "simc" / name)
    return root


def newest_night(out_root: Path) -> Path:
    return sorted(p for p in out_root.iterdir() if (p / "night.json").exists())[-1]


