"""mvff: the Modified Virtual Force Field navigator of Lee, Kwon & Joh (2004) and its simulator."""

from mvff.errors import InputError
from mvff.scenario import NavigatorKind, Scenario
from mvff.scenario_io import load_scenario
from mvff.sim import SimContext, Trajectory, simulate

__version__ = "0.1.0"

__all__ = ["InputError", "NavigatorKind", "Scenario", "SimContext", "Trajectory", "load_scenario", "simulate", "__version__"]
