"""The realism matrix of docs/realism.md: each navigator with and without current, sensor noise and targets
that navigate.

Run: `python -m harness.experiments.realism_matrix [--count 70] [--workers 2] [--write docs/realism.md]`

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

import json
import sys
import tempfile
import time
from collections import Counter
from importlib import resources
from pathlib import Path

from harness.experiments.readme_block import run_cli
from harness.campaign import CampaignConfig, run_campaign
from harness.campaign.runner import DATASET_DIR
from harness.campaign.generation_profile import Realism, load_generation_profile
from mvff.scenario import NavigatorKind

START = "<!-- realism-matrix:start (python -m harness.experiments.realism_matrix --write docs/realism.md) -->"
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


def _row(cells: list[object]) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def _most_failed(oracle_lists: list[list[tuple[str, bool]]]) -> str:
    """The three oracles most runs fail, each with its count of runs (an oracle judged per target
    counts once per run)."""
    failing = Counter(name for oracles in oracle_lists for name in {n for n, passed in oracles if not passed})
    return ", ".join(f"{name} {n}" for name, n in failing.most_common(3)) or "none"


def _target_runs(dataset: Path, campaign: str) -> list[dict]:
    """The stored runs of a campaign that are navigating targets' views (`view_of` set)."""
    from harness.storage import query

    runs = query(dataset, f"SELECT scenario_json, passed, collision, min_dist_nm, oracles_json FROM runs "
                          f"WHERE campaign = '{campaign}'").to_dict("records")
    return [r for r in runs if json.loads(r["scenario_json"]).get("view_of") is not None]


def measure(nav: str, label: str, realism: Realism | None, count: int, workers: int
            ) -> tuple[str, str | None]:
    """One campaign of the matrix: own ship's row and, under a reactive factor, the targets' row."""
    reactive = realism is not None and realism.reactive is not None
    with tempfile.TemporaryDirectory() as tmp:
        # Own ship's runs come back as summaries; the targets' runs only as stored runs.
        out = Path(tmp) if reactive else None
        config = CampaignConfig(profile="ci", count=count, navigators=(nav,), workers=workers,
                                realism=realism, out=out, mcap="none")
        start = time.perf_counter()
        result = run_campaign(config)
        wall = time.perf_counter() - start
        views = _target_runs(out / DATASET_DIR, result.name) if reactive else []
    s = result.summaries
    top = _most_failed([[(o.name, o.passed) for o in r.oracles] for r in s])
    near = sum(r.min_dist_nm is not None and r.min_dist_nm < MIN_PASSING_NM for r in s)
    row = _row([nav, label, len(s), sum(r.passed for r in s), sum(r.collision for r in s),
                near, top, f"{result.name}, {wall:.0f} s"])
    print(row, file=sys.stderr, flush=True)
    if not reactive:
        return row, None
    top = _most_failed([[(o["name"], o["passed"]) for o in json.loads(v["oracles_json"])] for v in views])
    near = sum(v["min_dist_nm"] == v["min_dist_nm"] and v["min_dist_nm"] < MIN_PASSING_NM for v in views)
    target_row = _row([nav, label, len(views), sum(bool(v["passed"]) for v in views),
                       sum(bool(v["collision"]) for v in views), near, top])
    print(target_row, file=sys.stderr, flush=True)
    return row, target_row


def measure_cases(cases, count: int, workers: int) -> tuple[list[str], list[str]]:
    """Own ship's rows and the navigating targets' rows of (navigator, label, realism) cases."""
    rows, target_rows = [], []
    for nav, label, realism in cases:
        row, target_row = measure(nav, label, realism, count, workers)
        rows.append(row)
        if target_row is not None:
            target_rows.append(target_row)
    return rows, target_rows


def tables(rows: list[str], target_rows: list[str], target_intro: str, target_column: str) -> list[str]:
    """The own-ship table, then `target_intro` and the targets' table (first column `target_column`)."""
    return ["| navigator | realism | runs | passing every oracle | collisions | min dist < 0.5 nm | "
            "most failed oracles (runs failing them) | campaign, wall time |",
            "|---|---|---:|---:|---:|---:|---|---|", *rows, "", target_intro, "",
            f"| {target_column} | realism | target runs | passing every oracle | collisions | min dist < 0.5 nm | "
            "most failed oracles (runs failing them) |",
            "|---|---|---:|---:|---:|---:|---|", *target_rows, ""]


def build(count: int, workers: int) -> str:
    rows, target_rows = measure_cases([(nav.value, label, realism) for nav in NAVIGATORS
                                       for label, realism in variants().items()], count, workers)
    return "\n".join([
             START, "",
             f"The ci campaign's {count} encounters (seed 0, every kind) per navigator and realism factor "
             f"(`python -m harness.experiments.realism_matrix --count {count} --workers {workers}`; factors "
             f"from `harness/data/generation_realism.toml`, default oracle profile). Own ship's runs; under "
             f"`reactive` every moving target navigates with own ship's navigator:", "",
             *tables(rows, target_rows,
                     "The navigating targets' own runs in the same campaigns (each the scenario seen from that "
                     "target, judged by the same oracles; a collision of own ship with a target counts in both "
                     "tables, one between two targets only here):", "navigator (own ship and targets)"),
             END])


def run_matrix_cli(argv, doc: str, build, start: str, end: str) -> int:
    """The command line of a realism block (this one, harness.experiments.colregs_realism)."""
    return run_cli(argv, description=doc.splitlines()[0], build=build, start=start, end=end,
                   default_count=70, count_help="encounters per campaign (default 70, the ci campaign)")


def main(argv: list[str] | None = None) -> int:
    return run_matrix_cli(argv, __doc__, build, START, END)


if __name__ == "__main__":
    raise SystemExit(main())
