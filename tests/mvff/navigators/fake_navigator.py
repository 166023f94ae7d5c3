"""A scripted navigator process for the protocol tests: `fake_navigator.py BEHAVIOUR [N]`.

It speaks protocol 1 correctly (heading = own heading + 1 deg + row, a speed for odd rows, a
diagnostic) until step N (default 0), where BEHAVIOUR happens. Environment: FAKE_PID_FILE gets
its pid (and a grandchild's with `grandchild`), FAKE_RECORD gets every line it receives.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time

behaviour = sys.argv[1]
at_step = int(sys.argv[2]) if len(sys.argv) > 2 else 0
record = os.environ.get("FAKE_RECORD")
pids = [os.getpid()]
if behaviour == "grandchild":
    pids.append(subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)"]).pid)
if os.environ.get("FAKE_PID_FILE"):
    with open(os.environ["FAKE_PID_FILE"], "w") as f:
        f.write(" ".join(map(str, pids)))


def send(obj) -> None:
    sys.stdout.write((obj if isinstance(obj, str) else json.dumps(obj)) + "\n")
    sys.stdout.flush()


def commands(msg):
    out = []
    for row in msg["rows"]:
        cmd = {"row": row["row"], "heading_deg": row["own"]["heading_deg"] + 1.0 + row["row"],
               "diagnostics": {"targets": float(len(row["targets"]))}}
        if row["row"] % 2:
            cmd["speed_kn"] = 5.0 + row["t_min"]
            cmd["mode"] = "collision-avoidance"
        out.append(cmd)
    return out


for line in sys.stdin:
    if record:
        with open(record, "a") as f:
            f.write(line)
    msg = json.loads(line)
    kind = msg["type"]
    if kind == "hello":
        if behaviour == "hang-at-hello":
            time.sleep(600)
        reply = {"type": "hello", "protocol": 2 if behaviour == "bad-protocol" else msg["protocol"],
                 "name": "someone-else" if behaviour == "bad-name" else msg["navigator"],
                 "version": msg["navigator_version"]}
        if behaviour == "junk-before-hello":
            send("starting up...")
        send(reply)
        continue
    if kind == "reset":
        send({"type": "ready", "batch": msg["batch"]})
        continue
    if kind == "shutdown":
        if behaviour == "ignore-shutdown":
            time.sleep(600)
        sys.exit(0)
    step = msg["step"]
    reply = {"type": "command", "batch": msg["batch"], "step": step, "commands": commands(msg)}
    if step == at_step:
        if behaviour == "crash":
            sys.stderr.write("fake navigator: segmentation fault (pretend)\n")
            sys.exit(3)
        if behaviour == "hang":
            time.sleep(600)
        if behaviour == "malformed":
            send('{"type": "command", "batch": 0, ')
            continue
        if behaviour == "not-an-object":
            send("[1, 2]")
            continue
        if behaviour == "nan":
            send(json.dumps(reply).replace('"heading_deg": ', '"heading_deg": NaN, "x": ', 1))
            continue
        if behaviour == "duplicate-key":
            send(json.dumps(reply)[:-1] + ', "step": %d}' % step)
            continue
        if behaviour == "wrong-rows":
            reply["commands"] = reply["commands"][:-1]
        if behaviour == "swapped-rows":
            reply["commands"] = reply["commands"][::-1]
        if behaviour == "stale-step":
            reply["step"] = step - 1
        if behaviour == "ready-instead":
            reply = {"type": "ready", "batch": msg["batch"]}
        if behaviour == "error":
            reply = {"type": "error", "message": "lost the radar picture"}
        if behaviour == "string-heading":
            reply["commands"][0]["heading_deg"] = "90"
        if behaviour == "extra-key":
            reply["commands"][0]["rudder_deg"] = 5.0
        if behaviour == "too-fast":
            reply["commands"][0]["speed_kn"] = 99.0
        if behaviour == "unknown-mode":
            reply["commands"][0]["mode"] = "panic"
        if behaviour == "bad-diagnostic-name":
            reply["commands"][0]["diagnostics"] = {"Bad Name": 1.0}
    send(reply)
