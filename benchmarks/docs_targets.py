"""The performance targets of docs/performance.md, each measured and judged in one run.

Run: `python -m benchmarks.docs_targets [--quick] [--write docs/performance.md]`

- collision-avoidance inference (the compiled engine, one core) on every packaged rule base at
  a batch of 10^6: target >= 2 M evals/s;
- the simulator on 10,000 head-on scenarios: target >= 1 M ship-steps/s;
- a stored campaign of 10,000 generated MVFF encounters with 2 workers: target < 60 s of wall
  time on 2 cores (`benchmarks.campaign`, a fresh process per run);
- peak memory of a 1-worker campaign at a tenth of that size and at the full size: it should
  not grow with the size (results stream to storage per work unit).

`--quick` keeps the inference and simulator sizes (they take seconds) and runs the campaign
rows at 1,000 encounters (two work units); the campaign verdict is then a linear extrapolation
to 10,000 and says so. Campaign and simulator rates are wall clock, as the targets are; on a shared machine they
are slower than the machine can do (the stamp names the machine, `docs/benchmarks.md` has the
ratios).
"""

from __future__ import annotations

import numpy as np

from benchmarks.campaign import measure_run
from benchmarks.config import CampaignConfig, SimCase, SimulatorConfig
from benchmarks.simulator import measure_case
from benchmarks.timing import best_time
from harness.experiments.readme_block import run_quick_cli
from mvff.fuzzy import load_rule_base, rule_base_names
from mvff.sim import SimContext

__all__ = ["END", "START", "build", "main"]

START = "<!-- performance-targets:start (python -m benchmarks.docs_targets --write docs/performance.md) -->"
END = "<!-- performance-targets:end -->"
FUZZY_BATCH = 1_000_000
FUZZY_TARGET = 2e6            # evals/s (issue 6)
SIM_SCENARIOS = 10_000
SIM_TARGET = 1e6              # ship-steps/s (issue 6)
CAMPAIGN_ENCOUNTERS = 10_000
CAMPAIGN_TARGET_S = 60.0      # wall s with 2 workers (issue 6)
QUICK_ENCOUNTERS = 1_000  # two work units of 500, so the second worker has one


def _verdict(met: bool, extrapolated: bool = False) -> str:
    word = "met" if met else "**not met**"
    return f"{word} (extrapolated)" if extrapolated else word


def _fuzzy_rows() -> list[str]:
    rng = np.random.default_rng(0)
    rows = []
    for name in rule_base_names():
        controller = load_rule_base(name).collision
        xs = [rng.uniform(*p.domain, FUZZY_BATCH) for p in controller.inputs]
        t = best_time(lambda c=controller: c.evaluate(*xs), 0.2, 3)
        rate = FUZZY_BATCH / t.seconds_per_call
        rows.append(f"| collision-avoidance inference, rule base `{name}`, batch 10^6, one core | >= 2 M evals/s | "
                    f"{rate / 1e6:.2f} M evals/s ({t.calls} call(s) timed, best of 3) | {_verdict(rate >= FUZZY_TARGET)} |")
    return rows


def _simulator_row(quick: bool) -> str:
    duration = 2.0 if quick else 10.0
    cfg = SimulatorConfig(cases=(SimCase(SIM_SCENARIOS, duration),), profile_scenarios=None, memory_scenarios=None)
    result, _ = measure_case(cfg.cases[0], SimContext.default(), cfg)
    rate = result.ship_steps_per_s
    return (f"| simulator, {SIM_SCENARIOS:,} head-on scenarios, {duration:g} min | >= 1 M ship-steps/s | "
            f"{rate / 1e6:.2f} M ship-steps/s ({result.calls_timed} call(s) of {result.sim_s:.2f} s) | "
            f"{_verdict(rate >= SIM_TARGET)} |")


def _campaign_rows(quick: bool) -> list[str]:
    n = QUICK_ENCOUNTERS if quick else CAMPAIGN_ENCOUNTERS
    cfg = CampaignConfig(encounters=n, workers=(1, 2), memory_encounters=(n // 10, n))
    one, two = measure_run(cfg, n, 1), measure_run(cfg, n, 2)
    tenth = measure_run(cfg, n // 10, 1)
    full_s = two.seconds * CAMPAIGN_ENCOUNTERS / n
    shown = (f"{two.seconds:.1f} s for {n:,} encounters with 2 workers, so about {full_s:,.0f} s for 10,000"
             if quick else f"{two.seconds:.1f} s with 2 workers")
    growth = one.peak_rss_bytes / tenth.peak_rss_bytes
    return [
        f"| stored campaign of 10,000 generated encounters (mvff; generation, simulation, oracles, Parquet + MCAP) "
        f"| < 60 s on 2 cores | {shown}; 1 worker {one.seconds:.1f} s ({one.seconds / two.seconds:.2f}x the "
        f"2-worker time) | {_verdict(full_s < CAMPAIGN_TARGET_S, quick)} |",
        f"| peak memory, 1 worker, {n // 10:,} vs {n:,} encounters | does not grow with size | "
        f"{tenth.peak_rss_bytes / 2**20:,.0f} MiB vs {one.peak_rss_bytes / 2**20:,.0f} MiB (10x the runs, "
        f"{growth:.2f}x the memory) | {'bounded' if growth < 2 else '**grows**'} |",
    ]


def build(quick: bool, workers: int) -> str:
    """`workers` is not used: the campaign rows measure 1 and 2 workers, as the target is stated."""
    del workers
    rows = [*_fuzzy_rows(), _simulator_row(quick), *_campaign_rows(quick)]
    return "\n".join([START, "", "| benchmark | target | measured | verdict |", "|---|---|---|---|", *rows, "",
                      END])


def main(argv: list[str] | None = None) -> int:
    return run_quick_cli(argv, description=__doc__.splitlines()[0], build=build, start=START, end=END,
                         quick_help=f"the campaign rows at {QUICK_ENCOUNTERS} encounters, extrapolated")


if __name__ == "__main__":
    raise SystemExit(main())
