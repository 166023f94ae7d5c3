"""Layers run one way, in mvff/ and harness/: a module imports its own layer and the layers below.

`LAYERS` is the one statement of the allowed layers, bottom first. A module belongs to the layer
of the longest prefix that names it (`mvff.navigators` names the package alone when a longer
prefix, `mvff.navigators.api`, is listed too). The check reads the source (AST), so it counts
every import: module level, function-local and under `if TYPE_CHECKING:`. A second check, in a
fresh interpreter, counts what importing a few entry modules actually loads.
"""

from __future__ import annotations

import ast
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

# Bottom first. Within a layer imports go either way; across layers only downwards.
LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("foundations", ("mvff.units", "mvff.errors", "mvff.strict", "mvff.version")),
    ("navigator interface", ("mvff.navigators.api", "mvff.navigators.modes", "=mvff.navigators")),
    ("models and algorithms", ("mvff.fuzzy", "mvff.ships", "mvff.control", "mvff.guidance")),
    ("scenario model", ("mvff.scenario",)),
    ("navigators", ("mvff.navigators",)),
    ("scenario files", ("mvff.scenario_io", "mvff.start_leg")),
    ("world", ("mvff.world",)),
    ("simulator", ("mvff.sim",)),
    ("mvff package", ("=mvff",)),
    ("harness foundations", ("=harness", "harness.data", "harness.trajectory_geometry", "harness.atomic_files",
                             "harness.stamps",
                             "harness.degenerate", "harness.resources", "harness.verdicts")),
    ("judging", ("harness.encounters", "harness.oracles", "harness.metrics", "harness.plots", "harness.severity")),
    ("pipeline", ("harness.pipeline",)),
    ("storage, paper, regressions", ("harness.storage", "harness.paper", "harness.regressions")),
    ("campaign, tracks", ("harness.campaign", "harness.tracks")),
    ("ais, interop, witness, search", ("harness.ais", "harness.interop", "harness.witness", "harness.search")),
    ("inputs", ("harness.inputs",)),
    ("api, nightly", ("harness.api", "harness.nightly")),
    ("report", ("harness.report",)),
    ("commands", ("harness.commands",)),
    ("cli, experiments", ("harness.cli", "harness.experiments")),
    ("packaged examples", ("harness.examples",)),   # the users' code `mvff examples` copies out
)
PACKAGES = ("mvff", "harness")


def layer_of(module: str) -> int | None:
    """Index in LAYERS of the longest prefix naming module ('=name': that module alone)."""
    best, best_len = None, -1
    for index, (_, prefixes) in enumerate(LAYERS):
        for prefix in prefixes:
            exact = prefix.startswith("=")
            name = prefix.lstrip("=")
            hit = module == name or (not exact and module.startswith(name + "."))
            if hit and len(name) > best_len:
                best, best_len = index, len(name)
    return best


def module_name(root: Path, path: Path) -> str:
    parts = list(path.relative_to(root).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports_of(module: str, path: Path, known: set[str]) -> list[tuple[int, str]]:
    """(line, module) of every mvff/harness import in the file, wherever it stands."""
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([node.module] if node.module else []))
            # `from pkg import sub` imports the module pkg.sub when there is one
            subs = [f"{base}.{a.name}" for a in node.names if f"{base}.{a.name}" in known]
            found += [(node.lineno, name) for name in subs] or [(node.lineno, base)]
    return [(line, name) for line, name in found if name.split(".")[0] in PACKAGES]


def layer_violations(root: Path) -> list[str]:
    """Every import from a layer to one above it, and every module no layer names."""
    files = {module_name(root, p): p for pkg in PACKAGES for p in sorted((root / pkg).rglob("*.py"))}
    problems = []
    for module, path in files.items():
        own = layer_of(module)
        if own is None:
            problems.append(f"{module}: in no layer (add it to LAYERS)")
            continue
        for line, target in imports_of(module, path, set(files)):
            to = layer_of(target)
            if to is not None and to > own:
                problems.append(f"{path.relative_to(root)}:{line}: {module} ({LAYERS[own][0]}) imports "
                                f"{target} ({LAYERS[to][0]}), a layer above it")
    return problems


