"""Streamlined rule bases (issue 30): compliance and inference speed against rule count.

Run: `python -m harness.experiments.streamline_rule_base --from learned-consequents --package
--oos-count 10000 --report docs/rule_base_streamlining.md --figure docs/figures/rule_base_pareto.png`

The variants are fixed in advance (mvff.fuzzy.streamline.VARIANTS: which neighbouring terms are
merged), applied to the base named by --from on the paper's term sets: every cell of a merged
group gets the group's mean output (mvff.fuzzy.consequents.merge_cells), so a variant has the
paper's term sets (it stacks with every packaged base) and its distinct rules are the product of
the group counts. Measured only out of sample: the paper's 12 cases, the ci campaign (70
encounters, seed 0) and the first --oos-count encounters of the nightly campaign (seed 0).
`--package` writes one variant of at most 100 rules as the rule base `streamlined-N`, chosen on
the TRAINING-side seed --validate-seed (never seed 0): the fewest rules whose objective there is
within 10 % of the source's, else the lowest objective.

Inference speed, side by side in one process on the same random inputs, best of --repeats, CPU
seconds (time.process_time): each variant as packaged (210 cells, merged ones sharing outputs:
as fast as the full base, by construction) and in its compact form (mvff.fuzzy.streamline: one
rule per group on merged terms spanning the group, the engine an N-rule base would need; its
outputs differ slightly from the packaged form's, whose merged rule fires with the sum of its
cells' strengths).
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import sys
import time
from pathlib import Path

import numpy as np

from harness.atomic_files import write_bytes_atomic, write_text_atomic
from harness.experiments.learn_rule_base import (ROOT, VALIDATE_SEED, objective_value, out_of_sample, paper_check,
                                                 stamp)
from mvff.errors import InputError
from harness.stamps import stamp as common_stamp
from mvff.fuzzy import load_rule_base
from mvff.fuzzy.consequents import merge_cells
from mvff.fuzzy.family import write_rule_base
from mvff.fuzzy.streamline import VARIANTS, streamline

MAX_PACKAGED_RULES = 100
WITHIN = 0.10


def merged_variant(rb, merges: dict, name: str):
    """`rb` with the cells of each merged group sharing their mean output, on the paper's term sets."""
    terms = {p.name: p.terms for p in rb.collision.inputs}
    cons = merge_cells(rb.collision.consequents, terms, merges)
    digest = hashlib.sha256(rb.hash.encode() + repr(sorted(merges.items())).encode()).hexdigest()[:16]
    return dataclasses.replace(rb, collision=dataclasses.replace(rb.collision, consequents=cons), name=name,
                               hash=digest, consequents_source="learned", merges=tuple(merges.items()))


__all__ = ["inference_cpu_s", "main", "merged_variant", "pareto_front"]


def inference_cpu_s(rb, n: int, repeats: int, seed: int = 0) -> float:
    rng = np.random.default_rng(seed)
    xs = [rng.uniform(0, 4, n), rng.uniform(0, 1, n), rng.uniform(-180, 180, n), rng.uniform(-180, 180, n)]
    rb.collision.evaluate(*[x[:8] for x in xs])     # compile / warm up outside the timing
    best = np.inf
    for _ in range(repeats):
        c0 = time.process_time()
        rb.collision.evaluate(*xs)
        best = min(best, time.process_time() - c0)
    return best


def pareto_front(points: list[tuple[int, float]]) -> list[int]:
    """Indices of the points no other point beats on both axes (fewer rules, higher rate)."""
    return [i for i, (n, r) in enumerate(points)
            if not any((m <= n and s >= r) and (m < n or s > r) for m, s in points)]


