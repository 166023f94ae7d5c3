"""What recording every collision of a night would cost, per built-in navigator (issue 23, docs/recordings.md).

A campaign of the nightly's generated encounters (`--count`, seed 11, the ci profile's options,
nothing recorded, no steps kept) is run for each built-in navigator; its runs table gives the
collisions per navigator. A sample of each navigator's collisions (`--sample`, the first by run
id) is then recorded the way `mvff record` does (re-simulated, digest-checked, written), and
the mean size and CPU per recording project what recording every collision would cost:

    python -m benchmarks.recording_budget [--count 10000] [--sample 20] [--workers 2] [--write docs/recordings.md]

With --write, the marked block of the page is replaced (stamped: command, commit, date,
machine). CPU is user + system of this process and its children (resource.getrusage).
"""

from __future__ import annotations

import argparse
import resource
import tempfile
from pathlib import Path
from typing import Any

__all__ = ["END", "NAVIGATORS", "START", "block", "main", "measure"]

START = "<!-- recording-budget:start (python -m benchmarks.recording_budget --write docs/recordings.md) -->"
END = "<!-- recording-budget:end -->"
NAVIGATORS = ("mvff", "track-keeping", "vff", "sbmpc")
SEED = 11
NIGHT_BUDGET_MB = 20.0
# A night's parts other than its generated campaign's recordings, in MB: the largest of the steady
# nights measured in docs/lean_nightly.md (mvff and vff: 18.6 and 18.9 MB, less their 2.6 and
# 2.9 MB of generated recordings; track-keeping's was 12.5). `--rest-mb` overrides it.
REST_MB = 16.0


def _cpu_s() -> float:
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def measure(count: int, sample: int, workers: int, navigators: tuple[str, ...] = NAVIGATORS) -> dict[str, Any]:
    from harness.campaign import CampaignConfig, run_campaign
    from harness.campaign.runner import McapSelection, StepsSelection
    from harness.pipeline import HarnessContext
    from harness.storage.query import query
    from harness.storage.record import RecordingInputs, resimulate_stored, stored_runs, write_recordings
    from harness.storage.runs import mcap_file
    import json

    out: dict[str, Any] = {"count": count, "sample": sample, "navigators": {}}
    with tempfile.TemporaryDirectory() as tmp_name:
        run_dir = Path(tmp_name) / "c"
        c0 = _cpu_s()
        run_campaign(CampaignConfig(count=count, seed=SEED, navigators=navigators, workers=workers, out=run_dir,
                                    mcap=McapSelection.NONE, steps=StepsSelection.NONE), HarnessContext.default)
        out["campaign_cpu_s"] = _cpu_s() - c0
        counts = query(run_dir / "dataset", "SELECT navigator, count(*) AS runs, "
                                            "sum(CASE WHEN collision THEN 1 ELSE 0 END) AS collisions "
                                            "FROM runs GROUP BY navigator")
        for row in counts.to_dict("records"):
            nav, collisions = row["navigator"], int(row["collisions"] or 0)
            entry = {"runs": int(row["runs"]), "collisions": collisions, "recorded": 0, "kib": None,
                     "resim_cpu_ms": None, "write_cpu_ms": None}
            out["navigators"][nav] = entry
            if not collisions:
                continue
            rows = stored_runs(run_dir, where=f"navigator = '{nav}' AND collision")
            rows = rows.sort_values("run_id").head(sample)
            c0 = _cpu_s()
            done, problems = resimulate_stored(run_dir, rows.to_dict("records"))
            c1 = _cpu_s()
            if problems:
                raise next(iter(problems.values()))
            written = write_recordings([(mcap_file(run_dir, run.row["campaign"], run.row["run_id"]),
                                         RecordingInputs.of_batch(run.result, run.index),
                                         {**run.row, "oracles": json.loads(run.row["oracles_json"])}) for run in done])
            size = sum(target.stat().st_size for target in written)
            c2 = _cpu_s()
            k = len(done)
            entry.update(recorded=k, kib=size / k / 1024, resim_cpu_ms=(c1 - c0) / k * 1e3,
                         write_cpu_ms=(c2 - c1) / k * 1e3)
    return out


def render(m: dict[str, Any], rest_mb: float = REST_MB) -> list[str]:
    lines = [f"A campaign of {m['count']:,} generated encounters per navigator (seed {SEED}, nothing recorded, no "
             f"steps kept): {m['campaign_cpu_s']:.0f} CPU s. Per navigator, the first {m['sample']} collisions by "
             "run id recorded as `mvff record` does (re-simulated, digest-checked, written); their means project "
             "the cost of recording every collision of the night.", "",
             "| navigator | runs | collisions | KiB per recording | CPU ms per recording: re-simulation + writing | "
             "every collision: MB | every collision: CPU s | recordings that fit in the night* |",
             "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for nav, e in m["navigators"].items():
        if not e["collisions"]:
            lines.append(f"| {nav} | {e['runs']:,} | 0 | - | - | 0 | 0 | all (none) |")
            continue
        mb = e["collisions"] * e["kib"] / 1024
        cpu = e["collisions"] * (e["resim_cpu_ms"] + e["write_cpu_ms"]) / 1e3
        lines.append(f"| {nav} | {e['runs']:,} | {e['collisions']:,} | {e['kib']:.0f} | "
                     f"{e['resim_cpu_ms']:.0f} + {e['write_cpu_ms']:.0f} | {mb:.1f} | {cpu:.1f} | "
                     f"{int((NIGHT_BUDGET_MB - rest_mb) * 1024 / e['kib']):,} |")
    lines += ["", f"*: recordings of this size in the {NIGHT_BUDGET_MB - rest_mb:.1f} MB that a "
              f"{NIGHT_BUDGET_MB:.0f} MB night leaves once its other parts ({rest_mb:.1f} MB: runs table, the kept "
              "steps, the suites' recordings, report; docs/lean_nightly.md) are stored."]
    return lines


def block(m: dict[str, Any], command: str, rest_mb: float = REST_MB) -> str:
    from harness.experiments.readme_block import stamp

    return "\n".join([START, "", stamp(command), "", *render(m, rest_mb), "", END])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--count", type=int, default=10000, help="generated encounters (default 10000, a night)")
    parser.add_argument("--sample", type=int, default=20, help="collisions recorded per navigator (default 20)")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--navigator", action="append", choices=NAVIGATORS, help="only these (repeatable)")
    parser.add_argument("--rest-mb", type=float, default=REST_MB,
                        help=f"MB of a night besides its campaign's recordings (default {REST_MB})")
    parser.add_argument("--write", type=Path, metavar="FILE", help="replace the marked block in FILE")
    args = parser.parse_args(argv)
    navigators = tuple(args.navigator) if args.navigator else NAVIGATORS
    m = measure(args.count, args.sample, args.workers, navigators)
    if args.write is None:
        print("\n".join(render(m, args.rest_mb)))
        return 0
    from harness.experiments.readme_block import print_or_write

    nav_args = "".join(f" --navigator {n}" for n in args.navigator or ())
    command = (f"python -m benchmarks.recording_budget --count {args.count} --sample {args.sample} "
               f"--workers {args.workers}{nav_args} --rest-mb {args.rest_mb} --write {args.write}")
    return print_or_write(block(m, command, args.rest_mb), args.write, START, END)


if __name__ == "__main__":
    raise SystemExit(main())
