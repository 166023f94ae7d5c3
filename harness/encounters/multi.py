"""The target types of a multi-target encounter, made keepable together.

Rules 13-17 are written for two vessels. When one target makes own ship stand on (Rule 17(a)(i):
keep course and speed, from the moment risk of collision exists until the in-extremis point)
and another obliges it to act (give way, Rules 14-16; or keep clear of a static danger, Rules 2
and 8), the two obligations overlap in time whenever the action for the one and its return to
the route fall inside the other's stand-on window. With the generator's TCPAs (12-30 min, every
target's risk window opening 12 min before its CPA, a readily apparent alteration begun by TCPA
6 min and held until the target is past and clear) they always do, and then Rule 17 and Rule 16
cannot both be kept: no manoeuvre passes both oracles, and the encounter says nothing about a
navigator. The witness search found exactly that in the ci campaign (docs/witness.md).

Two stand-on targets conflict the same way once neither gives way (the generator's targets keep
course and speed): Rule 17(a)(ii) and (b) then oblige own ship to act for the first from its
in-extremis point, and that action and its return fall inside the second's stand-on window
unless their CPAs lie far apart. The witness search found those too (generator version 2 kept
all-stand-on encounters: 8 of the first 34 multi-target encounters without a witness in the
nightly sample).

So every stand-on target of a drawn multi-target encounter is drawn as its give-way mirror
(crossing-stand-on -> crossing-give-way, overtaking-stand-on -> overtaking-give-way): the same
number of targets and the same other draws, and every obligation points the same way (act
early and substantially, to starboard where the rules say so). A single-target encounter keeps
its stand-on type: standing on against one target is Rule 17 itself.
"""

from __future__ import annotations

from collections.abc import Sequence

from harness.encounters.types import EncounterType

__all__ = ["STAND_ON_MIRROR", "keepable_multi_types"]

# A stand-on type -> the give-way type of the same geometry family (crossing, overtaking).
STAND_ON_MIRROR: dict[EncounterType, EncounterType] = {
    EncounterType.CROSSING_STAND_ON: EncounterType.CROSSING_GIVE_WAY,
    EncounterType.OVERTAKING_STAND_ON: EncounterType.OVERTAKING_GIVE_WAY,
}


def keepable_multi_types(types: Sequence[EncounterType]) -> tuple[EncounterType, ...]:
    """The drawn types of a multi-target encounter with every stand-on type replaced by its
    give-way mirror (see the module doc); a single target is never changed."""
    out = tuple(types)
    if len(out) < 2:
        return out
    return tuple(STAND_ON_MIRROR.get(t, t) for t in out)
