"""From a found failure to a regression: shrink to round numbers, keep failing the same oracle.

A failure's encounter is described by the generator's user-level parameters (own heading and
speed; per target its type, relative course, speed ratio, TCPA, DCPA). Shrinking simplifies
them greedily, one parameter at a time, toward round values, keeping a change only when the
rebuilt encounter (`construct_target`, so the type still holds by construction) still fails the
same oracle for the same navigator:

- a multi-target encounter first loses targets (down to one);
- each parameter walks a ladder from its coarsest round value to finer ones (own heading 0,
  then multiples of 90, 45, 10, 5, 1 deg; own speed multiples of 5, then 1 kn; relative course
  the type's nominal course, then multiples of 10, 5, 1 deg; speed ratio the nominal, then
  multiples of 0.25, 0.1, 0.05; TCPA multiples of 10, 5, 1 min; DCPA 0, then multiples of 0.1,
  0.05 nm). A rung coarser than the value's own precision is tried once; a rung that no longer
  fails is not tried again.

Each round is one simulator batch: every parameter's next rung at once; the first candidate in
a fixed order that still fails is kept. Deterministic (no randomness at all).

The shrunk scenario is promoted with `harness.regressions.promote_failure` (rerun alone, so the
sidecar holds what `mvff run` and the replay reproduce), as the property tests promote theirs,
under the id `search-<navigator>-<type or multi>-<oracle>`, and kept only when that rerun still
fails the oracle.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from harness.encounters import TYPE_RANGES, Encounter, EncounterType, GenerationConfig, construct_target
from harness.encounters import encounter_to_scenario
from harness.pipeline import HarnessContext, evaluate_batch
from harness.regressions import promote_failure, sidecar_path
from mvff.errors import InputError

__all__ = ["ShrinkResult", "fails_oracle", "promote_search_failures", "shrink_failure"]

MAX_ROUNDS = 40

_LADDERS = {
    "own_heading_deg": (0.0, 90.0, 45.0, 10.0, 5.0, 1.0),
    "own_speed_kn": (5.0, 1.0),
    "rel_course_deg": ("nominal", 10.0, 5.0, 1.0),
    "speed_ratio": ("nominal", 0.25, 0.1, 0.05),
    "tcpa_min": (10.0, 5.0, 1.0),
    "dcpa_nm": (0.0, 0.1, 0.05),
}


@dataclass(frozen=True)
class _Target:
    type: EncounterType
    rel_course_deg: float | None
    speed_ratio: float | None
    tcpa_min: float
    dcpa_nm: float


@dataclass(frozen=True)
class _Params:
    own_heading_deg: float
    own_speed_kn: float
    targets: tuple[_Target, ...]


@dataclass(frozen=True)
class ShrinkResult:
    encounter: Encounter
    oracle: str
    rounds: int
    runs: int           # simulated while shrinking


def _params_of(e: Encounter) -> _Params:
    return _Params(e.own_heading_deg, e.own_speed_kn, tuple(
        _Target(t.intended_type, t.params.rel_course_deg, t.params.speed_ratio, t.params.tcpa_min, t.params.dcpa_nm)
        for t in e.targets))


def _build(p: _Params, config: GenerationConfig) -> Encounter | None:
    """The encounter of the parameters, None when they leave the generator's ranges."""
    try:
        targets = tuple(construct_target(
            t.type, target_id=f"t{i}", own_north_nm=0.0, own_east_nm=0.0, own_heading_deg=p.own_heading_deg % 360.0,
            own_speed_kn=p.own_speed_kn, rel_course_deg=t.rel_course_deg, speed_ratio=t.speed_ratio,
            tcpa_min=t.tcpa_min, dcpa_nm=t.dcpa_nm, config=config) for i, t in enumerate(p.targets, start=1))
    except InputError:
        return None
    if not config.own_speed_kn[0] <= p.own_speed_kn <= config.own_speed_kn[1]:
        return None
    # TCPA only from below: construct_target raises a TCPA to reach min_range_nm, so a found
    # failure may hold one above the drawn range.
    if any(t.tcpa_min < config.tcpa_min[0] for t in p.targets):
        return None
    return Encounter(0.0, 0.0, p.own_heading_deg % 360.0, p.own_speed_kn, targets)


def _round_to(value: float, step: float) -> float:
    return round(round(value / step) * step, 6) + 0.0


def _rung(name: str, rung, value: float, t: _Target | None) -> float | None:
    if value is None:
        return None
    if rung == "nominal":
        r = TYPE_RANGES[t.type]
        return r.nominal_rel_course_deg % 360.0 if name == "rel_course_deg" else r.nominal_speed_ratio
    if name in ("own_heading_deg",) and rung == 0.0:
        return 0.0
    if name == "dcpa_nm" and rung == 0.0:
        return 0.0
    return _round_to(value, rung) % 360.0 if name in ("own_heading_deg", "rel_course_deg") else _round_to(value, rung)


