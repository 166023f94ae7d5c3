"""docs/search.md: search against random sampling at an equal budget, the border table and the
failure maps, generated from stored output only and stamped with the commit and date.

    python -m harness.search.docs --pair NAV SEARCH_DIR RANDOM_DIR [--pair ...] \
        [--borders BORDERS_DIR] [--time-log LABEL FILE ...] [--command TEXT ...] --out docs/search.md

SEARCH_DIR is an `mvff search --out` directory, RANDOM_DIR an `mvff campaign --out` directory
of the same navigator and run count; both are read back from their stored runs tables
(`harness.search.report.count_findings` counts them the same way). CPU seconds are read from
`/usr/bin/time -v` logs of the commands that produced the directories.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from pathlib import Path

from harness.campaign.summary import summary_from_row
from harness.stamps import stamp
from harness.search.report import FindingCounts, count_findings
from mvff.errors import InputError

__all__ = ["main", "stored_summaries"]


def _single_campaign(dataset: Path) -> str:
    from harness.storage import query

    names = sorted(set(query(dataset, "SELECT DISTINCT campaign FROM runs")["campaign"]))
    if len(names) != 1:
        raise InputError(str(dataset), "campaign", "a directory holding one campaign", names)
    return names[0]


def stored_summaries(run_dir: Path, navigator: str) -> tuple[str, list]:
    """(campaign name, RunSummary of each stored own-ship run of the navigator)."""
    from harness.storage import query

    dataset = Path(run_dir) / "dataset"
    campaign = _single_campaign(dataset)
    rows = query(dataset, "SELECT run_id, scenario_id, navigator, encounter, collision, min_dist_nm, colregs_score, "
                          f"oracles_json FROM runs WHERE campaign = '{campaign}' ORDER BY run_id")
    out = [summary_from_row(r, index=i, kind=str(r["encounter"]), encounter=str(r["encounter"]),
                            navigator=str(r["navigator"]), scenario_id=str(r["scenario_id"]))
           for i, r in enumerate(rows.to_dict("records")) if str(r["navigator"]) == navigator]
    return campaign, out


def _cpu_s(path: Path) -> float | None:
    text = Path(path).read_text(encoding="utf-8", errors="replace")
    user = re.search(r"User time \(seconds\): ([0-9.]+)", text)
    system = re.search(r"System time \(seconds\): ([0-9.]+)", text)
    return float(user[1]) + float(system[1]) if user and system else None


def _rate(c: FindingCounts, n: int) -> str:
    return f"{n} ({n / c.runs:.3f}/run)" if c.runs else str(n)


def _ratio(a: FindingCounts, na: int, b: FindingCounts, nb: int) -> str:
    ra, rb = na / a.runs if a.runs else 0.0, nb / b.runs if b.runs else 0.0
    if rb == 0:
        return "inf" if ra > 0 else "-"
    return f"{ra / rb:.2f}x"


def _pair_section(nav: str, search_dir: Path, random_dir: Path) -> tuple[list[str], FindingCounts]:
    s_name, s_runs = stored_summaries(search_dir, nav)
    r_name, r_runs = stored_summaries(random_dir, nav)
    s, r = count_findings(s_runs), count_findings(r_runs)
    partial = "" if (Path(search_dir) / "trials.parquet").exists() else \
        f" (unfinished search: the {len(s_runs)} runs stored when this page was generated)"
    lines = [f"### {nav}: search `{s_name}` against random `{r_name}`{partial}", "",
             "| | search | random | search / random (per run) |", "|---|---:|---:|---:|",
             f"| runs | {s.runs} | {r.runs} | |",
             f"| failed runs (any oracle) | {_rate(s, s.failed_runs)} | {_rate(r, r.failed_runs)} | "
             f"{_ratio(s, s.failed_runs, r, r.failed_runs)} |",
             f"| collisions | {_rate(s, s.collisions)} | {_rate(r, r.collisions)} | "
             f"{_ratio(s, s.collisions, r, r.collisions)} |",
             f"| near misses (< 0.25 nm, no collision) | {_rate(s, s.near_misses)} | {_rate(r, r.near_misses)} | "
             f"{_ratio(s, s.near_misses, r, r.near_misses)} |"]
    for name in sorted(set(s.by_oracle) | set(r.by_oracle)):
        a, b = s.by_oracle.get(name, 0), r.by_oracle.get(name, 0)
        lines.append(f"| runs failing {name} | {_rate(s, a)} | {_rate(r, b)} | {_ratio(s, a, r, b)} |")
    lines += [f"| closest pass (nm) | {s.closest_nm:.3f} | {r.closest_nm:.3f} | |",
              f"| most severe run | {s.worst} | {r.worst} | |", ""]
    ratio = _ratio(s, s.failed_runs, r, r.failed_runs)
    five = [name for name in sorted(set(s.by_oracle) | set(r.by_oracle))
            if s.by_oracle.get(name, 0) / s.runs >= 5 * r.by_oracle.get(name, 0) / r.runs and s.by_oracle.get(name, 0)]
    lines += [f"Failed runs per run, search against random: {ratio} (the issue asks for 5x: "
              f"{'met' if ratio == 'inf' or (ratio != '-' and float(ratio[:-1]) >= 5) else 'not met'}). "
              f"Oracles failed at least 5x as often per run by the search: {', '.join(five) or 'none'}"
              + (f"; collisions {_ratio(s, s.collisions, r, r.collisions)}" if s.collisions or r.collisions else "")
              + ".", ""]
    return lines, s, s.runs


def _maps(nav: str, search_dir: Path, random_dir: Path, figures: Path, rel: str, runs: int) -> list[str]:
    import pandas as pd

    from harness.search.failure_map import search_points, stored_points, write_failure_map
    from harness.search.runner import TRIALS_PARQUET
    from harness.storage.runs import load_stored_runs

    if not (Path(search_dir) / TRIALS_PARQUET).exists():
        return [f"(no failure map: {nav}'s search had not finished, its trials.parquet is written at the end)", ""]
    trials = pd.read_parquet(Path(search_dir) / TRIALS_PARQUET)
    searched = search_points(trials)
    random_points = stored_points(load_stored_runs(random_dir).runs)
    random_points = [p for p in random_points if p.navigator == nav]
    a = write_failure_map(figures / f"search-map-{nav}-n{runs}.png", searched, f"{nav}: search (every point searched)")
    b = write_failure_map(figures / f"random-map-{nav}-n{runs}.png", random_points, f"{nav}: random campaign, searched "
                          "failures crossed", marked=[p for p in searched if p.navigator == nav])
    return [f"![{nav} search failure map]({rel}/{a.name})", "", f"![{nav} random failure map]({rel}/{b.name})", ""]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m harness.search.docs", description=__doc__.split("\n\n")[0])
    parser.add_argument("--pair", nargs=3, action="append", default=[], metavar=("NAV", "SEARCH_DIR", "RANDOM_DIR"))
    parser.add_argument("--borders", type=Path, metavar="DIR", help="an mvff borders --out directory")
    parser.add_argument("--time-log", nargs=2, action="append", default=[], metavar=("LABEL", "FILE"))
    parser.add_argument("--command", action="append", default=[], metavar="TEXT", help="a command that was run")
    parser.add_argument("--sampler-bench", type=Path, metavar="FILE",
                        help="the table printed by python -m benchmarks.search_sampler")
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args(argv)
    try:
        figures = args.out.parent / "figures"
        lines = ["# Searching for failures: mvff search, role borders, failure maps", "",
                 stamp(f"python -m harness.search.docs --out {args.out.name}"),
                 "From stored output (out-of-sample: no navigator parameter was changed for these runs). "
                 "Regenerate with the commands below.", "",
                 "`mvff search` drives optuna's TPE sampler (seeded, one simulator batch per generation; the population "
                 "is the campaign name's -p) over the generator's encounter parameters toward the most severe runs of "
                 "`harness/severity.py`; the random baseline is `mvff campaign` with the same run count, kinds "
                 "and seed. Failures are counted per run (a run failing several oracles counts once per oracle "
                 "in the oracle rows, once in 'failed runs').", ""]
        if args.command:
            lines += ["Commands:", "", "```", *args.command, "```", ""]
        for nav, sdir, rdir in args.pair:
            section, s, runs = _pair_section(nav, Path(sdir), Path(rdir))
            lines += section
            if nav == "sbmpc":
                found = s.collisions + s.near_misses
                lines += [f"SB-MPC: the search found {s.collisions} collision(s) and {s.near_misses} pass(es) inside "
                          f"0.25 nm in {s.runs} runs; closest pass {s.closest_nm:.3f} nm (run {s.closest_run})."
                          + ("" if found else " None was found."), ""]
            lines += _maps(nav, Path(sdir), Path(rdir), figures, "figures", runs)
        if args.time_log:
            lines += ["CPU seconds (user + system, `/usr/bin/time -v`; the machine was shared, so wall times are "
                      "not speeds):", "", "| run | CPU s |", "|---|---:|"]
            for label, path in args.time_log:
                cpu = _cpu_s(Path(path))
                lines.append(f"| {label} | {'-' if cpu is None else f'{cpu:.1f}'} |")
            lines.append("")
        if args.sampler_bench is not None:
            lines += ["## What the search's CPU goes to", "",
                      "`python -m benchmarks.search_sampler` (the sampler alone: asking, building the encounters and "
                      "telling a pseudo-random value, no simulation; both samplers in one run). TPE's cost per "
                      "trial grows with the trials it has seen, so at 2,000 runs it, not the simulator, is most of "
                      "a search's CPU (compare the CPU table above with the random campaign's).", "",
                      args.sampler_bench.read_text(encoding="utf-8").strip(), ""]
        if args.borders is not None:
            table = (args.borders / "borders.md").read_text(encoding="utf-8")
            lines += ["## Verdicts on both sides of each role border", "",
                      "`mvff borders`: encounters drawn just either side of each classifier threshold (within "
                      "2 deg, or 0.1 nm for the DCPA risk gate; side = the classifier's type at the start). "
                      "'passed' = runs passing every applicable oracle.", "", table, ""]
        from harness.atomic_files import write_text_atomic

        write_text_atomic(args.out, "\n".join(lines).rstrip() + "\n")
        print(f"wrote {args.out}")
        return 0
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
