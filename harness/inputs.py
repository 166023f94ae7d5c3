"""Scenario inputs as the commands and the nightly read them: scenario TOML, mvff's scenario
JSON and maritime-schema TrafficSituation JSON, every file validated before anything runs."""

from __future__ import annotations

import sys
from dataclasses import dataclass
from pathlib import Path

from mvff.errors import RULE_BROKEN, InputError, parse_json, raise_all, read_input_bytes
from mvff.scenario import Scenario
from mvff.scenario_io import is_scenario_json, load_scenario, scenario_from_dict
from mvff.start_leg import start_leg_warnings

__all__ = ["INPUT_FORMS", "PluginPolicy", "expand_folders", "load_input", "load_inputs", "load_inputs_with_files",
           "plugin_errors"]

INPUT_FORMS = ("a .toml scenario, a .json scenario (mvff's own form, as stored in the runs table's "
               "scenario_json) or a .json maritime-schema TrafficSituation")


@dataclass(frozen=True)
class PluginPolicy:
    """Which unregistered navigator specs (module:Class, file.py:Class: code mvff would import)
    the scenario files may name: those in `specs` (`--allow-plugin SPEC`, and the command
    line's own `--navigator`), or any with `trust_files` (`--trust-files`)."""

    specs: frozenset[str] = frozenset()
    trust_files: bool = False

    def allows(self, spec: str) -> bool:
        return self.trust_files or spec in self.specs

    def allowing(self, spec: str) -> "PluginPolicy":
        return PluginPolicy(self.specs | {spec}, self.trust_files)


def load_input(path: Path, warn=None) -> Scenario:
    """One input file. `.toml`: a scenario. `.json`: told apart by its keys - `own_ship` is mvff's
    scenario JSON, `ownShip` a TrafficSituation (a trafficgen request file is refused).
    warn: receives the situation reader's warnings (keys accepted but not used)."""
    from harness.interop import situation_to_scenario

    if not path.exists() and not path.is_symlink():
        raise InputError(str(path), "<file>", INPUT_FORMS, "no such file or directory (it does not exist)")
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
    return situation_to_scenario(data, str(path), warn=warn)


def expand_folders(paths) -> tuple[list[str], list[InputError]]:
    """Files named, and a folder's `*.toml` scenario files in name order (JSON scenarios and
    situations are named as files: a folder may hold `.expected.json` sidecars). A folder
    without scenario files is an error, never nothing to run."""
    files: list[str] = []
    errors: list[InputError] = []
    for raw in paths:
        path = Path(raw)
        if path.is_dir():
            found = sorted(path.glob("*.toml"))
            if not found:
                errors.append(InputError(str(path), "<folder>", "a folder holding scenario .toml files", "none"))
            files.extend(str(f) for f in found)
        else:
            files.append(str(path))  # a missing or wrong file is reported by the loader
    return files, errors


def _navigator_fields(scenario: Scenario):
    """(field, NavigatorSpec) of every navigator a scenario names: the own ship's and those of
    its navigating targets."""
    yield "own_ship.navigator", scenario.own_ship.navigator
    for i, ob in enumerate(scenario.obstacles):
        if ob.navigator is not None:
            yield f"obstacles.{i}.navigator", ob.navigator


def plugin_errors(scenario: Scenario, source: str, allowed: PluginPolicy) -> list[InputError]:
    """The errors of the navigators a scenario file names: a spec that is not registered (code
    to import) is refused unless `allowed` trusts it; one that is allowed is loaded here and
    its params checked (validation of the file itself imported nothing)."""
    from mvff.navigators.registry import NavigatorLoadError, is_registered, params_errors, resolve_navigator

    errors: list[InputError] = []
    for field, nav in _navigator_fields(scenario):
        spec = nav.kind
        if is_registered(spec):
            continue
        if not allowed.allows(spec):
            errors.append(InputError(source, f"{field}.kind", "a registered navigator (`mvff navigators` lists "
                                     "them): a scenario file does not choose code to run; to run this one, allow "
                                     "it with --allow-plugin SPEC (or trust every file's with --trust-files)", spec))
            continue
        try:
            cls = resolve_navigator(spec)
        except NavigatorLoadError as exc:
            errors.append(InputError(source, f"{field}.kind", exc.expected, spec))
            continue
        errors.extend(InputError(source, f"{field}.params.{f}", f"the params of navigator {cls.name!r}: {m}",
                                 RULE_BROKEN) for f, m in params_errors(cls, nav.params))
    return errors


def load_inputs(paths: list[str], navigator: str | None = None, *, warn=None,
                plugins: PluginPolicy | None = None) -> list[Scenario]:
    """Scenario TOML/JSON files (and folders of TOML files, `expand_folders`) and maritime-schema
    JSON situations, all validated before any run: every bad file is reported (InputErrors), not
    only the first, together with a bad `navigator` (the command line's choice, which may name a
    plugin). The navigators the files name must be registered ones unless `plugins` allows them
    (PluginPolicy)."""
    return [s for _, s in load_inputs_with_files(paths, navigator, warn=warn, plugins=plugins)]


def load_inputs_with_files(paths: list[str], navigator: str | None = None, *, warn=None,
                           plugins: PluginPolicy | None = None) -> list[tuple[str, Scenario]]:
    """`load_inputs`, each scenario with the file it was read from (folders expanded)."""
    from mvff.navigators.registry import NavigatorLoadError, resolve_navigator

    warn = warn or (lambda text: print(f"mvff: warning: {text}", file=sys.stderr))
    plugins = plugins or PluginPolicy()
    paths, errors = expand_folders(paths)
    scenarios: list[Scenario] = []
    if navigator is not None:
        try:
            resolve_navigator(navigator)
            plugins = plugins.allowing(navigator)
        except NavigatorLoadError as exc:
            errors.append(exc)
            navigator = None
    for name in paths:
        try:
            scenario = load_input(Path(name), warn)
        except InputError as exc:
            errors.append(exc)
            continue
        if navigator is not None:
            scenario = scenario.with_navigator(navigator)
        file_errors = plugin_errors(scenario, name, plugins)
        if file_errors:
            errors.extend(file_errors)
            continue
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
    return list(zip(paths, scenarios))