def _slots(p: _Params) -> list[tuple[str, int | None]]:
    out: list[tuple[str, int | None]] = [("own_heading_deg", None), ("own_speed_kn", None)]
    for i, t in enumerate(p.targets):
        for name in ("rel_course_deg", "speed_ratio", "tcpa_min", "dcpa_nm"):
            if getattr(t, name) is not None:
                out.append((name, i))
    return out


def _set(p: _Params, name: str, i: int | None, value: float) -> _Params:
    if i is None:
        return dataclasses.replace(p, **{name: value})
    targets = list(p.targets)
    targets[i] = dataclasses.replace(targets[i], **{name: value})
    return dataclasses.replace(p, targets=tuple(targets))


def fails_oracle(oracle_results, oracle: str) -> bool:
    return any(getattr(r.name, "value", r.name) == oracle and r.applicable and not r.passed for r in oracle_results)


def shrink_failure(encounter: Encounter, navigator: str, oracle: str, ctx: HarnessContext,
                   config: GenerationConfig = GenerationConfig(), max_rounds: int = MAX_ROUNDS) -> ShrinkResult:
    """The simplest encounter found that still fails `oracle` for `navigator` (see module)."""
    def failing(candidates: Sequence[Encounter]) -> list[bool]:
        scenarios = [encounter_to_scenario(e, navigator=navigator) for e in candidates]
        result = evaluate_batch(scenarios, ctx)
        return [fails_oracle(result.oracle_results[i], oracle) for i in range(len(scenarios))]

    current = _params_of(encounter)
    if not failing([encounter])[0]:
        raise InputError("shrink", "oracle", f"an encounter that fails {oracle} for {navigator}", "it passes")
    runs, rounds = 1, 0
    # Targets first: drop one at a time while more than one is left.
    while len(current.targets) > 1 and rounds < max_rounds:
        cands = [dataclasses.replace(current, targets=current.targets[:j] + current.targets[j + 1:])
                 for j in range(len(current.targets))]
        built = [(c, _build(c, config)) for c in cands]
        built = [(c, e) for c, e in built if e is not None]
        if not built:
            break
        ok = failing([e for _, e in built])
        runs, rounds = runs + len(built), rounds + 1
        kept = next((c for (c, _), f in zip(built, ok) if f), None)
        if kept is None:
            break
        current = kept
    # Then each parameter down its ladder; position = the next rung to try per slot.
    position = {slot: 0 for slot in _slots(current)}
    while rounds < max_rounds:
        trying = []
        for slot in _slots(current):
            name, i = slot
            ladder = _LADDERS[name]
            value = getattr(current if i is None else current.targets[i], name)
            while position[slot] < len(ladder):
                new = _rung(name, ladder[position[slot]], value, None if i is None else current.targets[i])
                if new is not None and not math.isclose(new, value, abs_tol=1e-9):
                    cand = _set(current, name, i, new)
                    e = _build(cand, config)
                    if e is not None:
                        trying.append((slot, cand, e))
                        break
                position[slot] += 1
        if not trying:
            break
        ok = failing([e for _, _, e in trying])
        runs, rounds = runs + len(trying), rounds + 1
        kept = next(((slot, c) for (slot, c, _), f in zip(trying, ok) if f), None)
        for (slot, _, _), f in zip(trying, ok):
            if not f:
                position[slot] += 1      # that rung breaks the failure: go finer next time
        if kept is not None:
            current = kept[1]
    final = _build(current, config)
    return ShrinkResult(final, oracle, rounds, runs)


def failing_oracle_to_keep(deciding: str | None, failed: Sequence[str]) -> str:
    """The oracle a shrunk failure must keep failing: the run's deciding oracle (harness.severity)
    when it failed; for a near miss (no-collision passed) min-passing-distance, else the first
    failed oracle."""
    if deciding in failed:
        return deciding
    return "min-passing-distance" if "min-passing-distance" in failed else sorted(failed)[0]


def regression_id(navigator: str, encounter: Encounter, oracle: str) -> str:
    return f"search-{navigator}-{encounter.label}-{oracle}"


