"""The measured block of docs/sbmpc_compiled.md: SB-MPC's compiled kernel beside its numpy form,
and the counterfactual shared across navigators beside once per navigator.

Run: `python -m benchmarks.docs_sbmpc [--quick] [--write docs/sbmpc_compiled.md]`

Three measurements, each side by side in one process:
- decisions per second of the first guidance step of head-on encounters (benchmarks.navigators:
  the compiled kernel and the numpy form on the same batch; batches 1, 100, 1,000);
- the ci sbmpc campaign with each form, CPU s (`python -m benchmarks.sbmpc_forms`);
- the ci campaign of mvff, track-keeping and vff with the counterfactual shared and once per
  navigator, CPU s (`python -m benchmarks.shared_counterfactual`).
`--quick` runs each campaign once per form instead of twice (best of 2).
Exit 1 (and no block written) if a comparison's summaries differ.
"""

from __future__ import annotations

import sys

from benchmarks import sbmpc_forms, shared_counterfactual
from benchmarks.config import NavigatorBenchConfig
from benchmarks.navigators import run_navigators
from harness.experiments.readme_block import captured, run_quick_cli

__all__ = ["END", "START", "build", "main"]

START = "<!-- sbmpc-forms:start (python -m benchmarks.docs_sbmpc --write docs/sbmpc_compiled.md) -->"
END = "<!-- sbmpc-forms:end -->"
BATCHES = (1, 100, 1_000)


def build(quick: bool, workers: int) -> str:
    """`workers` is not used: the campaigns run in this process so that their CPU time is its own."""
    del workers
    section = run_navigators(NavigatorBenchConfig(batch_sizes=BATCHES))
    rows = []
    for n in BATCHES:
        least, every, numpy_form = (section.facts[f"nav.{n}.sbmpc.steps_per_s"],
                                    section.facts[f"nav.{n}.sbmpc-every.steps_per_s"],
                                    section.facts[f"nav.{n}.sbmpc-numpy.steps_per_s"])
        rows.append(f"| {n:,} | {least:,.0f} | {every:,.0f} | {numpy_form:,.0f} | {every / numpy_form:.2f}x | "
                    f"{least / every:.2f}x |")
    rounds = ["--rounds", "1" if quick else "2"]
    return "\n".join([
        START, "",
        "Decisions per second, the first guidance step of head-on encounters (39 candidates x 40 samples x "
        "1 target; `benchmarks.navigators`, the three forms on the same batch):", "",
        "| batch | compiled, least cost only | compiled, every candidate | numpy form | every candidate ÷ numpy | "
        "least cost only ÷ every candidate |", "|---|---|---|---|---|---|", *rows, "",
        "The ci sbmpc campaign with each form, in this process, nothing stored (`python -m benchmarks.sbmpc_forms "
        f"{' '.join(rounds)}`):", "",
        *(f"    {line}" for line in captured(sbmpc_forms.main, rounds)), "",
        "The ci campaign of mvff, track-keeping and vff, the counterfactual shared against once per navigator "
        f"(`python -m benchmarks.shared_counterfactual {' '.join(rounds)}`):", "",
        *(f"    {line}" for line in captured(shared_counterfactual.main, rounds)), "",
        END])


def main(argv: list[str] | None = None) -> int:
    try:
        return run_quick_cli(argv, description=__doc__.splitlines()[0], build=build, start=START, end=END,
                             quick_help="each campaign once per form (the full block takes the best of 2)")
    except RuntimeError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    raise SystemExit(main())