def _figure(names, rules, rates, front, title) -> bytes:
    import io

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for ax, key, label in ((axes[0], "all", "runs passing every oracle"),
                           (axes[1], "min-passing-distance", "min-passing-distance passing")):
        ys = [r[key] * 100 for r in rates]
        ax.scatter(rules, ys, color="tab:blue")
        for n, y, name in zip(rules, ys, names):
            ax.annotate(name, (n, y), textcoords="offset points", xytext=(4, 4), fontsize=7)
        order = sorted(front[key], key=lambda i: rules[i])
        ax.plot([rules[i] for i in order], [ys[i] for i in order], color="tab:red", label="Pareto front")
        ax.set_xlabel("collision-avoidance rules")
        ax.set_ylabel(f"{label} (%)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110)
    plt.close(fig)
    return buf.getvalue()


def package(source, variants, args) -> tuple[str | None, list[str]]:
    """Choose and write `streamlined-N` (see the module docstring); the lines that report it."""
    if args.validate_seed in (0,):
        raise InputError("streamline_rule_base", "--validate-seed", "a training-side seed (not 0)", args.validate_seed)
    base_f = objective_value(out_of_sample(source, args.validate_count, args.store, args.validate_seed)[0], 0.0)
    scored = []
    for v in variants:
        if v.rule_count > MAX_PACKAGED_RULES:
            continue
        f = objective_value(out_of_sample(v, args.validate_count, args.store, args.validate_seed)[0], 0.0)
        scored.append((v, f, paper_check(v)[0]))
    ok = [t for t in scored if t[2] == 12]
    if not ok:
        return None, [f"No variant of at most {MAX_PACKAGED_RULES} rules holds the paper's 12 cases: none packaged.", ""]
    close = [t for t in ok if t[1] <= base_f * (1 + WITHIN)]
    v, f, _ = min(close, key=lambda t: t[0].rule_count) if close else min(ok, key=lambda t: t[1])
    name = f"streamlined-{v.rule_count}"
    header = (f"python -m harness.experiments.streamline_rule_base --from {source.name} --package\n"
              f"{source.name}'s cells merged ({dict(v.merges)}), each group sharing its mean output;\n"
              "see docs/rule_base_streamlining.md.")
    write_rule_base(dataclasses.replace(v, name=name), ROOT / "mvff" / "data" / "rule_bases" / name, header)
    lines = [f"Packaged: `{name}`, chosen on the first {args.validate_count} encounters of the "
             f"training-side seed {args.validate_seed} (objective of learn_rule_base): source f = {base_f:.2f}; "
             + ", ".join(f"`{t[0].name}` f = {t[1]:.2f} ({t[2]}/12 paper cases)" for t in scored)
             + f"; the fewest rules within {WITHIN:.0%} of the source's f, else the lowest f.", ""]
    return name, lines


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--from", dest="source", default="learned-consequents",
                        help="packaged base whose cells are merged")
    parser.add_argument("--oos-count", type=int, default=1000, help="encounters of the nightly seed-0 campaign")
    parser.add_argument("--inference-n", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--package", action="store_true", help="write the chosen variant as streamlined-N")
    parser.add_argument("--validate-seed", type=int, default=VALIDATE_SEED)
    parser.add_argument("--validate-count", type=int, default=1000)
    parser.add_argument("--store", type=Path, help="store campaign runs here; a rerun resumes from them")
    parser.add_argument("--report", type=Path)
    parser.add_argument("--figure", type=Path)
    args = parser.parse_args(argv)
    source = load_rule_base(args.source)
    variants = [merged_variant(source, m, name) for name, m in VARIANTS.items()]
    lines_pkg = []
    if args.package:
        packaged, lines_pkg = package(source, variants, args)
        if packaged:
            # Measure the packaged file itself (its identity is its files' hash).
            variants = [load_rule_base(packaged) if v.rule_count == load_rule_base(packaged).rule_count else v
                        for v in variants]
    bases = [source] + variants
    names = [b.name for b in bases]
    rules = [b.rule_count for b in bases]
    compact = [source] + [streamline(source, m, name) for name, m in VARIANTS.items()]
    speed = [inference_cpu_s(b, args.inference_n, args.repeats) for b in bases]
    speed_compact = [inference_cpu_s(b, args.inference_n, args.repeats) for b in compact]
    paper, ci, oos, cost = [], [], [], []
    for b in bases:
        paper.append(paper_check(b)[0])
        r, c1 = out_of_sample(b, None, args.store)
        ci.append(r)
        r, c2 = out_of_sample(b, args.oos_count, args.store)
        oos.append(r)
        cost.append(c1 + c2)
    front = {k: pareto_front([(n, r[k]) for n, r in zip(rules, oos)]) for k in ("all", "min-passing-distance")}
    shown = " ".join(Path(a).name if "/" in a else a for a in argv)
    lines = ["# Streamlined rule bases: compliance and speed against rule count (issue 30)", "",
             common_stamp(f"python -m harness.experiments.streamline_rule_base {shown}"), "",
             f"Variants of `{source.key}` with merged cells on the paper's term sets (mvff/fuzzy/consequents.py, "
             "fixed in advance in mvff/fuzzy/streamline.py: every cell of a merged group shares the mean of the "
             "cells it replaces; rules = distinct rules). All compliance figures are out of sample.", "",
             *lines_pkg,
             f"Inference: the collision controller on {args.inference_n:,} random inputs, best of {args.repeats}, "
             "CPU s, side by side in this run; as packaged (210 cells with shared outputs) and in the compact form "
             "(one rule per group on merged terms); ratio = over the full base's time.", "",
             f"| base | rules | paper cases holding | ci: collisions | ci: every oracle | first {args.oos_count} of "
             "nightly s0: collisions | min-passing-distance | starboard-first | readily-apparent | every oracle | "
             "inference CPU s (packaged) | compact CPU s | compact ratio |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, n, p, c, o, s_, sc in zip(names, rules, paper, ci, oos, speed, speed_compact):
        lines.append(f"| `{name}` | {n} | {p}/12 | {c['collision'] * 100:.1f} % | {c['all'] * 100:.1f} % | "
                     f"{o['collision'] * 100:.2f} % | {o['min-passing-distance'] * 100:.1f} % | "
                     f"{o['give-way-starboard-first'] * 100:.1f} % | {o['action-readily-apparent'] * 100:.1f} % | "
                     f"{o['all'] * 100:.1f} % | {s_:.3f} | {sc:.3f} | {sc / speed_compact[0]:.2f} |")
    oracles = [k for k in oos[0] if k not in ("runs", "collision", "all")]
    lines += ["", f"Every oracle's pass rate on the first {args.oos_count} of the nightly campaign (seed 0):", "",
              "| oracle | " + " | ".join(f"`{n}`" for n in names) + " |", "|---|" + "---|" * len(names),
              *[f"| {k} | " + " | ".join(f"{r.get(k, float('nan')) * 100:.1f} %" for r in oos) + " |" for k in oracles]]
    lines += ["", f"Pareto front (fewer rules, higher rate) on the nightly prefix: every oracle: "
              + ", ".join(f"`{names[i]}`" for i in sorted(front['all'], key=lambda i: rules[i]))
              + "; min-passing-distance: "
              + ", ".join(f"`{names[i]}`" for i in sorted(front['min-passing-distance'], key=lambda i: rules[i]))
              + ".", "", f"Campaign cost: {sum(cost):.0f} CPU s for all bases (0 for runs resumed from --store).", ""]
    if args.figure:
        write_bytes_atomic(args.figure, _figure(names, rules, oos, front,
                                                f"first {args.oos_count} encounters of the nightly campaign "
                                                f"(seed 0), out of sample; {stamp()}"))
        lines += [f"![compliance against rule count](figures/{args.figure.name})", ""]
    text = "\n".join(lines) + "\n"
    if args.report:
        write_text_atomic(args.report, text)
    else:
        print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
