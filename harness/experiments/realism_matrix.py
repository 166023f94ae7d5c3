"""The README's realism matrix: each navigator with and without current, sensor noise and targets
that navigate.

Run: `python -m harness.experiments.realism_matrix [--count 70] [--workers 2] [--write README.md]`

The ci campaign's encounters (seed 0, every kind) for MVFF and SB-MPC, five times: as
generated (still water, exact sensors, scripted targets), with a current, with AIS-like sensor
noise, with both, and reactive (every moving target navigates with own ship's navigator, so MVFF
meets MVFF and SB-MPC meets SB-MPC); the factors are those of the packaged generation profile
`harness/data/generation_realism.toml` (current 0.5-2 kn from any direction; sensors: GNSS
position noise, course and speed noise, 2-10 s reports, latency, dropouts; reactive: probability
1, navigator "own-ship"), drawn per encounter from their own seed stream, so the variants share
every encounter's geometry. The table counts own ship's runs (the campaign's encounters); under
reactive, each navigating target's own run (the scenario seen from it, judged by the same
oracles) is counted in a second table. Judged by
the default oracle profile (centre-distance collisions). Campaigns are out-of-sample results:
reported, never used to tune a navigator.

With --write FILE the block between the two marker lines in FILE is replaced (written to a
temporary name, then renamed); without it the block is printed.
"""

from __future__ import annotations

import sys
import time
from collections import Counter
from importlib import resources
from pathlib import Path

from harness.experiments.readme_block import run_cli
from harness.campaign import CampaignConfig, run_campaign
from harness.campaign.generation_profile import Realism, load_generation_profile
from mvff.scenario import NavigatorKind

START = "<!-- realism-matrix:start (python -m harness.experiments.realism_matrix --write README.md) -->"
END = "<!-- realism-matrix:end -->"
PROFILE = "generation_realism.toml"
NAVIGATORS = (NavigatorKind.MVFF, NavigatorKind.SBMPC)
MIN_PASSING_NM = 0.5


def variants() -> dict[str, Realism | None]:
    realism = load_generation_profile(Path(str(resources.files("harness.data").joinpath(PROFILE)))).realism
    return {
        "none": None,
        "current": Realism(current=realism.current),
        "sensor noise": Realism(sensors=realism.sensors),
        "current + sensor noise": Realism(current=realism.current, sensors=realism.sensors),
        "reactive": Realism(reactive=realism.reactive),
    }


def build(count: int, workers: int) -> str:
    rows = []
    for nav in NAVIGATORS:
        for label, realism in variants().items():
            config = CampaignConfig(profile="ci", count=count, navigators=(nav,), workers=workers, realism=realism)
            start = time.perf_counter()
            result = run_campaign(config)
            wall = time.perf_counter() - start
            s = result.summaries
            failing = Counter(o.name for r in s for o in r.oracles if not o.passed)
            top = ", ".join(f"{name} {n}" for name, n in failing.most_common(3)) or "none"
            near = sum(r.min_dist_nm is not None and r.min_dist_nm < MIN_PASSING_NM for r in s)
            rows.append(f"| {nav.value} | {label} | {len(s)} | {sum(r.passed for r in s)} | "
                        f"{sum(r.collision for r in s)} | {near} | {top} | {result.name}, {wall:.0f} s |")
            print(rows[-1], file=sys.stderr, flush=True)
    lines = [START, "",
             f"The ci campaign's {count} encounters (seed 0, every kind) per navigator and realism factor "
             f"(`python -m harness.experiments.realism_matrix --count {count} --workers {workers}`; factors "
             f"from `harness/data/generation_realism.toml`, default oracle profile):", "",
             "| navigator | realism | runs | passing every oracle | collisions | min dist < 0.5 nm | "
             "most failed oracles (runs failing them) | campaign, wall time |",
             "|---|---|---:|---:|---:|---:|---|---|", *rows, "", END]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    return run_cli(argv, description=__doc__.splitlines()[0], build=build, start=START, end=END,
                   default_count=70, count_help="encounters per campaign (default 70, the ci campaign)")


if __name__ == "__main__":
    raise SystemExit(main())
