"""Guidance (outer loop): route geometry, MVFF track keeping and collision avoidance, baselines."""

from mvff.guidance.navigators import (
    NAVIGATORS,
    GuidanceInputs,
    GuidanceOutput,
    MVFFNavigator,
    Navigator,
    NavigatorParams,
    TrackKeepingNavigator,
    VFFNavigator,
)

__all__ = [
    "NAVIGATORS",
    "GuidanceInputs",
    "GuidanceOutput",
    "MVFFNavigator",
    "Navigator",
    "NavigatorParams",
    "TrackKeepingNavigator",
    "VFFNavigator",
]
