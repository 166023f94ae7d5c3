"""Where a campaign's CPU time goes: `python -m benchmarks.campaign_stages [mvff campaign options]`.

Runs one `mvff campaign` in this process (give it `--workers 1`, or the stages run in worker
processes and are not seen) with a CPU-time counter (`time.process_time`) around each stage's
function: generation, the simulation and its parts (navigators, fuzzy engine, course controller,
ship model, target motion, route geometry, recording), judging, the run rows, storage (Parquet,
MCAP) and the summaries. It prints one markdown table: inclusive CPU seconds per stage, calls,
and share of the campaign command's CPU time. Parts follow their stage, marked "·" per level,
so the shares of parts add up to at most their stage's.

`--counterfactual` adds a second table: the first work unit's scenarios simulated alone and
with their counterfactual runs (`harness.pipeline.simulate_runs`), best of 2 each, which is
what the no-avoidance baseline adds to the simulation.

The counters cost about a microsecond per call (tens of thousands of calls in a 1,000-encounter
campaign), far less than cProfile, whose per-call cost inflates the Python-heavy MCAP writer.
Measured, not asserted: nothing here judges the numbers.
"""

from __future__ import annotations

import functools
import importlib
import sys
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Stage:
    label: str
    module: str
    attribute: str          # "function" or "Class.method"
    depth: int = 0          # 0: a stage of the campaign; 1, 2: a part of the stage above it


# In the order printed. A function is wrapped where its caller looks it up (the module that
# imported it by name), so every call made by the campaign is counted.
STAGES: tuple[Stage, ...] = (
    Stage("generation: encounters", "harness.campaign.runner", "generate_encounters"),
    Stage("generation: scenarios", "harness.campaign.runner", "generate_scenarios"),
    Stage("simulation (runs and counterfactuals)", "harness.pipeline", "simulate"),
    Stage("navigators (guide)", "mvff.sim.simulator", "guide", 1),
    Stage("mvff step", "mvff.navigators.builtins", "MVFF.step", 2),
    Stage("track-keeping step (the counterfactuals' navigator)", "mvff.navigators.builtins", "TrackKeeping.step", 2),
    Stage("vff step", "mvff.navigators.builtins", "VFF.step", 2),
    Stage("fuzzy engine (inside the steps above)", "mvff.fuzzy.sugeno", "SugenoController.evaluate", 2),
    Stage("ship motion (integrate)", "mvff.sim.simulator", "integrate", 1),
    Stage("course controller and ship model (compiled inner loop)", "mvff.sim.simulator", "advance_in_place", 2),
    Stage("recorder (sample)", "mvff.sim.simulator", "Recorder.sample", 1),
    Stage("recorder (trajectory)", "mvff.sim.simulator", "Recorder.trajectory", 1),
    Stage("target motion (traffic)", "mvff.sim.traffic", "TargetMotion.at", 1),
    Stage("traffic coupling (navigating targets)", "mvff.sim.traffic", "TargetMotion.update", 1),
    Stage("sensors and environment", "mvff.world", "World.sensed_targets", 1),
    Stage("route: advance legs", "mvff.sim.simulator", "advance_legs", 1),
    Stage("route: leg geometry", "mvff.sim.simulator", "leg_geometry", 1),
    Stage("runs and counterfactuals apart (Trajectory.select)", "mvff.sim.trajectory", "Trajectory.select"),
    Stage("judging (classify, evaluate, oracles, metrics, run ids)", "harness.pipeline", "judge"),
    Stage("oracles", "harness.pipeline", "judge_evaluation", 1),
    Stage("metrics", "harness.pipeline", "measure", 1),
    Stage("run rows", "harness.pipeline", "BatchResult.run_rows"),
    Stage("storage", "harness.campaign.runner", "store_batch"),
    Stage("Parquet (runs, steps, target steps)", "harness.storage.store", "RunDataset.write_batch", 1),
    # Called once per batch with its recordings (calls are batches, not recordings).
    Stage("MCAP recordings (the units' own)", "harness.storage.record", "write_recordings", 1),
    # After the units: the campaign's most severe runs, simulated again (its simulation also
    # counts in the simulation rows above) and recorded.
    Stage("the campaign's most severe runs (re-simulated, recorded)", "harness.campaign.runner", "record_most_severe"),
    Stage("summaries", "harness.campaign.runner", "summary_from_row"),
    # After the campaign: `--witness failures` searches a witness for each failed run (mvff
    # campaign's default); its simulations count in the simulation rows above too.
    Stage("witness labels of the failed runs (harness.witness)", "harness.witness.label", "label_failures"),
)


@dataclass
class Counters:
    seconds: dict[str, float] = field(default_factory=dict)
    calls: dict[str, int] = field(default_factory=dict)
    # Seconds of a top-level stage spent inside another top-level stage (the witness search
    # simulates and judges): counted in both rows, so "other" must not subtract them twice.
    nested: dict[str, float] = field(default_factory=dict)
    open_top: int = 0

    def add(self, label: str, seconds: float) -> None:
        self.seconds[label] = self.seconds.get(label, 0.0) + seconds
        self.calls[label] = self.calls.get(label, 0) + 1


