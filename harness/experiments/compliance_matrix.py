"""The COLREG compliance matrix of the four built-in navigators on the ci campaign (docs/compliance.md).

Run: `python -m harness.experiments.compliance_matrix [--count 70] [--workers 1] [--write docs/compliance.md]`

The campaign of `mvff campaign --profile ci --navigator mvff --navigator track-keeping --navigator
vff --navigator sbmpc` (seed 0, the default rule base and oracle profile), rendered as that command
prints it. Campaigns are out-of-sample results: reported, never used to tune a navigator.
"""

from __future__ import annotations

from harness.campaign import CampaignConfig, run_campaign
from harness.experiments.readme_block import cpu_s, run_cli
from harness.pipeline import HarnessContext
from mvff.scenario import NavigatorKind

__all__ = ["END", "NAVIGATORS", "START", "build", "main"]

START = "<!-- compliance-matrix:start (python -m harness.experiments.compliance_matrix --write docs/compliance.md) -->"
END = "<!-- compliance-matrix:end -->"
NAVIGATORS = tuple(k.value for k in (NavigatorKind.MVFF, NavigatorKind.TRACK_KEEPING, NavigatorKind.VFF,
                                     NavigatorKind.SBMPC))
CI_COUNT = 70


def build(count: int, workers: int) -> str:
    config = CampaignConfig(profile="ci", count=None if count == CI_COUNT else count, navigators=NAVIGATORS,
                            workers=workers)
    before = cpu_s()
    result = run_campaign(config, HarnessContext.default)
    cpu = cpu_s() - before
    matrix = result.matrix()
    failed = sum(not s.passed for s in result.summaries)
    return "\n".join([
        START, "",
        f"`campaign {result.name}: {len(result.summaries)} own-ship run(s) in {result.units_total} unit(s), "
        f"{failed} failed, {matrix.total_collisions} collision(s)`, {cpu:.1f} CPU s with {workers} worker(s).", "",
        matrix.render(), "", END])


def main(argv: list[str] | None = None) -> int:
    return run_cli(argv, description=__doc__.splitlines()[0], build=build, start=START, end=END,
                   default_count=CI_COUNT, count_help="encounters (default 70, the ci campaign)")


if __name__ == "__main__":
    raise SystemExit(main())
