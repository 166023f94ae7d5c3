"""What nights store on disk, by part, and the year it projects to (issue 23: at most 20 MB per
night and navigator, at most 30 GB for a year of four navigators): the generated block of
docs/lean_nightly.md, from nights passed as arguments.

Run: `python -m harness.experiments.night_storage NIGHT_DIR [NIGHT_DIR ...] [--write docs/lean_nightly.md]`
(also `python -m benchmarks.night_storage NIGHT_DIR ...`, which prints the same table).

Each NIGHT_DIR is one `mvff nightly` night (the directory holding night.json). The table has one
row per night (its navigator from night.json): the bytes on disk of the runs, steps and
target_steps tables, the MCAP recordings (the generated campaign's and the suites' apart, with
their counts), the witness labels, the report (index.html and the scenario files beside it),
comparison.json, junit.xml, the rest, and the total; then the year: 365 nights of the
navigators given (a navigator given twice counts with its mean; fewer than four are projected
to four at their mean). It reads sizes only; it runs nothing. Nights are measured, so this
generator needs them: `make docs` (harness.experiments.docs_blocks) skips it and says so.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from harness.experiments.readme_block import stamp, print_or_write

__all__ = ["END", "NEEDS", "START", "main", "night_sizes", "render"]

START = "<!-- night-storage:start (python -m harness.experiments.night_storage --write docs/lean_nightly.md) -->"
END = "<!-- night-storage:end -->"
NEEDS = "NIGHT_DIR ... (stored nights of `mvff nightly --profile nightly`; the nightly-time generator writes this block from the nights it runs)"
MB = 1e6
PARTS = ("runs", "steps", "target_steps")


def _bytes(paths) -> int:
    return sum(p.stat().st_size for p in paths if p.is_file())


def night_sizes(night: Path) -> dict[str, float | str]:
    """Bytes per part of one night (see the module)."""
    manifest = json.loads((night / "night.json").read_text(encoding="utf-8"))
    sizes: dict[str, float | str] = {"navigator": manifest.get("navigator") or "(scenarios' own)",
                                     "runs_n": manifest.get("headline", {}).get("runs", 0),
                                     "new_scenarios": manifest.get("changes", {}).get("new-scenario", 0)}
    dataset = night / "dataset"
    for part in PARTS:
        sizes[part] = _bytes((dataset / part).rglob("*"))
    mcap = night / "mcap"
    generated = [p for p in mcap.rglob("*.mcap") if not p.parent.name.startswith("suite-")]
    suites = [p for p in mcap.rglob("*.mcap") if p.parent.name.startswith("suite-")]
    sizes.update(mcap_generated=_bytes(generated), mcap_generated_n=len(generated),
                 mcap_suites=_bytes(suites), mcap_suites_n=len(suites))
    sizes["witness"] = _bytes((night / "witness").rglob("*")) + _bytes((dataset / "witness").rglob("*"))
    sizes["page"] = _bytes([night / "report" / "index.html"])
    sizes["report"] = _bytes((night / "report").rglob("*"))
    sizes["comparison"] = _bytes([night / "comparison.json"])
    sizes["junit"] = _bytes([night / "junit.xml"])
    sizes["total"] = _bytes(night.rglob("*"))
    counted = sum(sizes[k] for k in (*PARTS, "mcap_generated", "mcap_suites", "witness", "report", "comparison",
                                     "junit"))
    sizes["other"] = sizes["total"] - counted
    return sizes


def render(nights: list[Path]) -> str:
    rows = [night_sizes(n) for n in nights]
    lines = ["| navigator | runs | runs table MB | steps MB | target_steps MB | recordings, generated | "
             "recordings, suites | witness MB | report MB (its page) | comparison MB (new scenarios) | junit MB | "
             "other MB | **total MB** |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(
            f"| {r['navigator']} | {r['runs_n']:,} | {r['runs'] / MB:.1f} | {r['steps'] / MB:.1f} | "
            f"{r['target_steps'] / MB:.1f} | {r['mcap_generated_n']}: {r['mcap_generated'] / MB:.1f} MB | "
            f"{r['mcap_suites_n']}: {r['mcap_suites'] / MB:.1f} MB | {r['witness'] / MB:.1f} | "
            f"{r['report'] / MB:.2f} ({r['page'] / MB:.2f}) | {r['comparison'] / MB:.2f} ({r['new_scenarios']:,}) | "
            f"{r['junit'] / MB:.2f} | {r['other'] / MB:.2f} | **{r['total'] / MB:.1f}** |")
    by_nav: dict[str, list[float]] = {}
    for r in rows:
        by_nav.setdefault(str(r["navigator"]), []).append(float(r["total"]))
    per_night = sum(sum(v) / len(v) for v in by_nav.values())
    lines += ["", f"A year of these {len(by_nav)} navigator(s), one night each a day: 365 x "
                  f"{per_night / MB:.1f} MB = **{365 * per_night / 1e9:.1f} GB**"
                  + (f"; four navigators at their mean, {per_night / len(by_nav) / MB:.1f} MB a night: "
                     f"**{365 * 4 * per_night / len(by_nav) / 1e9:.1f} GB**" if len(by_nav) != 4 else "") + "."]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("nights", nargs="*", type=Path, metavar="NIGHT_DIR")
    parser.add_argument("--workers", type=int, default=1, help="unused (every generator takes it)")
    parser.add_argument("--write", type=Path, metavar="FILE", help="replace the marked block in FILE")
    args = parser.parse_args(argv)
    if not args.nights:
        parser.error(f"needs {NEEDS}")       # exit 2
    bad = [n for n in args.nights if not (n / "night.json").is_file()]
    if bad:
        parser.error(f"{bad[0]}: not a night directory (no night.json)")
    command = "python -m harness.experiments.night_storage " + " ".join(
        f"<{night_sizes(n)['navigator']} night>" for n in args.nights) + (f" --write {args.write}" if args.write else "")
    block = "\n".join([START, "", stamp(command), "", render(args.nights), "", END])
    return print_or_write(block, args.write, START, END)


if __name__ == "__main__":
    raise SystemExit(main())
