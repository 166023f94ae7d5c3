"""mvff: the Modified Virtual Force Field navigator of Lee, Kwon & Joh (2004) and its simulator.

`from mvff import Scenario, load_scenario, simulate, ...` works as always, but importing the
package loads none of them: each name is imported on first use (PEP 562), so that
`import mvff.navigators.api` (a plugin's one import) does not load the simulator.
"""

from __future__ import annotations

import importlib
from typing import Any



# name -> the module that defines it
_LAZY = {
    "__version__": "mvff.version",
    "InputError": "mvff.errors",
    "NavigatorKind": "mvff.scenario",
    "Scenario": "mvff.scenario",
    "load_scenario": "mvff.scenario_io",
    "SimContext": "mvff.sim",
    "Trajectory": "mvff.sim",
    "simulate": "mvff.sim",
}

__all__ = ["InputError", "NavigatorKind", "Scenario", "SimContext", "Trajectory", "load_scenario", "simulate", "__version__"]


def __getattr__(name: str) -> Any:
    if name not in _LAZY:
        raise AttributeError(f"module 'mvff' has no attribute {name!r}")
    value = getattr(importlib.import_module(_LAZY[name]), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
