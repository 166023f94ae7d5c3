"""GuidanceMode: what produced a navigator's heading command, beside the navigator interface."""

from __future__ import annotations

from enum import IntEnum

__all__ = ["GuidanceMode"]


class GuidanceMode(IntEnum):
    """What produced psi_d at a step (stored as int8; names are written at the edges)."""

    TRACK_KEEPING = 0
    ESCAPE = 1
    COLLISION_AVOIDANCE = 2
    FINISHED = 3

    @property
    def label(self) -> str:
        return self.name.lower().replace("_", "-")
