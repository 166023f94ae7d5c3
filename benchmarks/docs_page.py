"""The benchmark table of docs/benchmarks.md: every part of `python -m benchmarks`, run in one
process, written between the page's markers with the stamp.

Run: `python -m benchmarks.docs_page [--quick] [--write docs/benchmarks.md]`

The full sizes are those of `python -m benchmarks` (a 10,000-encounter campaign with 1 and 2
workers among them: the longest block of `make docs`); `--quick` takes `python -m benchmarks
--quick`'s, and the stamp then says so. The machine lines leave out the load average: the
stamp names the machine, and the ratios, measured side by side, are what to read.
"""

from __future__ import annotations

import time

from benchmarks.__main__ import agreement_failures, run
from benchmarks.config import BenchConfig
from benchmarks.evaluation import EvaluationBenchConfig
from benchmarks.results import machine_info, machine_lines, markdown_table
from harness.experiments.readme_block import cpu_s, run_quick_cli

__all__ = ["END", "START", "build", "main"]

START = "<!-- benchmarks:start (python -m benchmarks.docs_page --write docs/benchmarks.md) -->"
END = "<!-- benchmarks:end -->"
# machine_info's keys that describe the moment, not the machine
TRANSIENT = ("load average",)


def build(quick: bool, workers: int) -> str:
    """`workers` is not used: the campaign rows measure 1 and 2 workers by design."""
    del workers
    cfg = BenchConfig.quick() if quick else BenchConfig()
    evaluation = EvaluationBenchConfig.quick() if quick else EvaluationBenchConfig()
    info = {k: v for k, v in machine_info().items() if not k.startswith(TRANSIENT)}
    cpu0, wall0 = cpu_s(), time.perf_counter()
    sections = run(cfg, evaluation=evaluation)
    cpu, wall = cpu_s() - cpu0, time.perf_counter() - wall0
    lines = [START, "", f"Sizes: {'quick' if quick else 'full'}; {cpu:,.0f} CPU s, {wall:,.0f} s wall in all.", ""]
    lines += machine_lines(info) + ["", markdown_table(sections), ""]
    for failure in agreement_failures(sections):
        lines += [f"**simpful disagrees with mvff: {failure}**", ""]
    for section in sections:
        if section.details:
            lines += [f"### {section.name}", ""] + list(section.details) + [""]
    return "\n".join(lines + [END])


def main(argv: list[str] | None = None) -> int:
    return run_quick_cli(argv, description=__doc__.splitlines()[0], build=build, start=START, end=END,
                         quick_help="the sizes of `python -m benchmarks --quick` (about a minute)")


if __name__ == "__main__":
    raise SystemExit(main())
