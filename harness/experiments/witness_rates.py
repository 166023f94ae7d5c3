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

`recheck` searches every measured encounter without a witness again on `fine_grid()` (a rerun
rechecks only new misses); `examples --out DIR [--per-kind K]` writes the generated scenario
files of the first K misses of each kind.

`table` prints the markdown block (per kind: encounters, with a witness, rate, candidates; the
oracles the closest candidate of each miss fails; every miss by id), stamped with the commit,
the date, the machine and the CPU seconds of the search, or replaces the block between
`<!-- witness-rates-<profile>:start (...) -->` and `<!-- witness-rates-<profile>:end -->` in FILE
(docs_blocks' markers and stamp). Exit 2 when
chunks are missing (the block names how many).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter
from pathlib import Path

from harness.atomic_files import write_text_atomic
from harness.encounters.situation import GENERATOR_VERSION
from harness.experiments.readme_block import stamp, write_block
from mvff.errors import InputError

__all__ = ["main", "measure", "table"]

DEFAULT_CHUNK = 70
# Generator versions whose results stand for an encounter with the same id: version 3 differs
# from 2 only in the types of some multi-target encounters, which changes their ids; an encounter
# whose id is unchanged is the same scenario. (Version 1 had another goal under the same ids.)
REUSABLE_VERSIONS = frozenset({2})


def fine_grid():
    """A finer family than the default (more sizes, leads and holds, holds up to 40 min) for
    re-checking the encounters the default grid finds no witness for: a miss the fine grid
    turns into a witness is the family's coarseness, not the encounter."""
    from harness.witness import WitnessGrid

    return WitnessGrid(alter_sizes_deg=(30.0, 35.0, 45.0, 60.0, 75.0, 90.0),
                       give_way_leads_min=(20.0, 16.0, 12.0, 10.0, 8.0),
                       # Leads up to 10 min too: the profile's in-extremis point is TCPA 6 min
                       # *or* range 1 nm, and a slow overtaking (closing at 6 kn) reaches 1 nm
                       # at TCPA 10 min; early leads up to 40 min for the same slow closings.
                       stand_on_leads_min=(10.0, 9.0, 8.0, 7.0, 5.9, 5.5, 4.5, 3.5, 3.1),
                       stand_on_early_leads_min=(40.0, 30.0, 26.0, 22.0, 16.0),
                       stand_on_early_sizes_deg=(10.0, 15.0, 25.0),
                       hold_times_min=(6.0, 12.0, 16.0, 20.0, 30.0, 40.0),
                       speed_factors=(0.5, 0.2))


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
    reused = 0
    for start in starts:
        path = _chunk_path(state, config, start)
        old: dict[int, dict] = {}
        old_cpu_s = 0.0
        if path.exists():
            doc = json.loads(path.read_text(encoding="utf-8"))
            if doc.get("generator_version") == GENERATOR_VERSION:
                skipped += 1
                continue
            if doc.get("generator_version") in REUSABLE_VERSIONS:
                old = {r["index"]: r for r in doc["rows"]}
                old_cpu_s = doc["cpu_s"]
        if encounters is None:
            encounters = config.encounters()
        idx = list(range(start, min(start + chunk, count)))
        scenarios = generate_scenarios([encounters[k] for k in idx], "mvff")
        # An older version's row stands when its encounter is the same (same id; see REUSABLE_VERSIONS).
        keep = {k: old[k] for k, s in zip(idx, scenarios) if k in old and old[k]["scenario_id"] == s.id}
        todo = [(k, s) for k, s in zip(idx, scenarios) if k not in keep]
        reused += len(keep)
        c0 = time.process_time()
        results = search_witnesses([s for _, s in todo], ctx, not_applicable=config.not_applicable) if todo else []
        cpu_s = time.process_time() - c0
        new_rows = {k: {"index": k, "kind": encounter_kind(k, config.kinds), "scenario_id": r.scenario_id,
                        "found": r.found, "n_candidates": r.n_candidates, "witness_spec": r.spec,
                        "failed_oracles": list(r.failed), "margins": json.loads(r.margins_json())}
                    for (k, _), r in zip(todo, results)}
        rows = [keep.get(k) or new_rows[k] for k in idx]
        doc = {"generator_version": GENERATOR_VERSION, "campaign": f"{config.profile.value}-s{seed}-n{count}",
               "start": start, "cpu_s": cpu_s + (old_cpu_s if keep else 0.0), "rows": rows}
        write_text_atomic(path, json.dumps(doc, indent=1, sort_keys=True))
        print(f"{path.name}: {sum(r['found'] for r in rows)}/{len(rows)} with a witness "
              f"({len(todo)} searched, {len(keep)} kept from an earlier version), {cpu_s:.1f} s CPU",
              file=sys.stderr)
    if reused:
        print(f"kept {reused} results of an earlier generator version whose encounters did not change",
              file=sys.stderr)
    if skipped:
        print(f"skipped {skipped} chunks already measured in {state}", file=sys.stderr)
    return 0


def _recheck_path(state: Path, config) -> Path:
    return state / f"{config.profile.value}-s{config.seed}-n{config.count}-recheck.json"


def _load_rows(state: Path, config, chunk: int) -> tuple[list[dict], float, int]:
    rows: list[dict] = []
    cpu_s = 0.0
    missing = 0
    for start in range(0, config.count, chunk):
        path = _chunk_path(state, config, start)
        if not path.exists():
            missing += 1
            continue
        doc = json.loads(path.read_text(encoding="utf-8"))
        if doc.get("generator_version") != GENERATOR_VERSION:
            raise InputError(str(path), "generator_version", GENERATOR_VERSION, doc.get("generator_version"))
        rows += doc["rows"]
        cpu_s += doc["cpu_s"]
    return rows, cpu_s, missing


RECHECK_GROUP = 8


def _load_recheck(state: Path, config) -> dict[int, dict]:
    out: dict[int, dict] = {}
    for p in sorted(state.glob(f"{_recheck_path(state, config).stem}-*.json")):
        doc = json.loads(p.read_text(encoding="utf-8"))
        if doc.get("generator_version") != GENERATOR_VERSION:
            raise InputError(str(p), "generator_version", GENERATOR_VERSION, doc.get("generator_version"))
        out.update({r["index"]: r for r in doc["rows"]})
    return out


def _recheck_cpu(state: Path, config) -> list[float]:
    return [json.loads(p.read_text(encoding="utf-8"))["cpu_s"]
            for p in sorted(state.glob(f"{_recheck_path(state, config).stem}-*.json"))]


def recheck(state: Path, profile: str, count: int, seed: int, chunk: int, part: tuple[int, int] = (0, 1)) -> int:
    """Search every measured encounter without a witness again with `fine_grid()`, in groups of
    RECHECK_GROUP stored as STATE/<campaign>-recheck-<first index>.json when done; a rerun
    rechecks only the misses not stored yet; `part` I/N takes groups I, I+N, ..."""
    from harness.campaign.generate import generate_scenarios
    from harness.pipeline import HarnessContext
    from harness.witness import search_witnesses

    config = _config(profile, count, seed)
    rows, _, missing = _load_rows(state, config, chunk)
    if missing:
        print(f"note: {missing} chunks not measured yet; rechecking the misses of the others", file=sys.stderr)
    seen = set(_load_recheck(state, config))
    all_misses = [r for r in sorted(rows, key=lambda r: r["index"]) if not r["found"]]
    groups = [all_misses[g:g + RECHECK_GROUP] for g in range(0, len(all_misses), RECHECK_GROUP)][part[0]::part[1]]
    todo = [g for g in groups if not {r["index"] for r in g} <= seen]
    if len(todo) < len(groups):
        print(f"skipped {len(groups) - len(todo)} groups rechecked already", file=sys.stderr)
    if not todo:
        return 0
    encounters = config.encounters()
    ctx = HarnessContext.default()
    stem = _recheck_path(state, config).stem
    for group in todo:
        scenarios = generate_scenarios([encounters[r["index"]] for r in group], "mvff")
        c0 = time.process_time()
        results = search_witnesses(scenarios, ctx, fine_grid(), not_applicable=config.not_applicable)
        cpu_s = time.process_time() - c0
        out = [{"index": r["index"], "scenario_id": w.scenario_id, "found": w.found, "n_candidates": w.n_candidates,
                "witness_spec": w.spec, "failed_oracles": list(w.failed), "margins": json.loads(w.margins_json())}
               for r, w in zip(group, results)]
        write_text_atomic(state / f"{stem}-{group[0]['index']:05d}.json",
                          json.dumps({"generator_version": GENERATOR_VERSION, "cpu_s": cpu_s, "rows": out},
                                     indent=1, sort_keys=True))
        print(f"recheck: {sum(w.found for w in results)}/{len(results)} with a witness on the fine grid, "
              f"{cpu_s:.1f} s CPU", file=sys.stderr)
    return 0


def write_examples(state: Path, profile: str, count: int, seed: int, chunk: int, out: Path, per_kind: int) -> int:
    """The generated scenario files (own ship on mvff, as the campaign runs them) of the first
    `per_kind` encounters without a witness of every kind, as OUT/<scenario id>.toml: `mvff
    witness FILE` repeats the search on one."""
    from harness.campaign.generate import generate_scenarios
    from mvff.scenario_io import scenario_to_toml

    config = _config(profile, count, seed)
    rows, _, _ = _load_rows(state, config, chunk)
    encounters = config.encounters()
    picked: dict[str, list[dict]] = {}
    for r in sorted(rows, key=lambda r: r["index"]):
        if not r["found"] and len(picked.setdefault(r["kind"], [])) < per_kind:
            picked[r["kind"]].append(r)
    out.mkdir(parents=True, exist_ok=True)
    n = 0
    for kind_rows in picked.values():
        for r in kind_rows:
            (scenario,) = generate_scenarios([encounters[r["index"]]], "mvff")
            write_text_atomic(out / f"{scenario.id}.toml", scenario_to_toml(scenario))
            n += 1
    print(f"wrote {n} scenario file(s) to {out}", file=sys.stderr)
    return 0


# The page the blocks belong to: their start markers name it (harness.experiments.docs_blocks).
PAGE = "docs/witness.md"


def markers(profile: str) -> tuple[str, str]:
    """The start and end marker lines of a profile's block, in docs_blocks' form."""
    return (f"<!-- witness-rates-{profile}:start (python -m harness.experiments.witness_rates table STATE "
            f"--profile {profile} --write {PAGE}) -->", f"<!-- witness-rates-{profile}:end -->")


def table(state: Path, profile: str, count: int, seed: int, chunk: int) -> tuple[str, bool]:
    """(the markdown block, complete?)."""
    config = _config(profile, count, seed)
    rows, cpu_s, missing = _load_rows(state, config, chunk)
    fine = _load_recheck(state, config)
    kinds = list(config.kinds)
    start, end = markers(profile)
    out = [start, "",
           stamp(f"python -m harness.experiments.witness_rates table STATE --profile {profile} --count {count}"),
           f"Measured with generator version {GENERATOR_VERSION}: {len(rows)} of {count} encounters "
           f"(campaign `{config.name}`), search {cpu_s:.0f} s CPU in all.", ""]
    if missing:
        out += [f"**{missing} chunks of {chunk} encounters not measured.**", ""]
    head = "| encounter kind | encounters | with a witness | rate | candidates tried |"
    rule = "|---|---:|---:|---:|---:|"
    if fine:
        head += " with a witness, default or fine grid | rate |"
        rule += "---:|---:|"
    out += [head, rule]
    for kind in kinds + ["all"]:
        sel = [r for r in rows if kind == "all" or r["kind"] == kind]
        if not sel:
            continue
        n_found = sum(r["found"] for r in sel)
        name = f"**{kind}**" if kind == "all" else kind
        rate = f"{100.0 * n_found / len(sel):.1f} %"
        line = (f"| {name} | {len(sel)} | {n_found} | {f'**{rate}**' if kind == 'all' else rate} | "
                f"{sum(r['n_candidates'] for r in sel):,} |")
        if fine:
            n_any = n_found + sum(1 for r in sel if not r["found"] and fine.get(r["index"], {}).get("found"))
            line += f" {n_any} | {100.0 * n_any / len(sel):.1f} % |"
        out.append(line)
    if fine:
        out += ["", f"The fine grid re-checked {len(fine)} encounters without a witness "
                f"({sum(f['found'] for f in fine.values())} found, {sum(f['n_candidates'] for f in fine.values()):,} "
                f"candidate runs, {sum(_recheck_cpu(state, config)):.0f} s CPU)."]
    misses = [r for r in rows if not r["found"]]
    if misses:
        groups = Counter((r["kind"], ", ".join(r["failed_oracles"])) for r in misses)
        out += ["", "What the closest candidate of each encounter without a witness fails:", "",
                "| encounter kind | oracles the closest candidate fails | encounters |", "|---|---|---:|"]
        out += [f"| {k} | {f} | {n} |" for (k, f), n in sorted(groups.items(), key=lambda kv: (kinds.index(kv[0][0]), -kv[1]))]
        out += ["", "Every encounter without a witness (index in the campaign, id, its targets as drawn: type and "
                "TCPA in min; the closest candidate and the margins of the oracles it fails):", ""]
        encounters = config.encounters()
        for r in sorted(misses, key=lambda r: r["index"]):
            worst = ", ".join(f"{name} {r['margins'].get(name):+.2f}" for name in r["failed_oracles"]
                              if r["margins"].get(name) is not None)
            targets = ", ".join(f"{t.intended_type.value} {t.params.tcpa_min:.1f}" for t in encounters[r["index"]].targets)
            line = f"- {r['index']}: `{r['scenario_id']}` ({targets}): `{r['witness_spec']}` fails {worst}"
            f = fine.get(r["index"])
            if f is not None:
                line += (f"; fine grid ({f['n_candidates']} candidates): witness `{f['witness_spec']}`" if f["found"]
                         else f"; fine grid ({f['n_candidates']} candidates): none, closest fails "
                              + ", ".join(f["failed_oracles"]))
            out.append(line)
    out.append(end)
    return "\n".join(out) + "\n", missing == 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m harness.experiments.witness_rates", description=__doc__.split("\n")[0])
    parser.add_argument("step", choices=("measure", "recheck", "table", "examples"))
    parser.add_argument("state", type=Path, help="directory of the per-chunk results")
    parser.add_argument("--profile", choices=("ci", "nightly"), required=True)
    parser.add_argument("--count", type=int, required=True)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--chunk", type=int, default=DEFAULT_CHUNK)
    parser.add_argument("--part", default="0/1", help="I/N: this process measures chunks I, I+N, ...")
    parser.add_argument("--write", type=Path, metavar="FILE", help="table: replace the marked block in FILE")
    parser.add_argument("--out", type=Path, metavar="DIR", help="examples: where the scenario files go")
    parser.add_argument("--per-kind", type=int, default=3, help="examples: files per encounter kind")
    args = parser.parse_args(argv)
    try:
        if args.count <= 0 or args.chunk <= 0:
            raise InputError("command line", "--count/--chunk", "positive integers", (args.count, args.chunk))
        if args.step == "measure":
            return measure(args.state, args.profile, args.count, args.seed, args.chunk, _parse_part(args.part))
        if args.step == "examples":
            if args.out is None or args.per_kind <= 0:
                raise InputError("command line", "--out/--per-kind", "a directory and a positive count",
                                 (args.out, args.per_kind))
            return write_examples(args.state, args.profile, args.count, args.seed, args.chunk, args.out,
                                  args.per_kind)
        if args.step == "recheck":
            return recheck(args.state, args.profile, args.count, args.seed, args.chunk, _parse_part(args.part))
        block, complete = table(args.state, args.profile, args.count, args.seed, args.chunk)
        if args.write is None:
            print(block, end="")
        else:
            start, end = markers(args.profile)
            write_block(args.write, block, start, end + "\n")
        return 0 if complete else 2
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
