"""Streamlined rule bases (issue 30): compliance and inference speed against rule count.

Run: `python -m harness.experiments.streamline_rule_base --from learned --oos-count 1000
--report docs/rule_base_streamlining.md --figure docs/figures/rule_base_pareto.png`

The variants are fixed in advance (mvff.fuzzy.streamline.VARIANTS: merged terms and their
rules), built from the memberships of the base named by --from, and measured only out of sample:
the paper's 12 cases, the ci campaign (70 encounters, seed 0) and the first --oos-count
encounters of the nightly campaign (seed 0). Nothing measured here chooses a parameter.
Inference speed: the collision-avoidance controller on the same random inputs for every
variant, side by side in one process, best of --repeats, in CPU seconds (time.process_time).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from harness.atomic_files import write_bytes_atomic, write_text_atomic
from harness.experiments.learn_rule_base import out_of_sample, paper_check, stamp
from harness.stamps import stamp as common_stamp
from mvff.fuzzy import load_rule_base
from mvff.fuzzy.streamline import VARIANTS, streamline

__all__ = ["inference_cpu_s", "main", "pareto_front"]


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


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--from", dest="source", default="learned", help="packaged base whose memberships are used")
    parser.add_argument("--oos-count", type=int, default=1000, help="encounters of the nightly seed-0 campaign")
    parser.add_argument("--inference-n", type=int, default=100_000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--report", type=Path)
    parser.add_argument("--figure", type=Path)
    args = parser.parse_args(argv)
    source = load_rule_base(args.source)
    bases = [source] + [streamline(source, m, name) for name, m in VARIANTS.items()]
    names = [b.name for b in bases]
    rules = [int(b.collision.consequents.size) for b in bases]
    speed = [inference_cpu_s(b, args.inference_n, args.repeats) for b in bases]
    paper, ci, oos, cost = [], [], [], []
    for b in bases:
        paper.append(paper_check(b)[0])
        r, c1 = out_of_sample(b, None)
        ci.append(r)
        r, c2 = out_of_sample(b, args.oos_count)
        oos.append(r)
        cost.append(c1 + c2)
    front = {k: pareto_front([(n, r[k]) for n, r in zip(rules, oos)]) for k in ("all", "min-passing-distance")}
    shown = " ".join(Path(a).name if "/" in a else a for a in argv)
    lines = ["# Streamlined rule bases: compliance and speed against rule count (issue 30)", "",
             common_stamp(f"python -m harness.experiments.streamline_rule_base {shown}"), "",
             f"Variants of `{source.key}` with merged terms (mvff/fuzzy/streamline.py, fixed in advance: merged "
             "terms span their group, a merged rule's consequent is the mean of the rules it replaces). All "
             "figures are out of sample. Not packaged: their term sets differ from the paper's, and a stack of "
             "rule bases (a batch naming several) needs shared term sets.", "",
             f"Inference: the collision controller on {args.inference_n:,} random inputs, best of {args.repeats}, "
             "CPU s, side by side in this run; ratio = the variant's time over the full base's.", "",
             f"| base | rules | terms (v_rel / theta / phi) | paper cases holding | ci: collisions | ci: every "
             f"oracle | first {args.oos_count} of nightly s0: collisions | min-passing-distance | "
             "starboard-first | readily-apparent | every oracle | inference CPU s | ratio |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for b, name, n, p, c, o, s in zip(bases, names, rules, paper, ci, oos, speed):
        terms = " / ".join(str(len(part.terms)) for part in b.collision.inputs[1:])
        lines.append(f"| `{name}` | {n} | {terms} | {p}/12 | {c['collision'] * 100:.1f} % | {c['all'] * 100:.1f} % | "
                     f"{o['collision'] * 100:.1f} % | {o['min-passing-distance'] * 100:.1f} % | "
                     f"{o['give-way-starboard-first'] * 100:.1f} % | {o['action-readily-apparent'] * 100:.1f} % | "
                     f"{o['all'] * 100:.1f} % | {s:.3f} | {s / speed[0]:.2f} |")
    lines += ["", f"Pareto front (fewer rules, higher rate) on the nightly prefix: every oracle: "
              + ", ".join(f"`{names[i]}`" for i in sorted(front['all'], key=lambda i: rules[i]))
              + "; min-passing-distance: "
              + ", ".join(f"`{names[i]}`" for i in sorted(front['min-passing-distance'], key=lambda i: rules[i]))
              + ".", "", f"Campaign cost: {sum(cost):.0f} CPU s for all bases.", ""]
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
