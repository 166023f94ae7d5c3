import numpy as np

from mvff.navigators.api import Command, Navigator, Observation, StepResult


class KeepHeading(Navigator):
    """Steers along the active route leg and ignores every target (a plugin in ten lines)."""

    name = "keep-heading"
    version = "1"

    def step(self, obs: Observation, state) -> StepResult:
        north, east = obs.leg.direction[:, 0], obs.leg.direction[:, 1]
        return StepResult(Command(heading_rad=np.arctan2(east, north)))   # compass: 0 north, + starboard
