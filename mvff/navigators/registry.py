"""Finding a navigator class by its spec string: the one way built-ins and plugins are loaded.

A spec is one of
- a registered name: an entry point of the group `mvff.navigators` (the built-ins are declared
  there in mvff's own pyproject.toml, exactly as a plugin package declares its navigators);
- `package.module:attr`: an importable module and a class in it;
- `path/to/file.py:attr`: a Python file (relative to the working directory) and a class in it.

Specs, never classes, cross process boundaries: a scenario carries its navigator's spec and each
worker process (local pool or Dask) resolves it here, so a worker runs what the caller named or
fails; it can never fall back to another navigator.

Resolution is memoised per process (`functools.lru_cache`): it depends only on the installed
packages and the named files, and re-importing a file for every scenario would be slow and would
give every scenario its own copy of the class.

An unknown or broken spec (no such entry point, module or file, an import error, a missing
attribute, something that is not a `Navigator` subclass, a `Params` that is not a
`NavigatorParams` model) raises `NavigatorLoadError`, an `InputError` (exit 2) whose message
lists the available navigators.
"""

from __future__ import annotations

import functools
import hashlib
import importlib
import importlib.util
import re
import sys
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

from mvff.errors import InputError
from mvff.navigators.api import Navigator, NavigatorParams

__all__ = ["ENTRY_POINT_GROUP", "NavigatorInfo", "check_spec_form", "is_registered", "NavigatorLoadError", "available_navigators",
           "builtin_names", "describe", "NavigatorIdentity", "navigator_identity", "params_errors", "params_hash", "resolve_navigator", "validate_params"]

ENTRY_POINT_GROUP = "mvff.navigators"
NAME_PATTERN = re.compile(r"^[a-z0-9][a-z0-9._-]{0,63}$")


class NavigatorLoadError(InputError):
    """A navigator spec that names nothing loadable (exit 2); the message lists what is available."""

    def __init__(self, spec: str, problem: str, field: str = "navigator"):
        self.spec = spec
        self.problem = problem
        self._args = (spec, problem, field)
        listing = ", ".join(entry_point_names()) or "none"
        super().__init__("navigator spec", field,
                         f"a registered navigator ({listing}), package.module:Class or path/to/file.py:Class "
                         f"naming a mvff.navigators.api.Navigator subclass; {problem}", spec)


    def __reduce__(self):
        # Raised in a worker process, it crosses back to the campaign by pickle.
        return (type(self), self._args)


@dataclass(frozen=True)
class NavigatorInfo:
    spec: str
    name: str
    version: str
    source: str     # where it comes from: the entry point's distribution and target, or the file


def _entry_points() -> dict[str, metadata.EntryPoint]:
    # Every scenario read checks its navigator's spec here; reading every installed package's
    # entry_points.txt took 2.3 ms a call (23 % of a 1,000-encounter campaign's CPU), so the
    # registry is read once per import path: a changed sys.path reads it again.
    return _entry_points_on(tuple(sys.path))


@functools.lru_cache(maxsize=8)
def _entry_points_on(path: tuple[str, ...]) -> dict[str, metadata.EntryPoint]:
    return {ep.name: ep for ep in metadata.entry_points(group=ENTRY_POINT_GROUP)}


def entry_point_names() -> tuple[str, ...]:
    return tuple(sorted(_entry_points()))


def builtin_names() -> tuple[str, ...]:
    """The navigators registered by mvff itself (its own entry points)."""
    return tuple(sorted(name for name, ep in _entry_points().items()
                        if ep.dist is not None and ep.dist.name == "mvff"))


