"""The issue's 10,000-encounter campaigns, then and now: an earlier commit's code beside this one.

The wall-time targets of issue 23 (mvff under 60 s, sbmpc under 120 s on 2 workers) are measured
by `benchmarks.nightly_time` on whatever machine runs it, and the 2-core machines here differ by
a third in speed from hour to hour for the same code (docs/lean_nightly.md). This benchmark says
what the code changed, whatever the machine's hour: it checks out THEN (default: the code
nightly_time measured at the last stop) in a temporary git worktree (`benchmarks.trees`) and
runs the same command in both trees, in turn, on the same Python and packages:

    mvff campaign --profile ci --count N --seed 11 --workers W --navigator NAV --out DIR

(default storage and witness labels), each timed from outside (`benchmarks.nightly_time.timed`:
wall, and CPU of the whole process tree). Printed: per navigator, tree and round, wall and CPU
seconds, and now / then over all rounds. Run:

    python -m benchmarks.campaign_then_now [--then COMMIT] [--count 10000] [--rounds 1]
                                           [--navigators mvff sbmpc] [--write docs/lean_nightly.md]
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any

from benchmarks.nightly_time import Timed, campaign_command, timed
from benchmarks.trees import ROOT, print_or_write_block, resolve, then_tree

__all__ = ["END", "START", "THEN", "main", "measure", "render"]

# The code at the end of the last stop (its nightly_time block measured 6ce0dc6, the same results).
THEN = "5a3f3a0"
START = "<!-- campaign-then-now:start (python -m benchmarks.campaign_then_now --write docs/lean_nightly.md) -->"
END = "<!-- campaign-then-now:end -->"
NAVIGATORS = ("mvff", "sbmpc")
# Encounters of the untimed campaign that compiles each tree's kernels (more than one unit, so
# that every worker runs one).
WARM_UP_COUNT = 1000


def _campaign(tree: Path, out: Path, navigator: str, count: int, workers: int) -> Timed:
    return timed(navigator, campaign_command(count, workers, navigator, out), cwd=tree,
                 env={**os.environ, "PYTHONPATH": str(tree)})


def measure(then: str = THEN, count: int = 10000, rounds: int = 1, workers: int = 2,
            navigators: tuple[str, ...] = NAVIGATORS) -> dict[str, Any]:
    commit, now = resolve(then, "campaign_then_now")
    runs: dict[str, dict[str, list[Timed]]] = {nav: {"then": [], "now": []} for nav in navigators}
    with then_tree(commit) as (old, tmp):
        # A new worktree (or clone) has no numba caches: its first campaign compiles every
        # kernel in each worker. One small campaign per tree and navigator, untimed, compiles
        # them before the timed rounds, so neither side pays it in its first round.
        for nav in navigators:
            for name, tree in (("then", old), ("now", ROOT)):
                _campaign(tree, tmp / f"warm-{nav}-{name}", nav, WARM_UP_COUNT, workers)
        for nav in navigators:
            for r in range(rounds):
                order = (("then", old), ("now", ROOT)) if r % 2 == 0 else (("now", ROOT), ("then", old))
                for name, tree in order:
                    runs[nav][name].append(_campaign(tree, tmp / f"{nav}-{name}-{r}", nav, count, workers))
    return {"then": commit[:12], "now": now[:12], "count": count, "rounds": rounds, "workers": workers, "runs": runs}


def render(m: dict[str, Any]) -> list[str]:
    lines = [f"`mvff campaign --profile ci --count {m['count']} --seed 11 --workers {m['workers']} --navigator NAV "
             f"--out DIR` (default storage and witness labels) in each tree, {m['rounds']} round(s), alternating, "
             f"after one untimed {WARM_UP_COUNT:,}-encounter campaign per tree and navigator (numba's caches).", "",
             "| navigator | code | commit | round | wall s | CPU s |", "|---|---|---|---:|---:|---:|"]
    totals = []
    for nav, by_tree in m["runs"].items():
        for name in ("then", "now"):
            for r, run in enumerate(by_tree[name]):
                lines.append(f"| {nav} | {name} | {m[name]} | {r + 1} | {run.wall_s:.1f} | {run.cpu_s:.1f} |")
        wall = {k: sum(t.wall_s for t in v) for k, v in by_tree.items()}
        cpu = {k: sum(t.cpu_s for t in v) for k, v in by_tree.items()}
        totals.append(f"{nav}: now / then wall **{wall['now'] / wall['then']:.2f}x**, CPU "
                      f"{cpu['now'] / cpu['then']:.2f}x")
    return lines + ["", "All rounds: " + "; ".join(totals) + "."]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--then", default=THEN, help=f"the earlier commit (default {THEN})")
    parser.add_argument("--count", type=int, default=10000)
    parser.add_argument("--rounds", type=int, default=1)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--navigators", nargs="+", default=list(NAVIGATORS), choices=NAVIGATORS)
    parser.add_argument("--write", type=Path, metavar="FILE", help="replace the marked block in FILE")
    args = parser.parse_args(argv)
    if args.count < 1 or args.rounds < 1 or args.workers < 1:
        parser.error("--count, --rounds and --workers must be at least 1")
    m = measure(args.then, args.count, args.rounds, args.workers, tuple(args.navigators))
    command = (f"python -m benchmarks.campaign_then_now --then {args.then} --count {args.count} --rounds {args.rounds} "
               f"--workers {args.workers} --navigators {' '.join(args.navigators)} --write {args.write}")
    return print_or_write_block(render(m), command, args.write, START, END)


if __name__ == "__main__":
    raise SystemExit(main())
