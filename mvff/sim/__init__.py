"""The batch simulator and the trajectory it records."""

from mvff.sim.simulator import ScenarioBatch, SimContext, build_batch, group_for_batching, simulate
from mvff.sim.trajectory import GuidanceMode, Trajectory

__all__ = ["GuidanceMode", "ScenarioBatch", "SimContext", "Trajectory", "build_batch", "group_for_batching", "simulate"]
