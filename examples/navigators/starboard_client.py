#!/usr/bin/env python3
"""An out-of-process navigator for mvff, written against the protocol alone (no mvff import):
what a navigator in another language, or a bridge to an autonomy stack, implements.

Protocol: docs/navigator_protocol.md (version 1). One JSON object per line on stdin; one reply
per request on stdout; logs go to stderr, never to stdout.

The rule (the same as the in-process example plugin
examples/navigators/starboard_rule.py:StarboardRule):
- a target is a risk while 0 < TCPA < tcpa_max_min and DCPA < dcpa_max_nm (defaults 10 min and
  1 nm), from the current positions and velocities over ground;
- when no turn is held and a target is a risk, a turn is started for the risky target with the
  nearest CPA in time, and held until that target's CPA has passed (TCPA <= 0, or the two no
  longer close): the turn opens the DCPA past 1 nm at once, so without holding it the rule
  would turn back and forth at the threshold;
- while a turn is held, steer the leg's course plus turn_deg (30 deg) to starboard; otherwise
  steer back to the track by line of sight, at a point lookahead_nm (2 nm) ahead on the leg.

The held target is per run (per row), and starts afresh with every reset.

Run by mvff through examples/navigators/starboard_process.py:StarboardProcess.
"""

from __future__ import annotations

import json
import math
import sys

NAME = "starboard-rule-client"
VERSION = "1"
PROTOCOL = 1
DEFAULTS = {"turn_deg": 30.0, "tcpa_max_min": 10.0, "dcpa_max_nm": 1.0, "lookahead_nm": 2.0}


def velocity(course_deg: float, speed_kn: float) -> tuple[float, float]:
    """(north, east) in nm/min from a compass course and knots."""
    c = math.radians(course_deg)
    v = speed_kn / 60.0
    return v * math.cos(c), v * math.sin(c)


def cpa(own: dict, target: dict) -> tuple[float, float] | None:
    """(TCPA min, DCPA nm) of a target, or None when own ship and target do not close."""
    vo_n, vo_e = velocity(own["course_deg"], own["speed_kn"])
    vt_n, vt_e = velocity(target["course_deg"], target["speed_kn"])
    rn, re = target["north_nm"] - own["north_nm"], target["east_nm"] - own["east_nm"]
    vn, ve = vt_n - vo_n, vt_e - vo_e
    vv = vn * vn + ve * ve
    if vv <= 1e-12:
        return None
    tcpa = -(rn * vn + re * ve) / vv
    return tcpa, math.hypot(rn + vn * tcpa, re + ve * tcpa)


def leg_course_deg(leg: dict) -> float:
    dn = leg["end"]["north_nm"] - leg["start"]["north_nm"]
    de = leg["end"]["east_nm"] - leg["start"]["east_nm"]
    return math.degrees(math.atan2(de, dn))


def command(row: dict, p: dict, held: dict) -> dict:
    """The command of one row; `held` maps rows to the id of the target their turn is held for."""
    targets = row["targets"]
    found = [cpa(row["own"], t) for t in targets]
    ids = [t["id"] for t in targets]
    hold = held.get(row["row"])
    if hold is not None:
        j = ids.index(hold) if hold in ids else None
        if j is None or found[j] is None or not found[j][0] > 0.0:
            hold = None  # its CPA has passed
    if hold is None:
        risky = [j for j, f in enumerate(found)
                 if f is not None and 0.0 < f[0] < p["tcpa_max_min"] and f[1] < p["dcpa_max_nm"]]
        if risky:
            hold = ids[min(risky, key=lambda j: found[j][0])]
    held[row["row"]] = hold
    course = leg_course_deg(row["leg"])
    if hold is not None:
        heading = course + p["turn_deg"]
    else:
        # Back to the track: cross track + = starboard of the line, so a positive one turns to port.
        heading = course - math.degrees(math.atan2(row["leg"]["cross_track_nm"], p["lookahead_nm"]))
    return {"row": row["row"], "heading_deg": heading % 360.0,
            "mode": "collision-avoidance" if hold is not None else "track-keeping",
            "diagnostics": {"held_target_slot": float(ids.index(hold)) if hold is not None else -1.0}}


def main() -> int:
    params: dict[int, dict] = {}
    held: dict[int, str | None] = {}
    for line in sys.stdin:
        msg = json.loads(line)
        kind = msg["type"]
        if kind == "hello":
            reply = {"type": "hello", "protocol": PROTOCOL, "name": NAME, "version": VERSION}
        elif kind == "reset":
            # Unknown keys are ignored: newer mvff versions may add fields (the versioning rule).
            params = {run["row"]: {**DEFAULTS, **run["params"]} for run in msg["runs"]}
            held = {}
            reply = {"type": "ready", "batch": msg["batch"]}
        elif kind == "step":
            reply = {"type": "command", "batch": msg["batch"], "step": msg["step"],
                     "commands": [command(row, params[row["row"]], held) for row in msg["rows"]]}
        elif kind == "shutdown":
            return 0
        else:
            reply = {"type": "error", "message": f"unknown message type {kind!r}"}
        sys.stdout.write(json.dumps(reply) + "\n")
        sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
