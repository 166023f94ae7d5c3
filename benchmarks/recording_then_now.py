"""The cost of a recording in a campaign, then and now: the code issue 23 measured beside this one.

Issue 23 measured "about 0.22 CPU s per recording" with `benchmarks.campaign_stages`: the CPU
inside the campaign's calls of the MCAP writer, per call, then one call a recording (now one
call a batch, so recordings are counted as the files written). `benchmarks.recording_cost` compares
writers in one process on one batch, with a reconstruction of that writer as "today"; this
benchmark runs the code itself. It checks out THEN (default: 032dcf7, main when the issue was
filed, the last commit before its work) in a temporary git worktree and runs the same
`campaign_stages` command in both trees, in turn, on the same Python and packages:

    mvff campaign --profile ci --count N --seed S --workers 1 --navigator mvff --mcap all --out DIR

Each tree first runs a 20-encounter campaign, untimed, so that numba's caches are filled.
`--mcap all` records every run in both, so both record the same encounters as far as the
generator has not changed since (the overlap of scenario ids is printed), each in its own
format (THEN: 2, whole tracks re-sent; now: 4, the same content, `recording_state`). Printed:
per tree and round, the CPU seconds inside the writer's calls, the recordings, CPU ms per
recording and KiB per recording, and THEN / now. Run:

    python -m benchmarks.recording_then_now [--then COMMIT] [--count 500] [--seed 21] [--rounds 2]
                                            [--write docs/recordings.md]

It needs this checkout's git history (a shallow clone lacks THEN: exit 2, saying so).
"""

from __future__ import annotations

import argparse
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


def _stages(tree: Path, out: Path, count: int, seed: int) -> dict[str, Any]:
    cmd = [sys.executable, "-m", "benchmarks.campaign_stages", "--profile", "ci", "--count", str(count), "--seed",
           str(seed), "--workers", "1", "--navigator", "mvff", "--mcap", "all", "--out", str(out)]
    env = {**os.environ, "PYTHONPATH": str(tree)}
    done = subprocess.run(cmd, cwd=tree, env=env, capture_output=True, text=True)
    match = _ROW.search(done.stdout)
    if match is None:
        raise SystemExit(f"{tree}: campaign_stages printed no MCAP row (exit {done.returncode}):\n"
                         f"{done.stdout[-2000:]}\n{done.stderr[-2000:]}")
    files = sorted(out.rglob("*.mcap"))
    return {"cpu_s": float(match.group(1).replace(",", "")), "calls": len(files),
            "bytes": sum(f.stat().st_size for f in files), "scenarios": {f.name.split("~")[0] for f in files},
            "steps": sum(map(_steps, files))}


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
    commit, now = resolve(then, "recording_then_now")
    runs: dict[str, list[dict[str, Any]]] = {"then": [], "now": []}
    with then_tree(commit) as (old, tmp):
        # Untimed first: a fresh checkout compiles its numba kernels into their caches on the
        # first campaign (the present writer's `_pbprog_loop` among them), a one-off per checkout.
        for name, tree in (("then", old), ("now", ROOT)):
            _stages(tree, tmp / f"warm-{name}", WARM_COUNT, seed)
        for r in range(rounds):
            order = (("then", old), ("now", ROOT)) if r % 2 == 0 else (("now", ROOT), ("then", old))
            for name, tree in order:
                runs[name].append(_stages(tree, tmp / f"{name}-{r}", count, seed))
    shared = runs["then"][0]["scenarios"] & runs["now"][0]["scenarios"]
    return {"then": commit[:12], "now": now[:12], "count": count, "seed": seed, "rounds": rounds, "runs": runs,
            "shared": len(shared), "recorded": {k: len(v[0]["scenarios"]) for k, v in runs.items()}}


def _per_recording(rows: list[dict[str, Any]]) -> tuple[float, float, float]:
    """CPU ms and KiB per recording, and CPU ms per 1,000 recorded steps, over rows."""
    cpu = sum(r["cpu_s"] for r in rows) / sum(r["calls"] for r in rows) * 1e3
    kib = sum(r["bytes"] for r in rows) / sum(r["calls"] for r in rows) / 1024
    per_k_steps = sum(r["cpu_s"] for r in rows) / sum(r["steps"] for r in rows) * 1e6
    return cpu, kib, per_k_steps


def render(m: dict[str, Any]) -> list[str]:
    lines = [f"`mvff campaign --profile ci --count {m['count']} --seed {m['seed']} --workers 1 --navigator mvff "
             f"--mcap all` under `benchmarks.campaign_stages`, in each tree {m['rounds']} time(s), alternating. "
             f"Recorded encounters: {m['recorded']['then']} then, {m['recorded']['now']} now, "
             f"{m['shared']} of them the same scenario ids.", "",
             "| code | commit | round | CPU s in the writer's calls | recordings | steps recorded | "
             "CPU ms per recording | CPU ms per 1,000 steps | KiB per recording |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for name in ("then", "now"):
        for r, row in enumerate(m["runs"][name]):
            lines.append(f"| {name} | {m[name]} | {r + 1} | {row['cpu_s']:.2f} | {row['calls']} | {row['steps']:,} | "
                         f"{row['cpu_s'] / row['calls'] * 1e3:.1f} | {row['cpu_s'] / row['steps'] * 1e6:.1f} | "
                         f"{row['bytes'] / row['calls'] / 1024:.0f} |")
    then_ms, then_kib, then_k = _per_recording(m["runs"]["then"])
    now_ms, now_kib, now_k = _per_recording(m["runs"]["now"])
    lines += ["", f"Per recording, all rounds: then {then_ms:.1f} CPU ms and {then_kib:.0f} KiB, now {now_ms:.1f} "
              f"CPU ms and {now_kib:.0f} KiB: then / now = **{then_ms / now_ms:.2f}x** (the target is 10x). "
              f"Per 1,000 recorded steps (the two trees' generators differ in a few encounters, so their runs' "
              f"lengths may too): then {then_k:.1f}, now {now_k:.1f} CPU ms, {then_k / now_k:.2f}x."]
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