def test_every_import_in_mvff_and_harness_runs_down_the_layers():
    assert layer_violations(ROOT) == []


@pytest.fixture
def tree_copy(tmp_path):
    for pkg in PACKAGES:
        shutil.copytree(ROOT / pkg, tmp_path / pkg, ignore=shutil.ignore_patterns("__pycache__", "data"))
    return tmp_path


@pytest.mark.parametrize("planted", [
    "from mvff.sim.simulator import simulate\n",                                    # module level
    "def _resolve():\n    from mvff.navigators.registry import resolve_navigator\n",  # function-local
    "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from mvff.sim import SimContext\n",
], ids=["module-level", "function-local", "type-checking"])
def test_a_planted_upward_import_fails_the_check(tree_copy, planted):
    api = tree_copy / "mvff" / "navigators" / "api.py"
    api.write_text(api.read_text(encoding="utf-8") + "\n" + planted, encoding="utf-8")
    problems = layer_violations(tree_copy)
    assert len(problems) == 1
    assert "mvff.navigators.api (navigator interface) imports" in problems[0]


def test_a_module_in_no_layer_fails_the_check(tree_copy):
    (tree_copy / "harness" / "newcomer.py").write_text("X = 1\n", encoding="utf-8")
    assert layer_violations(tree_copy) == ["harness.newcomer: in no layer (add it to LAYERS)"]


def test_the_longest_prefix_decides():
    names = {i: name for i, (name, _) in enumerate(LAYERS)}
    assert names[layer_of("mvff.navigators")] == "navigator interface"
    assert names[layer_of("mvff.navigators.registry")] == "navigators"
    assert names[layer_of("mvff.scenario")] == "scenario model"
    assert names[layer_of("mvff.scenario_io")] == "scenario files"
    assert layer_of("mvffx") is None


def loaded_by(module: str) -> list[str]:
    code = ("import importlib, json, sys; importlib.import_module(%r); "
            "print(json.dumps(sorted(sys.modules)))" % module)
    return json.loads(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                     check=True).stdout)


def test_the_navigator_interface_loads_at_most_five_mvff_modules():
    # A plugin's one import must not pull in the scenario model or the simulator.
    loaded = [m for m in loaded_by("mvff.navigators.api") if m.split(".")[0] == "mvff"]
    assert len(loaded) <= 5, loaded
    assert not any(m.startswith(("mvff.sim", "mvff.scenario", "mvff.guidance")) for m in loaded)


def test_importing_mvff_loads_nothing_heavy():
    loaded = [m for m in loaded_by("mvff") if m.split(".")[0] == "mvff"]
    assert loaded == ["mvff"]


# module imported -> packages it must not pull in at run time (a fresh interpreter)
LOADED_RULES = {
    "harness.storage": ("harness.nightly", "harness.report", "harness.commands", "harness.cli", "harness.campaign"),
    "harness.storage.store": ("harness.nightly", "harness.report", "harness.commands", "harness.cli"),
    "harness.nightly": ("harness.report", "harness.commands", "harness.cli"),
    "harness.report": ("harness.commands", "harness.cli"),
    "harness.campaign": ("harness.nightly", "harness.report", "harness.commands", "harness.cli"),
    "harness.inputs": ("harness.commands", "harness.cli"),
    "mvff.scenario": ("mvff.navigators", "mvff.sim", "mvff.world"),
}


@pytest.mark.parametrize("module", sorted(LOADED_RULES))
def test_a_layer_does_not_load_the_layers_above_it(module):
    loaded = loaded_by(module)
    above = [m for m in loaded if any(m == p or m.startswith(p + ".") for p in LOADED_RULES[module])]
    assert above == []