def _counted(fn: Callable, label: str, counters: Counters, top: bool = False) -> Callable:
    @functools.wraps(fn)
    def counted(*args, **kwargs):
        inside = top and counters.open_top > 0
        counters.open_top += top
        start = time.process_time()
        try:
            return fn(*args, **kwargs)
        finally:
            seconds = time.process_time() - start
            counters.open_top -= top
            counters.add(label, seconds)
            if inside:
                counters.nested[label] = counters.nested.get(label, 0.0) + seconds

    return counted


def instrument(stages: Sequence[Stage], counters: Counters) -> Callable[[], None]:
    """Wrap every stage's function; returns the function that puts the originals back."""
    undo = []
    for stage in stages:
        owner = importlib.import_module(stage.module)
        *path, name = stage.attribute.split(".")
        for part in path:
            owner = getattr(owner, part)
        original = getattr(owner, name)
        setattr(owner, name, _counted(original, stage.label, counters, top=stage.depth == 0))
        undo.append((owner, name, original))

    def restore() -> None:
        for owner, name, original in reversed(undo):
            setattr(owner, name, original)

    return restore


def run_campaign_counted(argv: Sequence[str], stages: Sequence[Stage] = STAGES
                         ) -> tuple[float, int, Counters, tuple | None]:
    """(CPU seconds of the `mvff campaign argv` command, its exit code, the stage counters, the
    first work unit's (scenarios, HarnessContext) as the campaign simulated them, or None)."""
    import harness.campaign.runner as runner
    from harness.cli import main as cli_main

    counters = Counters()
    first: list[tuple] = []
    evaluate_batch = runner.evaluate_batch

    def capturing(scenarios, ctx, *rest):
        if not first:
            first.append((list(scenarios), ctx))
        return evaluate_batch(scenarios, ctx, *rest)

    restore = instrument(stages, counters)
    runner.evaluate_batch = capturing
    start = time.process_time()
    try:
        code = cli_main(["campaign", *argv])
    finally:
        total = time.process_time() - start
        runner.evaluate_batch = evaluate_batch
        restore()
    return total, code, counters, (first[0] if first else None)


def stage_table(total_s: float, counters: Counters, stages: Sequence[Stage] = STAGES) -> list[str]:
    lines = ["| stage | CPU s | calls | share of the campaign |", "|---|---|---|---|"]
    for stage in stages:
        if stage.label not in counters.seconds:
            continue
        s = counters.seconds[stage.label]
        indent = "· " * stage.depth
        lines.append(f"| {indent}{stage.label} | {s:.2f} | {counters.calls[stage.label]:,} | {s / total_s:.1%} |")
    top = sum(counters.seconds.get(s.label, 0.0) - counters.nested.get(s.label, 0.0)
              for s in stages if s.depth == 0)
    lines.append(f"| other (planning, imports made during the run, report) | {total_s - top:.2f} | | "
                 f"{(total_s - top) / total_s:.1%} |")
    lines.append(f"| **campaign command** | **{total_s:.2f}** | | 100% |")
    return lines


def counterfactual_table(scenarios: Sequence, ctx, repeats: int = 2) -> list[str]:
    """One work unit's scenarios simulated without and with their counterfactual runs."""
    from harness.pipeline import simulate_runs
    from mvff.sim import simulate

    best = {"alone": float("inf"), "with": float("inf")}
    for _ in range(repeats):
        for label, fn in (("alone", lambda: simulate(scenarios, ctx.sim)),
                          ("with", lambda: simulate_runs(scenarios, ctx.sim))):
            start = time.process_time()
            fn()
            best[label] = min(best[label], time.process_time() - start)
    alone, both = best["alone"], best["with"]
    return [f"| simulation of the first work unit ({len(scenarios):,} runs) | CPU s, best of {repeats} |",
            "|---|---|",
            f"| the runs alone (`mvff.sim.simulate`) | {alone:.2f} |",
            f"| the runs and their counterfactuals (`harness.pipeline.simulate_runs`) | {both:.2f}: "
            f"{both / alone:.2f}x, the counterfactuals are {1 - alone / both:.0%} of it |"]


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    counterfactual = "--counterfactual" in argv
    argv = [a for a in argv if a != "--counterfactual"]
    if "-h" in argv or "--help" in argv:
        print(__doc__)
        return 0
    if "--workers" not in argv or argv[argv.index("--workers") + 1:][:1] != ["1"]:
        print("benchmarks.campaign_stages: give --workers 1 (stages in worker processes are not counted)",
              file=sys.stderr)
        return 2
    total, code, counters, first_unit = run_campaign_counted(argv)
    print(f"`mvff campaign {' '.join(argv)}` (exit {code}), CPU time (time.process_time) per stage, inclusive:\n")
    print("\n".join(stage_table(total, counters)))
    if counterfactual and first_unit is not None:
        print()
        print("\n".join(counterfactual_table(*first_unit)))
    return 0 if code in (0, 1) else code


if __name__ == "__main__":
    sys.exit(main())
