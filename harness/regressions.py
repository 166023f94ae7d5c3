"""Regression scenarios: failures found by the generators, kept as explicit files and replayed.

A regression is two files in one directory:

- `<id>.toml`: an ordinary scenario file (`mvff run <id>.toml` runs it like any other);
- `<id>.expected.json`: the sidecar, what the failing run produced when it was recorded: the
  navigator, achieved minimum distance, collision, goal, the failing oracles (name, target,
  actual, margin, t_min), the scenario's content hash, the mvff version and rule base hash, and
  the test that found it.

Why explicit files: Hypothesis's example database is keyed by the test's source, so editing a
test orphans its saved failures; a committed scenario file survives any edit.

`replay(path, ctx)` reruns the scenario and compares with the sidecar (a divergence check, like
Scenic's replay): the same failing oracle set and the same numbers within `REPLAY_TOLERANCE`.
A changed scenario file (content hash) is a difference, because the comparison would then be
meaningless. A changed mvff version or rule base is only a note: when the numbers still agree
the regression still holds; when they do not, the note says why (re-record with
`python -m harness.regressions rerecord FILE...`).

Command line: `python -m harness.regressions replay|rerecord FILE_OR_DIR...` (exit 1 when a
replay diverges, 2 on bad input).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import ValidationError

from harness.pipeline import BatchResult, HarnessContext, evaluate_batch, run_id
from harness.resources import regressions_scenarios_dir
from mvff import __version__
from harness.atomic_files import write_text_atomic
from mvff.errors import InputError, raise_validation
from mvff.scenario import Scenario
from mvff.scenario_io import load_scenario, scenario_from_dict, scenario_to_toml
from mvff.strict import FrozenModel

__all__ = [
    "REGRESSIONS_ENV",
    "REPLAY_TOLERANCE",
    "SIDECAR_SUFFIX",
    "FailingOracle",
    "Regression",
    "RegressionRecord",
    "ReplayResult",
    "compare_records",
    "default_regressions_dir",
    "load_regression",
    "load_regressions",
    "promote_failure",
    "record_from_summary",
    "regressions_dir",
    "replay",
    "replay_summary",
    "rerecord",
    "sidecar_path",
    "write_regression",
]

REGRESSIONS_ENV = "MVFF_REGRESSIONS_DIR"
SIDECAR_SUFFIX = ".expected.json"
SIDECAR_FORMAT = 1
# Replays are deterministic (same scenario, same code, same rule base -> same floats); 1e-9
# leaves room for a different NumPy build's last-ulp differences but not for a changed result.
REPLAY_TOLERANCE = 1e-9


class _Record(FrozenModel):
    """Regression records: immutable, no unknown key (mvff.strict)."""


class FailingOracle(_Record):
    """One failed oracle verdict as recorded (numbers as in `OracleResult.to_dict`)."""

    name: str
    target: str | None
    actual: float | None
    margin: float | None
    t_min: float | None

    @property
    def key(self) -> tuple[str, str]:
        return self.name, self.target or ""


class RegressionRecord(_Record):
    """The content of a sidecar file."""

    format: int = SIDECAR_FORMAT
    scenario_id: str
    scenario_hash: str
    navigator: str
    min_distance_nm: float | None
    collision: bool
    goal_reached: bool
    passed: bool
    failing_oracles: list[FailingOracle]
    mvff_version: str
    rule_base_hash: str
    found_by: str


@dataclass(frozen=True)
class Regression:
    path: Path                 # the scenario TOML
    scenario: Scenario
    expected: RegressionRecord


@dataclass(frozen=True)
class ReplayResult:
    path: Path
    scenario_id: str
    matches: bool
    differences: tuple[str, ...]   # why the replay diverged (empty when it matches)
    notes: tuple[str, ...]         # provenance changes that do not by themselves diverge
    expected: RegressionRecord
    actual: RegressionRecord


def default_regressions_dir() -> Path:
    """The repository's `scenarios/regressions/`, through the package data (harness.resources)."""
    return regressions_scenarios_dir()


def regressions_dir(environ: Mapping[str, str]) -> Path:
    """Where found failures are written: $MVFF_REGRESSIONS_DIR, else the repository's folder."""
    value = environ.get(REGRESSIONS_ENV, "").strip()
    return Path(value) if value else default_regressions_dir()


def sidecar_path(scenario_path: Path) -> Path:
    scenario_path = Path(scenario_path)
    return scenario_path.with_name(scenario_path.stem + SIDECAR_SUFFIX)


