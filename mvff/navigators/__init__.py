"""Navigators: the public interface (`mvff.navigators.api`) that built-in and plugin navigators
implement."""

from mvff.navigators.api import Command, Navigator, NavigatorParams, NoParams, Observation, StepResult

__all__ = ["Command", "Navigator", "NavigatorParams", "NoParams", "Observation", "StepResult"]
