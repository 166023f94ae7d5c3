"""The README's rule-base table: every packaged base beside `identified` and `ruspini` (issue 30).

Run: `python -m harness.experiments.rule_base_summary [--count 10000] [--write README.md]`

For every packaged rule base (mvff/data/rule_bases/, the default first): its rule count, the
paper's 12 obstacle cases as tests/harness/test_paper.py checks them, and its headline figures on
the first --count encounters of seed 0 (out of sample for every learned base: the learning trains
on other seeds and chooses on seed 30002, docs/rule_base_learning.md). The measurement is
harness.experiments.learn_rule_base's own (`out_of_sample`, `paper_check`), so the figures are
those of docs/rule_base_learning.md's tables. With --write FILE the marked block is replaced.
"""

from __future__ import annotations

from harness.experiments.learn_rule_base import out_of_sample, paper_check
from harness.experiments.readme_block import run_cli
from mvff.fuzzy import DEFAULT_RULE_BASE, load_rule_base, rule_base_names

START = "<!-- rule-base-summary:start (python -m harness.experiments.rule_base_summary --write README.md) -->"
END = "<!-- rule-base-summary:end -->"


def build(count: int, workers: int) -> str:
    del workers          # one process: the campaigns are the learning report's, on 1 worker
    names = [DEFAULT_RULE_BASE] + [n for n in rule_base_names() if n != DEFAULT_RULE_BASE]
    lines = [START, "",
             f"MVFF's packaged rule bases (`--rule-base NAME`; default `{DEFAULT_RULE_BASE}`) on the first "
             f"{count:,} generated encounters of seed 0 and on the paper's 12 obstacle cases:", "",
             "| rule base | rules | paper cases | collisions | min-passing-distance | give-way-starboard-first | "
             "action-readily-apparent | every oracle |", "|---|---:|---:|---:|---:|---:|---:|---:|"]
    for name in names:
        rates, _ = out_of_sample(name, count)
        ok, _ = paper_check(name)
        lines.append(f"| `{name}` | {load_rule_base(name).rule_count} | {ok}/12 | {rates['collision']:.2%} | "
                     f"{rates['min-passing-distance']:.1%} | {rates['give-way-starboard-first']:.1%} | "
                     f"{rates['action-readily-apparent']:.1%} | {rates['all']:.1%} |")
    lines += ["", END]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    return run_cli(argv, description=__doc__.splitlines()[0], build=build, start=START, end=END,
                   default_count=10_000, count_help="encounters of seed 0 (default 10000)")


if __name__ == "__main__":
    raise SystemExit(main())