def record_from_summary(scenario: Scenario, summary: Mapping[str, Any], *, test_name: str,
                        rule_base_hash: str, mvff_version: str = __version__) -> RegressionRecord:
    """The sidecar record of one run's `BatchResult.summary(i)`."""
    if summary.get("scenario_id") != scenario.id:
        raise InputError("write_regression", "summary.scenario_id",
                         f"the summary of scenario '{scenario.id}'", summary.get("scenario_id"))
    failing = sorted(
        (FailingOracle(name=o["name"], target=o.get("target"), actual=o.get("actual"),
                       margin=o.get("margin"), t_min=o.get("t_min"))
         for o in summary["oracles"] if o.get("applicable", True) and not o["passed"]),
        key=lambda f: f.key)
    return RegressionRecord(
        scenario_id=scenario.id, scenario_hash=scenario.content_hash(),
        navigator=summary["navigator"], min_distance_nm=summary["min_distance_nm"],
        collision=bool(summary["collision"]), goal_reached=bool(summary["goal_reached"]),
        passed=bool(summary["passed"]), failing_oracles=failing, mvff_version=mvff_version,
        rule_base_hash=rule_base_hash, found_by=test_name)


def write_regression(scenario: Scenario, summary: Mapping[str, Any], directory: str | Path, *,
                     test_name: str, rule_base_hash: str, mvff_version: str = __version__) -> Path:
    """Write `<scenario.id>.toml` and its sidecar into `directory` (created if missing), each
    atomically, replacing an earlier pair of that id. Returns the TOML path.

    The sidecar is written first: a reader never sees a new scenario next to a stale sidecar
    whose hash would match it.
    """
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    record = record_from_summary(scenario, summary, test_name=test_name,
                                 rule_base_hash=rule_base_hash, mvff_version=mvff_version)
    toml_path = directory / f"{scenario.id}.toml"
    write_text_atomic(sidecar_path(toml_path), json.dumps(record.model_dump(mode="json"), indent=2) + "\n")
    write_text_atomic(toml_path, scenario_to_toml(scenario))
    return toml_path


def promote_failure(scenario: Scenario, directory: str | Path, ctx: HarnessContext, *,
                    regression_id: str, test_name: str, title: str | None = None,
                    alone: BatchResult | None = None) -> tuple[Path, dict[str, Any]]:
    """Keep a failing scenario as a regression named `regression_id` and write both files.
    Returns (TOML path, the summary recorded).

    The sidecar must hold what `mvff run` and `replay` reproduce, i.e. the scenario run alone,
    so the scenario is rerun by itself, unless `alone` is given: a result whose only run is
    this scenario (under its old id). Renaming cannot change a run (the simulator reads no id,
    title or description), so that run's summary is relabelled instead of paying for a rerun;
    the replay tests would catch a simulator that broke this.

    The description keeps the generated id and description, so the origin stays readable.
    """
    data = scenario.model_dump(mode="json")
    origin = f"Found by {test_name} as {scenario.id}."
    data.update(id=regression_id, title=title or scenario.title,
                description=f"{origin} {scenario.description}".strip())
    kept = scenario_from_dict(data, source="promote_failure")
    if alone is not None and len(alone.trajectory.scenarios) == 1 and \
            alone.trajectory.scenarios[0] == scenario:
        summary = _relabel(alone.summary(0), kept, ctx)
    else:
        summary = evaluate_batch([kept], ctx).summary(0)
    path = write_regression(kept, summary, directory, test_name=test_name,
                            rule_base_hash=ctx.sim.rules.hash, mvff_version=ctx.code_version)
    return path, summary


def _relabel(summary: dict[str, Any], scenario: Scenario, ctx: HarnessContext) -> dict[str, Any]:
    oracles = [{**o, "scenario_id": scenario.id} for o in summary["oracles"]]
    return {**summary, "scenario_id": scenario.id,
            "run_id": run_id(scenario, ctx.sim.rule_base_of(scenario).key, ctx.oracles.hash),
            "oracles": oracles}


def load_regression(path: str | Path) -> Regression:
    path = Path(path)
    scenario = load_scenario(path)
    side = sidecar_path(path)
    try:
        raw = side.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(str(side), "<file>", f"the sidecar of {path.name}", exc.strerror) from None
    try:
        record = RegressionRecord.model_validate_json(raw)
    except ValidationError as exc:
        raise_validation(str(side), exc)
    if record.scenario_id != scenario.id:
        raise InputError(str(side), "scenario_id", f"the id of {path.name} ('{scenario.id}')",
                         record.scenario_id)
    return Regression(path=path, scenario=scenario, expected=record)


def load_regressions(directory: str | Path) -> list[Regression]:
    """Every regression in `directory`, sorted by file name. A scenario without a sidecar or a
    sidecar without a scenario is an error (a half-promoted regression)."""
    directory = Path(directory)
    if not directory.is_dir():
        raise InputError(str(directory), "<directory>", "a directory of regression scenarios",
                         "no such directory")
    tomls = sorted(directory.glob("*.toml"))
    stems = {p.stem for p in tomls}
    for side in sorted(directory.glob(f"*{SIDECAR_SUFFIX}")):
        if side.name[: -len(SIDECAR_SUFFIX)] not in stems:
            raise InputError(str(side), "<file>", "a sidecar next to its scenario .toml",
                             "no scenario file")
    return [load_regression(p) for p in tomls]


