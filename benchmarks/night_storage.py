"""What nights store on disk, by part, and the year it projects to (issue 23: at most 20 MB per
night and navigator, at most 30 GB for a year of four navigators).

    python -m benchmarks.night_storage NIGHT_DIR [NIGHT_DIR ...] [--label TEXT]

Each NIGHT_DIR is one `mvff nightly` night (the directory holding night.json). Printed: a
markdown table, one row per night (its navigator from night.json), with the bytes on disk of the
runs, steps and target_steps tables, the MCAP recordings (the generated campaign's and the
suites' apart, with their counts), the witness labels, the report and the rest, and the total;
then the year: 365 nights of the navigators given (each night's total once per navigator; a
navigator given twice counts with its mean). The table is stamped with the commit of this
checkout and the date. It reads sizes only; it runs nothing.
"""

from __future__ import annotations

import argparse
import json
import subprocess
from datetime import datetime, timezone
from pathlib import Path

MB = 1e6
PARTS = ("runs", "steps", "target_steps")


def _bytes(paths) -> int:
    return sum(p.stat().st_size for p in paths if p.is_file())


def night_sizes(night: Path) -> dict[str, float]:
    """Bytes per part of one night (see the module)."""
    manifest = json.loads((night / "night.json").read_text(encoding="utf-8"))
    sizes: dict[str, float] = {"navigator": manifest.get("navigator") or "(scenarios' own)",
                               "runs_n": manifest.get("headline", {}).get("runs", 0)}
    dataset = night / "dataset"
    for part in PARTS:
        sizes[part] = _bytes((dataset / part).rglob("*"))
    mcap = night / "mcap"
    generated = [p for p in mcap.rglob("*.mcap") if not p.parent.name.startswith("suite-")]
    suites = [p for p in mcap.rglob("*.mcap") if p.parent.name.startswith("suite-")]
    sizes.update(mcap_generated=_bytes(generated), mcap_generated_n=len(generated),
                 mcap_suites=_bytes(suites), mcap_suites_n=len(suites))
    sizes["witness"] = _bytes((night / "witness").rglob("*")) + _bytes((dataset / "witness").rglob("*"))
    sizes["report"] = _bytes((night / "report").rglob("*"))
    sizes["total"] = _bytes(night.rglob("*"))
    counted = sum(sizes[k] for k in (*PARTS, "mcap_generated", "mcap_suites", "witness", "report"))
    sizes["other"] = sizes["total"] - counted
    return sizes


def _commit() -> str:
    here = Path(__file__).resolve().parents[1]
    try:
        out = subprocess.run(["git", "-C", str(here), "rev-parse", "--short", "HEAD"], capture_output=True,
                             text=True, check=False)
    except OSError:
        return "unknown"
    return out.stdout.strip() or "unknown (not a git checkout)"


def render(nights: list[Path], label: str | None) -> str:
    rows = [night_sizes(n) for n in nights]
    lines = [f"Night storage{f' ({label})' if label else ''}: commit {_commit()}, "
             f"{datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC (`python -m benchmarks.night_storage`).", "",
             "| navigator | runs | runs table MB | steps MB | target_steps MB | recordings, generated | "
             "recordings, suites | witness MB | report MB | other MB | **total MB** |",
             "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        lines.append(
            f"| {r['navigator']} | {r['runs_n']:,} | {r['runs'] / MB:.1f} | {r['steps'] / MB:.1f} | "
            f"{r['target_steps'] / MB:.1f} | {r['mcap_generated_n']}: {r['mcap_generated'] / MB:.1f} MB | "
            f"{r['mcap_suites_n']}: {r['mcap_suites'] / MB:.1f} MB | {r['witness'] / MB:.1f} | "
            f"{r['report'] / MB:.1f} | {r['other'] / MB:.1f} | **{r['total'] / MB:.1f}** |")
    by_nav: dict[str, list[float]] = {}
    for r in rows:
        by_nav.setdefault(r["navigator"], []).append(r["total"])
    per_night = sum(sum(v) / len(v) for v in by_nav.values())
    lines += ["", f"A year of these {len(by_nav)} navigator(s), one night each a day: 365 x "
                  f"{per_night / MB:.1f} MB = **{365 * per_night / 1e9:.1f} GB**"
                  + (f" (four navigators at their mean, {per_night / len(by_nav) / MB:.1f} MB a night: "
                     f"{365 * 4 * per_night / len(by_nav) / 1e9:.1f} GB)" if len(by_nav) != 4 else "") + "."]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("nights", nargs="+", type=Path, metavar="NIGHT_DIR")
    parser.add_argument("--label", help="a word on what was measured, printed in the title")
    args = parser.parse_args(argv)
    bad = [n for n in args.nights if not (n / "night.json").is_file()]
    if bad:
        parser.error(f"{bad[0]}: not a night directory (no night.json)")   # exit 2
    print(render(args.nights, args.label))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
