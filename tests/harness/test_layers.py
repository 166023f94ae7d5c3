"""Layers run one way: library, then commands; the nightly below the report; storage below both."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

# module imported -> packages it must not pull in (checked in a fresh interpreter)
RULES = {
    "harness.storage": ("harness.nightly", "harness.report", "harness.commands", "harness.cli", "harness.campaign"),
    "harness.storage.store": ("harness.nightly", "harness.report", "harness.commands", "harness.cli"),
    "harness.nightly": ("harness.report", "harness.commands", "harness.cli"),
    "harness.report": ("harness.commands", "harness.cli"),
    "harness.campaign": ("harness.nightly", "harness.report", "harness.commands", "harness.cli"),
    "harness.inputs": ("harness.commands", "harness.cli"),
}


@pytest.mark.parametrize("module", sorted(RULES))
def test_a_layer_does_not_import_the_layers_above_it(module):
    code = ("import importlib, json, sys; importlib.import_module(%r); "
            "print(json.dumps(sorted(sys.modules)))" % module)
    loaded = json.loads(subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                       check=True).stdout)
    above = [m for m in loaded if any(m == p or m.startswith(p + ".") for p in RULES[module])]
    assert above == []
