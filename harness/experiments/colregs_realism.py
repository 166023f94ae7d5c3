"""The realism matrix rows of the colregs navigator (docs/colregs.md).

Run: `python -m harness.experiments.colregs_realism [--count 70] [--workers 2] [--write docs/colregs.md]`

The same campaigns as the README's realism matrix (harness.experiments.realism_matrix: the ci
campaign's encounters, seed 0, as generated, with a current, with sensor noise, with both, and
reactive with every moving target steered by own ship's navigator, so colregs meets colregs),
plus one more: reactive with every moving target steered by mvff (colregs against mvff).
Campaigns are out-of-sample results: reported, never used to tune the navigator.
"""

from __future__ import annotations

from harness.campaign.generation_profile import ReactiveRealism, Realism
from harness.experiments.realism_matrix import measure_cases, run_matrix_cli, tables, variants
from mvff.scenario import NavigatorKind

START = "<!-- colregs-realism:start (python -m harness.experiments.colregs_realism --write docs/colregs.md) -->"
END = "<!-- colregs-realism:end -->"
NAVIGATOR = NavigatorKind.COLREGS.value
# The one navigator the colregs targets meet besides themselves: the paper's method.
OTHER = NavigatorKind.MVFF.value


def colregs_variants() -> dict[str, Realism | None]:
    out = variants()
    reactive = out["reactive"].reactive
    out[f"reactive, {OTHER} targets"] = Realism(reactive=ReactiveRealism(probability=reactive.probability,
                                                                         navigator=OTHER))
    return out


def build(count: int, workers: int) -> str:
    rows, target_rows = measure_cases([(NAVIGATOR, label, realism) for label, realism in colregs_variants().items()],
                                      count, workers)
    return "\n".join([
             START, "",
             f"The ci campaign's {count} encounters (seed 0, every kind) per realism factor "
             f"(`python -m harness.experiments.colregs_realism --count {count} --workers {workers}`; factors from "
             f"`harness/data/generation_realism.toml`, default oracle profile). Own ship's runs; under `reactive` "
             f"every moving target navigates with colregs, under `reactive, {OTHER} targets` with {OTHER}:", "",
             *tables(rows, target_rows, "The navigating targets' own runs in the reactive campaigns (the scenario "
                     "seen from each target, judged by the same oracles):", "own ship"),
             END])


def main(argv: list[str] | None = None) -> int:
    return run_matrix_cli(argv, __doc__, build, START, END)


if __name__ == "__main__":
    raise SystemExit(main())
