"""The generator's witness rate per encounter kind: the share of generated encounters for which
some `manoeuvre` of the witness family passes every oracle (harness.witness).

Two steps, so a long measurement survives interruptions and can run in several processes:

    python -m harness.experiments.witness_rates measure STATE --profile nightly --count 2000 [--part I/N]
    python -m harness.experiments.witness_rates table STATE --profile nightly --count 2000 [--write FILE]

`measure` searches the campaign's encounters (`mvff campaign --profile P --count N`, seed 0 unless
--seed; own navigator set aside; default oracle profile and rule base) in chunks of --chunk
encounters; each chunk's results go to `STATE/<campaign>-<first index>.json` (atomically), and a
chunk whose file exists is skipped (said on stderr): a rerun resumes. `--part I/N` takes chunks
I, I+N, ... so N processes share the work. Each chunk records the generator version it was
measured with; `table` refuses chunks of another version.

`table` prints the markdown block (per kind: encounters, with a witness, rate, candidates; the
oracles the closest candidate of each miss fails; every miss by id), stamped with the commit,
the date and the CPU seconds of the search, or replaces the block between
`<!-- witness-rates:<profile> -->` and `<!-- /witness-rates:<profile> -->` in FILE. Exit 2 when
chunks are missing (the block names how many).
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

from harness.atomic_files import write_text_atomic
from harness.encounters.situation import GENERATOR_VERSION
from harness.experiments.readme_block import write_block
from mvff.errors import InputError

__all__ = ["main", "measure", "table"]

DEFAULT_CHUNK = 70


def _config(profile: str, count: int, seed: int):
    from harness.campaign import CampaignConfig

    return CampaignConfig(profile=profile, count=count, seed=seed, navigators=("mvff",), workers=1)


def _chunk_path(state: Path, config, start: int) -> Path:
    return state / f"{config.profile.value}-s{config.seed}-n{config.count}-{start:05d}.json"


def _parse_part(text: str) -> tuple[int, int]:
    try:
        i, n = (int(x) for x in text.split("/"))
    except ValueError:
        raise InputError("--part", "part", "I/N with 0 <= I < N", text) from None
    if not 0 <= i < n:
        raise InputError("--part", "part", "I/N with 0 <= I < N", text)
    return i, n


def measure(state: Path, profile: str, count: int, seed: int, chunk: int, part: tuple[int, int]) -> int:
    from harness.campaign.generate import encounter_kind, generate_scenarios
    from harness.pipeline import HarnessContext
    from harness.witness import search_witnesses

    config = _config(profile, count, seed)
    ctx = HarnessContext.default()
    state.mkdir(parents=True, exist_ok=True)
    starts = list(range(0, count, chunk))[part[0]::part[1]]
    encounters = None
    skipped = 0
    for start in starts:
        path = _chunk_path(state, config, start)
        if path.exists():
            skipped += 1
            continue
        if encounters is None:
            encounters = config.encounters()
        idx = list(range(start, min(start + chunk, count)))
        scenarios = generate_scenarios([encounters[k] for k in idx], "mvff")
        c0 = time.process_time()
        results = search_witnesses(scenarios, ctx, not_applicable=config.not_applicable)
        cpu_s = time.process_time() - c0
        rows = [{"index": k, "kind": encounter_kind(k, config.kinds), "scenario_id": r.scenario_id,
                 "found": r.found, "n_candidates": r.n_candidates, "witness_spec": r.spec,
                 "failed_oracles": list(r.failed), "margins": json.loads(r.margins_json())}
                for k, r in zip(idx, results)]
        doc = {"generator_version": GENERATOR_VERSION, "campaign": f"{config.profile.value}-s{seed}-n{count}",
               "start": start, "cpu_s": cpu_s, "rows": rows}
        write_text_atomic(path, json.dumps(doc, indent=1, sort_keys=True))
        print(f"{path.name}: {sum(r['found'] for r in rows)}/{len(rows)} with a witness, {cpu_s:.1f} s CPU",
              file=sys.stderr)
    if skipped:
        print(f"skipped {skipped} chunks already measured in {state}", file=sys.stderr)
    return 0


def _commit() -> str:
    try:
        out = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=True)
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True,
                               text=True, check=True).stdout.strip()
        return out.stdout.strip() + (" (with uncommitted changes)" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def table(state: Path, profile: str, count: int, seed: int, chunk: int) -> tuple[str, bool]:
    """(the markdown block, complete?)."""
    config = _config(profile, count, seed)
    rows: list[dict] = []
    cpu_s = 0.0
    missing = 0
    for start in range(0, count, chunk):
        path = _chunk_path(state, config, start)
        if not path.exists():
            missing += 1
            continue
        doc = json.loads(path.read_text(encoding="utf-8"))
        if doc.get("generator_version") != GENERATOR_VERSION:
            raise InputError(str(path), "generator_version", GENERATOR_VERSION, doc.get("generator_version"))
        rows += doc["rows"]
        cpu_s += doc["cpu_s"]
    kinds = list(config.kinds)
    marker = f"witness-rates:{profile}"
    out = [f"<!-- {marker} -->",
           f"Generated by `python -m harness.experiments.witness_rates table STATE --profile {profile} --count {count}` "
           f"at commit {_commit()} on {dt.date.today().isoformat()}; generator version {GENERATOR_VERSION}; "
           f"{len(rows)} of {count} encounters measured (campaign `{config.profile.value}`, seed {seed}), "
           f"search {cpu_s:.0f} s CPU in all.", ""]
    if missing:
        out += [f"**{missing} chunks of {chunk} encounters not measured.**", ""]
    out += ["| encounter kind | encounters | with a witness | rate | candidates tried |", "|---|---:|---:|---:|---:|"]
    for kind in kinds + ["all"]:
        sel = [r for r in rows if kind == "all" or r["kind"] == kind]
        if not sel:
            continue
        n_found = sum(r["found"] for r in sel)
        name = f"**{kind}**" if kind == "all" else kind
        rate = f"{100.0 * n_found / len(sel):.1f} %"
        out.append(f"| {name} | {len(sel)} | {n_found} | {f'**{rate}**' if kind == 'all' else rate} | "
                   f"{sum(r['n_candidates'] for r in sel):,} |")
    misses = [r for r in rows if not r["found"]]
    if misses:
        groups = Counter((r["kind"], ", ".join(r["failed_oracles"])) for r in misses)
        out += ["", "What the closest candidate of each encounter without a witness fails:", "",
                "| encounter kind | oracles the closest candidate fails | encounters |", "|---|---|---:|"]
        out += [f"| {k} | {f} | {n} |" for (k, f), n in sorted(groups.items(), key=lambda kv: (kinds.index(kv[0][0]), -kv[1]))]
        out += ["", "Every encounter without a witness (index in the campaign, id, closest candidate):", ""]
        for r in sorted(misses, key=lambda r: r["index"]):
            worst = ", ".join(f"{name} {r['margins'].get(name):+.2f}" for name in r["failed_oracles"]
                              if r["margins"].get(name) is not None)
            out.append(f"- {r['index']}: `{r['scenario_id']}` ({r['kind']}): `{r['witness_spec']}` fails {worst}")
    out.append(f"<!-- /{marker} -->")
    return "\n".join(out) + "\n", missing == 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m harness.experiments.witness_rates", description=__doc__.split("\n")[0])
    parser.add_argument("step", choices=("measure", "table"))
    parser.add_argument("state", type=Path, help="directory of the per-chunk results")
    parser.add_argument("--profile", choices=("ci", "nightly"), required=True)
    parser.add_argument("--count", type=int, required=True)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--chunk", type=int, default=DEFAULT_CHUNK)
    parser.add_argument("--part", default="0/1", help="I/N: this process measures chunks I, I+N, ...")
    parser.add_argument("--write", type=Path, metavar="FILE", help="table: replace the marked block in FILE")
    args = parser.parse_args(argv)
    try:
        if args.count <= 0 or args.chunk <= 0:
            raise InputError("command line", "--count/--chunk", "positive integers", (args.count, args.chunk))
        if args.step == "measure":
            return measure(args.state, args.profile, args.count, args.seed, args.chunk, _parse_part(args.part))
        block, complete = table(args.state, args.profile, args.count, args.seed, args.chunk)
        if args.write is None:
            print(block, end="")
        else:
            marker = f"witness-rates:{args.profile}"
            write_block(args.write, block, f"<!-- {marker} -->", f"<!-- /{marker} -->\n")
        return 0 if complete else 2
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