def _check(spec: str, obj: object) -> type[Navigator]:
    if not (isinstance(obj, type) and issubclass(obj, Navigator)):
        raise NavigatorLoadError(spec, f"it names {obj!r}, which is not a Navigator subclass")
    if getattr(obj, "__abstractmethods__", None):
        raise NavigatorLoadError(spec, f"{obj.__name__} does not implement {sorted(obj.__abstractmethods__)}")
    name = getattr(obj, "name", None)
    if not isinstance(name, str) or not NAME_PATTERN.match(name):
        raise NavigatorLoadError(spec, f"{obj.__name__}.name must be a lower-case name matching "
                                       f"{NAME_PATTERN.pattern}, got {name!r}")
    if not isinstance(obj.version, str) or not obj.version:
        raise NavigatorLoadError(spec, f"{obj.__name__}.version must be a non-empty string, got {obj.version!r}")
    timeout = obj.step_timeout_s
    if timeout is not None and (isinstance(timeout, bool) or not isinstance(timeout, (int, float))
                                or not 0 < timeout < 1e6):
        raise NavigatorLoadError(spec, f"{obj.__name__}.step_timeout_s must be None or a number of seconds in "
                                       f"(0, 1e6), got {timeout!r}")
    params = obj.Params
    if not (isinstance(params, type) and issubclass(params, NavigatorParams)):
        raise NavigatorLoadError(spec, f"{obj.__name__}.Params must subclass mvff.navigators.api.NavigatorParams, "
                                       f"got {params!r}")
    try:
        # pydantic does not check defaults: validate them as if written in a scenario file.
        params.model_validate(params().model_dump())
    except Exception as exc:  # noqa: BLE001 (any failure of a plugin's model is the plugin's)
        raise NavigatorLoadError(spec, f"{obj.__name__}.Params() must work with its defaults: "
                                       f"{type(exc).__name__}: {exc}") from None
    return obj


def _attr(spec: str, module, attr: str, where: str) -> object:
    try:
        return getattr(module, attr)
    except AttributeError:
        raise NavigatorLoadError(spec, f"{where} has no attribute {attr!r}") from None


def _load_file(spec: str, path_text: str, attr: str) -> object:
    path = Path(path_text).resolve()
    if not path.is_file():
        raise NavigatorLoadError(spec, f"no file {path_text!r}")
    # A module name of its own per file, so two plugin files never replace each other's classes;
    # registered in sys.modules before running it (dataclasses and pydantic look it up there).
    module_name = "mvff_plugin_" + hashlib.sha256(str(path).encode()).hexdigest()[:12] + "_" + re.sub(
        r"\W", "_", path.stem)
    module = sys.modules.get(module_name)
    if module is None:
        loader_spec = importlib.util.spec_from_file_location(module_name, path)
        if loader_spec is None or loader_spec.loader is None:
            raise NavigatorLoadError(spec, f"{path_text!r} cannot be loaded as a Python module")
        module = importlib.util.module_from_spec(loader_spec)
        sys.modules[module_name] = module
        try:
            loader_spec.loader.exec_module(module)
        except Exception as exc:  # noqa: BLE001 (a broken plugin is bad input, not a crash of mvff)
            del sys.modules[module_name]
            raise NavigatorLoadError(spec, f"importing {path_text!r} failed: {type(exc).__name__}: {exc}") from None
    return _attr(spec, module, attr, repr(path_text))


def _load_module(spec: str, module_name: str, attr: str) -> object:
    try:
        module = importlib.import_module(module_name)
    except Exception as exc:  # noqa: BLE001
        raise NavigatorLoadError(spec, f"importing {module_name!r} failed: {type(exc).__name__}: {exc}") from None
    return _attr(spec, module, attr, f"module {module_name!r}")


def is_registered(spec: str) -> bool:
    """Whether spec is a registered name (an entry point): looked up in the installed packages'
    metadata, nothing imported."""
    return isinstance(spec, str) and ":" not in spec and spec in _entry_points()


def check_spec_form(spec: str) -> None:
    """NavigatorLoadError unless spec has the form of a spec (a registered name, TARGET:Class).
    Imports nothing: a scenario file's navigator is checked this way while the file is read,
    and loaded only when a run is built (`resolve_navigator`), after the caller allowed it."""
    if not isinstance(spec, str) or not spec.strip():
        raise NavigatorLoadError(str(spec), "the spec is empty")
    if ":" not in spec:
        if spec not in _entry_points():
            raise NavigatorLoadError(spec, f"no navigator is registered as {spec!r}")
        return
    target, _, attr = spec.rpartition(":")
    if not target or not attr.isidentifier():
        raise NavigatorLoadError(spec, "expected TARGET:Class with a Python identifier after the colon")


