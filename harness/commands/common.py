"""Helpers shared by subcommands: loading scenario inputs, navigator names."""

from __future__ import annotations

import sys
from pathlib import Path

from mvff.errors import InputError, parse_json, raise_all, read_input_bytes
from mvff.scenario import NavigatorKind, Scenario, is_scenario_json, load_scenario, scenario_from_dict, start_leg_warnings

# The built-ins, for `mvff import` (a situation's own ship gets a built-in navigator there).
NAVIGATOR_NAMES = [k.value for k in NavigatorKind]
NAVIGATOR_HELP = ("a registered name (`mvff navigators` lists them), package.module:Class or "
                  "path/to/file.py:Class; an unknown or broken one is exit 2")


def navigator_spec(text: str) -> str:
    """argparse type of `--navigator`: an unknown or broken spec is a usage error (exit 2) whose
    message says what is wrong and lists the registered navigators."""
    import argparse

    from mvff.navigators.registry import NavigatorLoadError, resolve_navigator

    try:
        resolve_navigator(text)
    except NavigatorLoadError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None
    return text

INPUT_FORMS = ("a .toml scenario, a .json scenario (mvff's own form, as stored in the runs table's "
               "scenario_json) or a .json maritime-schema TrafficSituation")


def add_rule_base_option(parser) -> None:
    """`--rule-base NAME`: the fuzzy rule base of every scenario that names none in its navigator."""
    from mvff.fuzzy import DEFAULT_RULE_BASE, rule_base_names

    parser.add_argument("--rule-base", choices=rule_base_names(), metavar="NAME",
                        help=f"MVFF rule base for scenarios that name none ({', '.join(rule_base_names())}; "
                             f"default {DEFAULT_RULE_BASE}); its name and hash enter every run id")


def context_factory(args):
    """A picklable HarnessContext factory for the selected rule base (campaign workers build their own)."""
    import functools

    from harness.pipeline import HarnessContext

    name = getattr(args, "rule_base", None)
    return HarnessContext.default if name is None else functools.partial(HarnessContext.for_rule_base, name)


def load_input(path: Path) -> Scenario:
    """One input file. `.toml`: a scenario. `.json`: told apart by its keys - `own_ship` is mvff's
    scenario JSON, `ownShip` a TrafficSituation (a trafficgen request file is refused)."""
    from harness.interop import situation_to_scenario

    suffix = path.suffix.lower()
    if suffix == ".toml":
        return load_scenario(path)
    if suffix != ".json":
        raise InputError(str(path), "<file>", INPUT_FORMS, path.suffix or "no suffix")
    data = parse_json(read_input_bytes(path, "a JSON scenario or TrafficSituation"), str(path))
    if is_scenario_json(data):
        return scenario_from_dict(data, str(path))
    if isinstance(data, dict) and "ownShip" not in data and "encounters" not in data:
        raise InputError(str(path), "<root>", f"{INPUT_FORMS}: an object with key own_ship or ownShip",
                         sorted(map(str, data))[:10])
    return situation_to_scenario(data, str(path))


def load_inputs(paths: list[str], navigator: str | None = None, *, warn=None) -> list[Scenario]:
    """Scenario TOML/JSON files and maritime-schema JSON situations, all validated before any
    run: every bad file is reported (InputErrors), not only the first."""
    warn = warn or (lambda text: print(f"mvff: warning: {text}", file=sys.stderr))
    scenarios: list[Scenario] = []
    errors: list[InputError] = []
    for name in paths:
        try:
            scenario = load_input(Path(name))
        except InputError as exc:
            errors.append(exc)
            continue
        if navigator is not None:
            scenario = scenario.with_navigator(navigator)
        scenarios.append(scenario)
    if not errors:
        ids = [s.id for s in scenarios]
        dup = sorted({i for i in ids if ids.count(i) > 1})
        if dup:
            where = ", ".join(p for p, s in zip(paths, scenarios) if s.id in dup)
            errors.append(InputError(where, "id", "distinct scenario ids", dup))
    raise_all(errors)
    for s in scenarios:
        for text in start_leg_warnings(s):
            warn(text)
    return scenarios


def add_oracles_option(parser) -> None:
    """`--oracles FILE`: the oracle profile that judges the runs (harness.oracles.config)."""
    parser.add_argument("--oracles", type=Path, metavar="FILE",
                        help="oracle profile TOML setting every threshold (default: the packaged "
                             "profile harness/data/oracles_default.toml)")
