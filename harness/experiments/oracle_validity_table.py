"""The oracle validity table of docs/oracle_validity.md: every navigator of the package on one
generated campaign, and which navigator passes and which fails each oracle.

Run: `python -m harness.experiments.oracle_validity_table [--count 10000] [--workers 2] [--write docs/oracle_validity.md]`

The campaign of `python -m harness.campaign.validity --count N` (the nightly
generator, seed 0, the default oracle profile, nothing stored), rendered by
harness.campaign.validity, with each navigator's runs passing every oracle. The page's figure
is 10,000 encounters; `make docs-quick` runs a smaller count, which the stamp names. Campaigns
are out-of-sample results: reported, never used to tune a navigator.
"""

from __future__ import annotations

from harness.campaign.runner import CampaignConfig, Profile, run_campaign
from harness.campaign.validity import oracle_validity
from harness.experiments.readme_block import cpu_s, run_cli
from harness.oracles import oracle_profile_option
from mvff.scenario import NavigatorKind

__all__ = ["END", "START", "build", "main"]

START = ("<!-- oracle-validity:start (python -m harness.experiments.oracle_validity_table "
         "--write docs/oracle_validity.md) -->")
END = "<!-- oracle-validity:end -->"
FULL_COUNT = 10_000
# The navigator whose failures the page breaks down by encounter kind ("Where SB-MPC fails").
BROKEN_DOWN = NavigatorKind.SBMPC.value


def by_kind(summaries, navigator: str, table) -> list[str]:
    """For each oracle the navigator passes in fewer than the table's pass rate of its runs: the
    kinds of encounter where it passes fewer, with their counts."""
    lines = [f"| oracle | {navigator} | kinds below {100 * table.pass_rate:g} % (passing/applicable) |", "|---|---|---|"]
    for row in table.rows:
        rate = row.rate(navigator)
        if rate is None or rate >= table.pass_rate:
            continue
        kinds: dict[str, list[int]] = {}
        for s in summaries:
            verdict = s.verdict(row.oracle) if s.navigator == navigator else None
            if verdict is not None:
                count = kinds.setdefault(s.kind, [0, 0])
                count[0] += verdict.passed
                count[1] += 1
        low = [f"{kind} {p:,}/{n:,}" for kind, (p, n) in sorted(kinds.items()) if p < table.pass_rate * n]
        passed, runs = row.counts[navigator]
        lines.append(f"| {row.oracle} | {passed:,}/{runs:,} ({rate:.1%}) | {'; '.join(low)} |")
    return lines


def build(count: int, workers: int) -> str:
    navigators = tuple(k.value for k in NavigatorKind)
    config = CampaignConfig(profile=Profile.NIGHTLY, seed=0, count=count, navigators=navigators, workers=workers,
                            oracles=oracle_profile_option(None))
    before = cpu_s()
    result = run_campaign(config)
    cpu = cpu_s() - before
    table = oracle_validity(result.summaries, navigators)
    every = {nav: sum(s.passed for s in result.summaries if s.navigator == nav) for nav in navigators}
    runs = {nav: sum(s.navigator == nav for s in result.summaries) for nav in navigators}
    missing = [r.oracle for r in table.rows if not r.discriminates]
    collisions = {nav: sum(s.collision for s in result.summaries if s.navigator == nav) for nav in navigators}
    return "\n".join([
        START, "",
        f"Campaign `{result.name}`: {len(result.summaries):,} runs, oracle profile `{config.oracles.name}` "
        f"({config.oracles.hash}), {cpu:,.0f} CPU s with {workers} worker(s). Cells: runs passing / runs where "
        "the oracle applied (a per-target oracle gives one verdict per run: all targets passed).", "",
        table.render(), "",
        "Runs passing every oracle: " + "; ".join(f"{nav} {every[nav]:,}/{runs[nav]:,} ({every[nav] / runs[nav]:.1%})"
                                                  for nav in navigators if runs[nav]) + ".", "",
        "Collisions: " + "; ".join(f"{nav} {collisions[nav]:,}" for nav in navigators if runs[nav]) + ".", "",
        ("Every oracle has a passing and a failing navigator." if not missing else
         f"Without a passing or a failing navigator: {', '.join(missing)} "
         "(`python -m harness.campaign.validity` exits 1 on this)."), "",
        f"Where {BROKEN_DOWN} passes fewer than {100 * table.pass_rate:g} % of an oracle's runs, by generated "
        "encounter kind:", "", *by_kind(result.summaries, BROKEN_DOWN, table), "",
        END])


def main(argv: list[str] | None = None) -> int:
    return run_cli(argv, description=__doc__.splitlines()[0], build=build, start=START, end=END,
                   default_count=FULL_COUNT, count_help=f"generated encounters (default {FULL_COUNT:,})")


if __name__ == "__main__":
    raise SystemExit(main())