@functools.lru_cache(maxsize=None)
def resolve_navigator(spec: str) -> type[Navigator]:
    """The Navigator class a spec names (see the module docstring), or NavigatorLoadError."""
    check_spec_form(spec)
    if ":" not in spec:
        ep = _entry_points()[spec]
        try:
            obj = ep.load()
        except Exception as exc:  # noqa: BLE001
            raise NavigatorLoadError(spec, f"loading entry point {ep.value!r} failed: {type(exc).__name__}: {exc}") from None
        return _check(spec, obj)
    target, _, attr = spec.rpartition(":")
    if target.endswith(".py") or "/" in target or "\\" in target:
        return _check(spec, _load_file(spec, target, attr))
    return _check(spec, _load_module(spec, target, attr))


def describe(spec: str) -> NavigatorInfo:
    cls = resolve_navigator(spec)
    ep = _entry_points().get(spec) if ":" not in spec else None
    if ep is not None:
        dist = f"{ep.dist.name} {ep.dist.version}" if ep.dist is not None else "?"
        source = f"entry point ({dist}): {ep.value}"
    else:
        source = f"{'file' if spec.rpartition(':')[0].endswith('.py') else 'module'} {spec}"
    return NavigatorInfo(spec=spec, name=cls.name, version=cls.version, source=source)


def available_navigators() -> list[NavigatorInfo | NavigatorLoadError]:
    """Every registered entry point, described, or the error that loading it gives."""
    out: list[NavigatorInfo | NavigatorLoadError] = []
    for name in entry_point_names():
        try:
            out.append(describe(name))
        except NavigatorLoadError as exc:
            out.append(exc)
    return out


def validate_params(navigator: type[Navigator], params: dict) -> NavigatorParams:
    """A navigator's `Params` from a scenario's params table (strict: no type conversion)."""
    return navigator.Params.model_validate(params, strict=True)


def params_errors(navigator: type[Navigator], params: dict) -> list[tuple[str, str]]:
    """(field, problem) for each error of a params table against the navigator's `Params`."""
    from pydantic import ValidationError

    try:
        validate_params(navigator, params)
    except ValidationError as exc:
        out = []
        for err in exc.errors(include_url=False):
            field = ".".join(str(p) for p in err["loc"]) or "<params>"
            if err["type"] == "extra_forbidden":
                known = sorted(navigator.Params.model_fields)
                out.append((field, f"unknown key (expected one of {known or 'no keys'})"))
            else:
                out.append((field, f"{err['msg']} (got {err.get('input')!r})"))
        return out
    return []


def params_hash(navigator: type[Navigator], params: NavigatorParams) -> str:
    """12 hex of the SHA-256 of the validated params (defaults filled in), canonical JSON."""
    import json

    text = json.dumps(params.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(f"{navigator.name}:{text}".encode()).hexdigest()[:12]


@dataclass(frozen=True)
class NavigatorIdentity:
    """Who steered a run: part of its run id and stored with it."""

    spec: str
    name: str
    version: str
    params_hash: str

    @property
    def key(self) -> str:
        return f"{self.name}@{self.version}#{self.params_hash}"


@functools.lru_cache(maxsize=4096)
def _identity(spec: str, params_json: str) -> NavigatorIdentity:
    import json

    cls = resolve_navigator(spec)
    params = validate_params(cls, json.loads(params_json))
    return NavigatorIdentity(spec, cls.name, cls.version, params_hash(cls, params))


def navigator_identity(spec: str, params: dict) -> NavigatorIdentity:
    """The identity of navigator `spec` with a scenario's params table."""
    import json

    return _identity(spec, json.dumps(params, sort_keys=True))
