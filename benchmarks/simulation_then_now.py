"""The simulation and the witness search, then and now: an earlier commit's code beside this one.

A 10,000-encounter campaign's wall time moves by a third with the machine's hour
(docs/lean_nightly.md), more than a few per cent that a change to the simulator saves. This
benchmark times the two parts of a campaign such changes touch, each in a fresh process, in
CPU seconds of the call alone (`benchmarks/simulation_child.py`), alternating between the trees
round by round, and checks that both trees give the same bits:

- `sim NAV`: one campaign unit, the first `--count` encounters of the ci generator (seed 11)
  steered by NAV, simulated with their counterfactuals (`harness.pipeline.simulate_runs`);
  digest of every array of both trajectories;
- `witness`: the witness search (workers 1) of `--witness-count` failed mvff runs of a
  `--witness-from`-encounter ci campaign (the campaign's default sample size), the scenarios
  built once by this tree and read by both; digest of every result.

THEN is checked out in a temporary git worktree (`benchmarks.trees`); its numba caches are
compiled by an untimed first call in each child. Printed: per task, tree and round, CPU seconds
and peak RSS, the sums' ratio now / then, and whether the digests agree. Run:

    python -m benchmarks.simulation_then_now [--then COMMIT] [--rounds 3] [--write docs/benchmarks.md]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

from benchmarks.trees import ROOT, print_or_write_block, resolve, then_tree

__all__ = ["END", "START", "THEN", "main", "measure", "render"]

# The last stop's main, which benchmarks.campaign_then_now measured as "then".
THEN = "40d1baa"
START = "<!-- simulation-then-now:start (python -m benchmarks.simulation_then_now --write docs/benchmarks.md) -->"
END = "<!-- simulation-then-now:end -->"
CHILD = Path(__file__).resolve().parent / "simulation_child.py"


def _child(tree: Path, *args: str) -> dict[str, Any]:
    done = subprocess.run([sys.executable, str(CHILD), *args], cwd=tree, capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": str(tree)})
    if done.returncode != 0:
        raise RuntimeError(f"simulation_child {' '.join(args)} in {tree} exited {done.returncode}: "
                           f"{done.stderr.strip()[-2000:]}")
    out = json.loads(done.stdout.strip().splitlines()[-1])
    if Path(out["tree"]).resolve() != tree.resolve():
        raise RuntimeError(f"simulation_child imported {out['tree']}, not {tree}")
    return out


def witness_scenarios(path: Path, encounters: int, count: int) -> int:
    """Write `count` failed mvff runs' scenarios of an `encounters` ci campaign (this tree's
    code), drawn as the campaign's witness sample is drawn, one JSON object per line."""
    from harness.campaign.generate import generate_encounters, generate_scenarios
    from harness.pipeline import HarnessContext, evaluate_batch
    from harness.witness.label import FailedRun, sample_failures

    scenarios = generate_scenarios(generate_encounters(encounters, 11), "mvff")
    result = evaluate_batch(scenarios, HarnessContext.default())
    failed = [FailedRun(rid, "bench", "mvff", s) for rid, s, ok in zip(result.run_ids, scenarios, result.passed)
              if not ok]
    chosen = sample_failures(failed, count)
    path.write_text("".join(r.scenario.canonical_json() + "\n" for r in chosen))
    return len(chosen)


def measure(then: str = THEN, rounds: int = 3, count: int = 500, navigators: tuple[str, ...] = ("mvff", "sbmpc"),
            witness_from: int = 1000, witness_count: int = 100) -> dict[str, Any]:
    commit, now = resolve(then, "simulation_then_now")
    with then_tree(commit) as (old, tmp):
        scenarios = tmp / "witness.jsonl"
        n_witness = witness_scenarios(scenarios, witness_from, witness_count)
        tasks = {f"sim {nav}": ("sim", nav, str(count)) for nav in navigators}
        tasks["witness"] = ("witness", str(scenarios))
        runs: dict[str, dict[str, list[dict[str, Any]]]] = {t: {"then": [], "now": []} for t in tasks}
        for r in range(rounds):
            order = (("then", old), ("now", ROOT)) if r % 2 == 0 else (("now", ROOT), ("then", old))
            for task, args in tasks.items():
                for name, tree in order:
                    runs[task][name].append(_child(tree, *args))
    return {"then": commit[:12], "now": now[:12], "rounds": rounds, "count": count, "witness_from": witness_from,
            "witness_count": n_witness, "runs": runs}


def render(m: dict[str, Any]) -> list[str]:
    lines = [f"`sim NAV`: {m['count']} ci encounters (seed 11) with their counterfactuals, one `simulate_runs` call; "
             f"`witness`: the witness search (workers 1) of {m['witness_count']} failed mvff runs of a "
             f"{m['witness_from']:,}-encounter ci campaign. CPU seconds of the call, a fresh process each, "
             f"{m['rounds']} round(s), the trees alternating.", "",
             "| task | code | commit | CPU s per round | peak RSS MB | same bits |", "|---|---|---|---|---:|---|"]
    totals = []
    for task, by_tree in m["runs"].items():
        digests = {r["digest"] for side in by_tree.values() for r in side}
        same = "yes" if len(digests) == 1 else f"**no** ({len(digests)} digests)"
        for name in ("then", "now"):
            cpu = ", ".join(f"{r['cpu_s']:.2f}" for r in by_tree[name])
            rss = max(r["peak_rss_mb"] for r in by_tree[name])
            lines.append(f"| {task} | {name} | {m[name]} | {cpu} | {rss:,.0f} | {same} |")
        sums = {k: sum(r["cpu_s"] for r in v) for k, v in by_tree.items()}
        totals.append(f"{task} **{sums['now'] / sums['then']:.2f}x**")
    return lines + ["", "CPU now / then, all rounds: " + "; ".join(totals) + "."]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--then", default=THEN, help=f"the earlier commit (default {THEN})")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--count", type=int, default=500, help="encounters of the simulated unit")
    parser.add_argument("--navigators", nargs="+", default=["mvff", "sbmpc"], choices=["mvff", "sbmpc", "vff",
                                                                                        "track-keeping"])
    parser.add_argument("--witness-from", type=int, default=1000, help="encounters of the campaign sampled")
    parser.add_argument("--witness-count", type=int, default=100, help="failed runs searched")
    parser.add_argument("--workers", type=int, default=1,
                        help="taken for `make docs`, which passes it to every generator: each timed call runs "
                             "in one process (its CPU seconds), so a larger value is said and not used")
    parser.add_argument("--write", type=Path, metavar="FILE", help="replace the marked block in FILE")
    args = parser.parse_args(argv)
    if min(args.rounds, args.count, args.witness_from, args.witness_count, args.workers) < 1:
        parser.error("--rounds, --count, --witness-from, --witness-count and --workers must be at least 1")
    if args.workers > 1:
        print(f"simulation_then_now: --workers {args.workers} not used: each timed call runs in one process",
              file=sys.stderr)
    m = measure(args.then, args.rounds, args.count, tuple(args.navigators), args.witness_from, args.witness_count)
    command = (f"python -m benchmarks.simulation_then_now --then {args.then} --rounds {args.rounds} --count {args.count} "
               f"--navigators {' '.join(args.navigators)} --witness-from {args.witness_from} "
               f"--witness-count {args.witness_count} --write {args.write}")
    return print_or_write_block(render(m), command, args.write, START, END)


if __name__ == "__main__":
    raise SystemExit(main())
