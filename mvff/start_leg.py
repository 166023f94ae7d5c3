"""Start-leg warnings: an own ship that starts far from its first leg, before waypoint 1."""

from __future__ import annotations

import math

from mvff.scenario import START_OFF_LEG_WARN_NM, OwnShipSpec, Scenario

__all__ = ["start_leg_warnings", "start_on_first_leg"]


def start_on_first_leg(own: OwnShipSpec) -> tuple[float, float, float] | None:
    """(distance of the start from the first leg's line, its progress along the leg from
    waypoint 1, the leg's length), nm; None for a route of one waypoint. A zero-length first leg
    has no line: the distance is then to waypoint 1 and the progress 0."""
    wps = own.waypoints
    if len(wps) < 2:
        return None
    dn, de = own.north_nm - wps[0].north_nm, own.east_nm - wps[0].east_nm
    leg_n, leg_e = wps[1].north_nm - wps[0].north_nm, wps[1].east_nm - wps[0].east_nm
    length = math.hypot(leg_n, leg_e)
    if length == 0.0:
        return math.hypot(dn, de), 0.0, 0.0
    return abs(leg_n * de - leg_e * dn) / length, (dn * leg_n + de * leg_e) / length, length


def start_leg_warnings(scenario: Scenario) -> list[str]:
    """Warnings for an own ship that starts far from its first leg (waypoint 1 -> 2) at a point
    whose nearest point on the leg's line lies BEFORE waypoint 1: it then turns to join the
    backward extension of the leg, which surprises users who read waypoint 1 as the first goal.
    (A start beside the leg, as in the paper's Simulation A, is a deliberate off-track start.)"""
    placed = start_on_first_leg(scenario.own_ship)
    if placed is None or placed[2] == 0.0:
        return []
    off, along, _ = placed
    if off <= START_OFF_LEG_WARN_NM or along >= 0.0:
        return []
    return [f"{scenario.id}: own ship starts {off:.2f} nm off its first leg (waypoint 1 -> 2), "
            f"{-along:.2f} nm before waypoint 1; the first waypoint is the START of the first leg, so "
            f"the ship first turns to join the leg's extension behind waypoint 1. Put the start on the "
            f"leg, or make the start the first waypoint."]
