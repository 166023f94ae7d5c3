#!/usr/bin/env python3
"""An out-of-process navigator for mvff, written against the protocol alone (no mvff import):
what a navigator in another language, or a bridge to an autonomy stack, implements.

Protocol: docs/navigator_protocol.md (version 1). One JSON object per line on stdin; one reply
per request on stdout; logs go to stderr, never to stdout.

The rule (the same as the in-process example plugin StarboardRule):
- a target is a risk while 0 < TCPA < tcpa_max_min and DCPA < dcpa_max_nm (defaults 10 min and
  1 nm), from the current positions and velocities over ground;
- while any target is a risk, steer the track heading plus turn_deg (30 deg) to starboard;
- otherwise steer the track heading: along the active leg, aiming at the point lookahead_nm
  (2 nm) ahead on the track line, so the ship returns to the track.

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


def track_heading_deg(leg: dict, lookahead_nm: float) -> float:
    """Line-of-sight heading: the leg's course, turned back towards the track line (cross track
    + = starboard of the line, so a positive offset turns to port)."""
    dn = leg["end"]["north_nm"] - leg["start"]["north_nm"]
    de = leg["end"]["east_nm"] - leg["start"]["east_nm"]
    return math.degrees(math.atan2(de, dn) - math.atan2(leg["cross_track_nm"], lookahead_nm))


def command(row: dict, p: dict) -> dict:
    risky = []
    for target in row["targets"]:
        found = cpa(row["own"], target)
        if found is not None and 0.0 < found[0] < p["tcpa_max_min"] and found[1] < p["dcpa_max_nm"]:
            risky.append(found)
    heading = track_heading_deg(row["leg"], p["lookahead_nm"])
    if risky:
        heading += p["turn_deg"]
    tcpa, dcpa = min(risky, key=lambda f: f[1]) if risky else (None, None)
    return {"row": row["row"], "heading_deg": heading % 360.0,
            "mode": "collision-avoidance" if risky else "track-keeping",
            "diagnostics": {"risk_targets": float(len(risky)), "risk_dcpa_nm": dcpa, "risk_tcpa_min": tcpa}}


def main() -> int:
    params: dict[int, dict] = {}
    for line in sys.stdin:
        msg = json.loads(line)
        kind = msg["type"]
        if kind == "hello":
            reply = {"type": "hello", "protocol": PROTOCOL, "name": NAME, "version": VERSION}
        elif kind == "reset":
            # Unknown keys are ignored: newer mvff versions may add fields (the versioning rule).
            params = {run["row"]: {**DEFAULTS, **run["params"]} for run in msg["runs"]}
            reply = {"type": "ready", "batch": msg["batch"]}
        elif kind == "step":
            reply = {"type": "command", "batch": msg["batch"], "step": msg["step"],
                     "commands": [command(row, params[row["row"]]) for row in msg["rows"]]}
        elif kind == "shutdown":
            return 0
        else:
            reply = {"type": "error", "message": f"unknown message type {kind!r}"}
        sys.stdout.write(json.dumps(reply) + "\n")
        sys.stdout.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