def _close(a: float | None, b: float | None, tol: float) -> bool:
    if a is None or b is None:
        return a is None and b is None
    return math.isclose(a, b, rel_tol=0.0, abs_tol=tol)


def compare_records(expected: RegressionRecord, actual: RegressionRecord,
                    tol: float = REPLAY_TOLERANCE) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(differences, notes) between a recorded and a replayed outcome."""
    diffs: list[str] = []
    notes: list[str] = []
    if expected.scenario_hash != actual.scenario_hash:
        diffs.append(f"scenario content changed since recording: hash {expected.scenario_hash} "
                     f"-> {actual.scenario_hash}")
    for name in ("navigator", "collision", "goal_reached", "passed"):
        if getattr(expected, name) != getattr(actual, name):
            diffs.append(f"{name}: recorded {getattr(expected, name)!r}, replayed {getattr(actual, name)!r}")
    if not _close(expected.min_distance_nm, actual.min_distance_nm, tol):
        diffs.append(f"min_distance_nm: recorded {expected.min_distance_nm!r}, "
                     f"replayed {actual.min_distance_nm!r}")
    want = {f.key: f for f in expected.failing_oracles}
    got = {f.key: f for f in actual.failing_oracles}
    if want.keys() != got.keys():
        diffs.append(f"failing oracles: recorded {sorted(want)}, replayed {sorted(got)}")
    for key in sorted(want.keys() & got.keys()):
        for name in ("actual", "margin", "t_min"):
            a, b = getattr(want[key], name), getattr(got[key], name)
            if not _close(a, b, tol):
                diffs.append(f"{key[0]} (target {key[1] or '-'}) {name}: recorded {a!r}, replayed {b!r}")
    if expected.rule_base_hash != actual.rule_base_hash:
        notes.append(f"rule base changed since recording: {expected.rule_base_hash} -> "
                     f"{actual.rule_base_hash}")
    if expected.mvff_version != actual.mvff_version:
        notes.append(f"mvff version changed since recording: {expected.mvff_version} -> "
                     f"{actual.mvff_version}")
    return tuple(diffs), tuple(notes)


def replay_summary(regression: Regression, summary: Mapping[str, Any], *, rule_base_hash: str,
                   mvff_version: str = __version__, tol: float = REPLAY_TOLERANCE) -> ReplayResult:
    """Compare a run's summary (from the pipeline or `mvff run --json`) with the sidecar."""
    actual = record_from_summary(regression.scenario, summary, test_name=regression.expected.found_by,
                                 rule_base_hash=rule_base_hash, mvff_version=mvff_version)
    diffs, notes = compare_records(regression.expected, actual, tol)
    return ReplayResult(path=regression.path, scenario_id=regression.scenario.id,
                        matches=not diffs, differences=diffs, notes=notes,
                        expected=regression.expected, actual=actual)


def replay(path: str | Path, ctx: HarnessContext, tol: float = REPLAY_TOLERANCE) -> ReplayResult:
    """Rerun a regression scenario alone and compare it with its sidecar."""
    regression = load_regression(path)
    result = evaluate_batch([regression.scenario], ctx)
    return replay_summary(regression, result.summary(0), rule_base_hash=ctx.sim.rules.hash,
                          mvff_version=ctx.code_version, tol=tol)


def rerecord(path: str | Path, ctx: HarnessContext) -> Path:
    """Rerun a regression and overwrite its sidecar with today's outcome (after an intended
    change of the navigator or rule base); keeps the test that found it."""
    regression = load_regression(path)
    result = evaluate_batch([regression.scenario], ctx)
    return write_regression(regression.scenario, result.summary(0), regression.path.parent,
                            test_name=regression.expected.found_by,
                            rule_base_hash=ctx.sim.rules.hash, mvff_version=ctx.code_version)


def _expand(paths: Sequence[str]) -> list[Path]:
    out: list[Path] = []
    for name in paths:
        p = Path(name)
        out.extend(r.path for r in load_regressions(p)) if p.is_dir() else out.append(p)
    return out


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m harness.regressions",
                                     description="Replay or re-record regression scenarios.")
    parser.add_argument("action", choices=["replay", "rerecord"])
    parser.add_argument("paths", nargs="+", metavar="FILE_OR_DIR")
    args = parser.parse_args(argv)
    try:
        ctx = HarnessContext.default()
        paths = _expand(args.paths)
        status = 0
        for path in paths:
            if args.action == "rerecord":
                print(f"re-recorded {rerecord(path, ctx)}")
                continue
            res = replay(path, ctx)
            print(f"{'SAME' if res.matches else 'DIVERGED'} {res.path}")
            for line in res.differences + res.notes:
                print(f"  {line}")
            status |= 0 if res.matches else 1
        return status
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
