"""The cost of a recording in a campaign, then and now: the code issue 23 measured beside this one,
recording the same runs.

Issue 23 measured "about 0.22 CPU s per recording" with `benchmarks.campaign_stages`: the CPU
inside the campaign's calls of the MCAP writer, per call, then one call a recording (now one
call a batch, so recordings are counted as the files written). `benchmarks.recording_cost` compares
writers in one process on one batch, with a reconstruction of that writer as "today"; this
benchmark runs the code itself. It checks out THEN (default: 032dcf7, main when the issue was
filed, the last commit before its work) in a temporary git worktree and runs, on the same
Python and packages, in both trees in turn:

    mvff campaign --profile ci --count N --seed S --workers 1 --navigator mvff --mcap all --out DIR

now under `campaign_stages`, then under `benchmarks.then_same_steps`. The earlier generator made
other scenarios under the same ids (longer routes), so there the earlier campaign simulates,
judges and records the present campaign's scenarios (read from its first round's recordings),
and each call of its writer is timed. `--mcap all` records every run, each tree in its own format
(THEN: 2, whole tracks re-sent; now: 4). Before the figures, every earlier recording of a present
scenario is checked to show what the present recording of it shows (`recording_state`, as
`recording_cost` checks its writers). Printed: per tree and round, the CPU seconds inside the
writer's calls, the recordings, the steps they show, CPU ms per recording and per 1,000 steps,
KiB per recording, and THEN / now. The earlier tree's recordings of scenarios the present
generator does not make are left out; the present side counts all of its recordings (its
writer takes a batch a call, so they cannot be told apart). Run:

    python -m benchmarks.recording_then_now [--then COMMIT] [--count 500] [--seed 21] [--rounds 2]
                                            [--write docs/recordings.md]

It needs this checkout's git history (a shallow clone lacks THEN: exit 2, saying so).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

from benchmarks.trees import ROOT, print_or_write_block, resolve, then_tree

__all__ = ["END", "START", "THEN", "main", "measure", "render"]

THEN = "032dcf7"
WARM_COUNT = 20
START = "<!-- recording-then-now:start (python -m benchmarks.recording_then_now --write docs/recordings.md) -->"
END = "<!-- recording-then-now:end -->"
# The writer's row of campaign_stages' table in either tree ("MCAP recordings", later "MCAP
# recordings (the units' own)"): CPU s, calls. The calls were recordings until the writer took a
# batch's recordings in one call, so recordings are counted as the files written.
_ROW = re.compile(r"^\|\s*·\s*MCAP recordings[^|]*\|\s*([\d.,]+)\s*\|\s*([\d,]+)\s*\|", re.M)


def _stages(tree: Path, out: Path, count: int, seed: int, present: Path | None = None) -> dict[str, Any]:
    """One campaign under `campaign_stages` in `tree`; with `present` (the earlier tree: the
    present campaign's runs, `_present_runs`), under `then_same_steps`, on those scenarios."""
    options = ["--profile", "ci", "--count", str(count), "--seed", str(seed), "--workers", "1", "--navigator", "mvff",
               "--mcap", "all", "--out", str(out)]
    calls_file = out.with_name(out.name + "-calls.json")
    if present is None:
        cmd = [sys.executable, "-m", "benchmarks.campaign_stages", *options]
    else:
        cmd = [sys.executable, str(ROOT / "benchmarks" / "then_same_steps.py"), str(present), str(calls_file), "--",
               *options]
    env = {**os.environ, "PYTHONPATH": str(tree)}
    done = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
    match = _ROW.search(done.stdout)
    if match is None or done.returncode not in (0, 1):
        raise SystemExit(f"{tree}: campaign_stages printed no MCAP row (exit {done.returncode}):\n"
                         f"{done.stdout[-2000:]}\n{done.stderr[-2000:]}")
    files = sorted(out.rglob("*.mcap"))
    steps_of = {f: _steps(f) for f in files}
    row: dict[str, Any] = {"cpu_s": float(match.group(1).replace(",", "")), "calls": len(files),
                           "bytes": sum(f.stat().st_size for f in files), "steps": sum(steps_of.values()),
                           "files": {_scenario_id(f): f for f in files}, "steps_of": steps_of}
    if present is not None:
        calls = json.loads(calls_file.read_text())
        same = [c for c in calls if c["present"]]
        row["same"] = {"cpu_s": sum(c["cpu_s"] for c in same), "calls": len(same),
                       "steps": sum(c["steps"] for c in same), "bytes": sum(c["bytes"] for c in same),
                       "scenarios": {c["scenario_id"] for c in same}, "cut": sum(c["cut"] for c in same)}
        row["other"] = len(calls) - len(same)
    return row


def _present_runs(row: dict[str, Any]) -> dict[str, dict[str, Any]]:
    """Scenario id -> the steps its recording shows and the scenario it ran (the recording's
    `scenario.json` attachment), of a present campaign's `_stages` row, for `then_same_steps`."""
    from mcap.reader import make_reader

    out = {}
    for sid, path in row["files"].items():
        with open(path, "rb") as fh:
            attached = {a.name: a.data for a in make_reader(fh).iter_attachments()}
        if "scenario.json" not in attached:
            raise SystemExit(f"{path}: no scenario.json attachment to run the earlier code on")
        out[sid] = {"steps": row["steps_of"][path], "scenario": bytes(attached["scenario.json"]).decode()}
    return out


def _scenario_id(path: Path) -> str:
    return path.name.split("~")[0]


def _steps(path: Path) -> int:
    """The steps a recording shows: its metrics messages (one a step in every format), from the
    summary's statistics."""
    from mcap.reader import make_reader

    with open(path, "rb") as fh:
        summary = make_reader(fh).get_summary()
    if summary is None or summary.statistics is None:
        raise SystemExit(f"{path}: no summary statistics to count its steps")
    metrics = [cid for cid, ch in summary.channels.items() if ch.topic == "/mvff/metrics"]
    if len(metrics) != 1:
        raise SystemExit(f"{path}: {len(metrics)} /mvff/metrics channels, one expected")
    return summary.statistics.channel_message_counts.get(metrics[0], 0)


def measure(then: str = THEN, count: int = 500, seed: int = 21, rounds: int = 2) -> dict[str, Any]:
    from harness.storage.mcap_writer import McapOptions
    from harness.storage.recording_state import difference_across_formats

    commit, now = resolve(then, "recording_then_now")
    runs: dict[str, list[dict[str, Any]]] = {"then": [], "now": []}
    with then_tree(commit) as (old, tmp):
        # Untimed first: a fresh checkout compiles its numba kernels into their caches on the
        # first campaign (the present writer's `_pbprog_loop` among them), a one-off per checkout.
        for name, tree in (("then", old), ("now", ROOT)):
            _stages(tree, tmp / f"warm-{name}", WARM_COUNT, seed)
        present_file = tmp / "present.json"
        for r in range(rounds):
            # The present campaign comes first in round 1: its recordings give the steps the
            # earlier code's writer is to record (the same in every round: runs are deterministic).
            order = (("now", ROOT), ("then", old)) if r % 2 == 0 else (("then", old), ("now", ROOT))
            for name, tree in order:
                row = _stages(tree, tmp / f"{name}-{r}", count, seed, present_file if name == "then" else None)
                if name == "now" and r == 0:
                    present_file.write_text(json.dumps(_present_runs(row)))
                runs[name].append(row)
        # The content check, on the first round's files: every recording of the earlier code of
        # a present scenario against the present recording of that scenario.
        max_points = McapOptions().track_points_max
        first_then, first_now = runs["then"][0], runs["now"][0]
        differ: list[str] = []
        long_runs = 0
        for sid in sorted(first_then["same"]["scenarios"]):
            steps = first_now["steps_of"][first_now["files"][sid]]
            long_runs += steps > max_points
            diff = difference_across_formats(first_then["files"][sid], first_now["files"][sid], steps, max_points)
            if diff is not None:
                differ.append(f"{sid}: {diff}")
    for row in runs["then"] + runs["now"]:
        row.pop("files")
        row.pop("steps_of")
        row.get("same", {}).pop("scenarios", None)
    return {"then": commit[:12], "now": now[:12], "count": count, "seed": seed, "rounds": rounds, "runs": runs,
            "checked": runs["then"][0]["same"]["calls"], "long_runs": long_runs, "differ": differ,
            "max_points": max_points}


def _per(rows: list[dict[str, Any]]) -> tuple[float, float, float]:
    """CPU ms and KiB per recording, and CPU ms per 1,000 recorded steps, over rows."""
    cpu = sum(r["cpu_s"] for r in rows) / sum(r["calls"] for r in rows) * 1e3
    kib = sum(r["bytes"] for r in rows) / sum(r["calls"] for r in rows) / 1024
    per_k_steps = sum(r["cpu_s"] for r in rows) / sum(r["steps"] for r in rows) * 1e6
    return cpu, kib, per_k_steps


def render(m: dict[str, Any]) -> list[str]:
    then_rows = [row["same"] for row in m["runs"]["then"]]
    now_rows = m["runs"]["now"]
    first = m["runs"]["then"][0]
    lines = [f"`mvff campaign --profile ci --count {m['count']} --seed {m['seed']} --workers 1 --navigator mvff "
             f"--mcap all` in each tree, {m['rounds']} time(s), alternating: now under `benchmarks.campaign_stages` "
             f"(the CPU inside the writer's calls), then under `benchmarks.then_same_steps`: the earlier code "
             f"simulates, judges and records the present campaign's scenarios, and the CPU of each of its writer's "
             f"calls counts. {first['same']['calls']} of its {m['count']} encounters are scenarios the present "
             f"campaign made ({first['other']} are not, and are left out); {first['same']['cut']} of those runs went "
             f"on longer than the present one and were recorded up to its last step.", "",
             "| code | commit | round | CPU s in the writer's calls | recordings | steps recorded | "
             "CPU ms per recording | CPU ms per 1,000 steps | KiB per recording |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for name, rows in (("then", then_rows), ("now", now_rows)):
        for r, row in enumerate(rows):
            lines.append(f"| {name} | {m[name]} | {r + 1} | {row['cpu_s']:.2f} | {row['calls']} | {row['steps']:,} | "
                         f"{row['cpu_s'] / row['calls'] * 1e3:.1f} | {row['cpu_s'] / row['steps'] * 1e6:.1f} | "
                         f"{row['bytes'] / row['calls'] / 1024:.0f} |")
    then_ms, then_kib, then_k = _per(then_rows)
    now_ms, now_kib, now_k = _per(now_rows)
    same = m["checked"] - len(m["differ"])
    lines += ["", f"Same content (`recording_state`, round 1's files, then's recording against now's of the same "
              f"scenario): {same} of {m['checked']}; {m['long_runs']} of them longer than {m['max_points']} steps, "
              f"checked equal at their end."]
    if m["differ"]:
        lines += ["", "Not the same content: " + "; ".join(m["differ"][:5]) +
                  (f"; and {len(m['differ']) - 5} more" if len(m["differ"]) > 5 else "") + "."]
    lines += ["", f"Per recording, all rounds: then {then_ms:.1f} CPU ms and {then_kib:.0f} KiB, now {now_ms:.1f} "
              f"CPU ms and {now_kib:.0f} KiB: then / now = **{then_ms / now_ms:.2f}x** (the target is 10x). "
              f"Per 1,000 recorded steps: then {then_k:.1f}, now {now_k:.1f} CPU ms, {then_k / now_k:.2f}x."]
    return lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--then", default=THEN, help=f"the earlier commit (default {THEN})")
    parser.add_argument("--count", type=int, default=500, help="encounters of each campaign (default 500)")
    parser.add_argument("--seed", type=int, default=21)
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--workers", type=int, default=1, help="accepted for `make docs`; each campaign runs "
                        "with 1 worker, as the issue measured")
    parser.add_argument("--write", type=Path, metavar="FILE", help="replace the marked block in FILE")
    args = parser.parse_args(argv)
    if args.count < 1 or args.rounds < 1:
        parser.error("--count and --rounds must be at least 1")
    m = measure(args.then, args.count, args.seed, args.rounds)
    command = (f"python -m benchmarks.recording_then_now --then {args.then} --count {args.count} --seed {args.seed} "
               f"--rounds {args.rounds} --write {args.write}")
    return print_or_write_block(render(m), command, args.write, START, END)


if __name__ == "__main__":
    raise SystemExit(main())