def promote_search_failures(result, directory: Path, ctx: HarnessContext) -> list[str]:
    """Shrink and promote each navigator's most severe failure of the search; report lines."""
    from harness.severity import most_severe

    lines = []
    if result.config.realism is not None:
        return ["not promoted: shrinking works on the encounter alone, and this search drew realism factors"]
    ctx = dataclasses.replace(ctx, oracles=result.config.oracles)
    for nav in result.config.navigators:
        trials = [t for t in result.of(nav) if not t.summary.passed and t.summary.severity is not None
                  and t.summary.severity.oracle is not None]
        worst = most_severe((t, t.summary.severity) for t in trials)
        if worst is None:
            lines.append(f"{nav}: no failure to promote")
            continue
        trial, sev = worst
        oracle = failing_oracle_to_keep(sev.oracle, trial.failed_oracles)
        shrunk = shrink_failure(trial.encounter, nav, oracle, ctx, result.config.generation)
        lines.append(promote_one(shrunk, nav, ctx, Path(directory),
                                 f"mvff search {result.config.name} trial {trial.number} (shrunk for {oracle})"))
    return lines


def promote_one(shrunk: ShrinkResult, navigator: str, ctx: HarnessContext, directory: Path, found_by: str) -> str:
    from harness.campaign.runner import navigator_token

    rid = regression_id(navigator_token(navigator), shrunk.encounter, shrunk.oracle)
    scenario = encounter_to_scenario(shrunk.encounter, navigator=navigator)
    path, summary = promote_failure(scenario, directory, ctx, regression_id=rid, test_name=found_by,
                                    title=f"Regression: {navigator}, {shrunk.encounter.label}, {shrunk.oracle} failed")
    still = any(o["name"] == shrunk.oracle and o.get("applicable", True) and not o["passed"]
                for o in summary["oracles"])
    if not still:
        path.unlink(missing_ok=True)
        sidecar_path(path).unlink(missing_ok=True)
        return (f"{navigator}: shrunk failure of {shrunk.oracle} passes when run alone; not promoted "
                f"({shrunk.rounds} rounds, {shrunk.runs} runs)")
    return (f"{navigator}: promoted {path} ({shrunk.oracle} fails; shrunk in {shrunk.rounds} round(s), "
            f"{shrunk.runs} run(s)): {scenario.description}")


def promote_stored_failures(search_dir: Path, directory: Path, ctx: HarnessContext,
                            navigators: tuple[str, ...] | None = None) -> list[str]:
    """`promote_search_failures` for a stored search (its search.json and trials.parquet): the
    encounters are rebuilt from the stored parameters (`harness.search.space.encounter_of`)."""
    import json

    import pandas as pd

    from harness.search.runner import SEARCH_JSON, TRIALS_PARQUET
    from harness.search.space import encounter_of

    search_dir = Path(search_dir)
    try:
        meta = json.loads((search_dir / SEARCH_JSON).read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputError(str(search_dir / SEARCH_JSON), "<file>", "the search.json of an mvff search --out DIR",
                         str(exc)) from None
    if meta.get("realism") is not None:
        return ["not promoted: shrinking works on the encounter alone, and this search drew realism factors"]
    config = GenerationConfig(**{k: tuple(v) if isinstance(v, list) else v for k, v in meta["generation"].items()})
    frame = pd.read_parquet(search_dir / TRIALS_PARQUET)
    lines = []
    for nav in navigators or tuple(meta["navigators"]):
        from mvff.navigators.registry import resolve_navigator

        rows = frame[(frame["navigator"] == resolve_navigator(nav).name) & ~frame["passed"]]
        rows = rows[rows["severity_rank"].notna()]
        if not len(rows):
            lines.append(f"{nav}: no failure to promote")
            continue
        ranked = rows.assign(_ratio=rows["severity_ratio"].fillna(float("inf"))).sort_values(
            ["severity_rank", "_ratio", "trial"], kind="stable")
        row = ranked.iloc[0]
        params = json.loads(row["params_json"])
        encounter = encounter_of(params, config)
        failed = json.loads(row["failed_oracles"])
        # the deciding oracle of the run's severity: collision -> no-collision
        label = str(row["severity_label"])
        oracle = "no-collision" if label in ("collision",) else label.removeprefix("failed ")
        oracle = failing_oracle_to_keep(oracle, failed)
        shrunk = shrink_failure(encounter, nav, oracle, ctx, config)
        lines.append(promote_one(shrunk, nav, ctx, Path(directory),
                                 f"mvff search {meta['name']} trial {int(row['trial'])} (shrunk for {oracle})"))
    return lines


def main(argv=None) -> int:
    import argparse
    import sys

    parser = argparse.ArgumentParser(prog="python -m harness.search.shrink",
                                     description="Shrink and promote the most severe failure of stored searches.")
    parser.add_argument("searches", nargs="+", type=Path, metavar="SEARCH_DIR")
    parser.add_argument("--into", type=Path, required=True, metavar="DIR", help="regressions folder")
    args = parser.parse_args(argv)
    try:
        ctx = HarnessContext.default()
        for d in args.searches:
            for line in promote_stored_failures(d, args.into, ctx):
                print(line)
        return 0
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
