"""Oracle validity: does each oracle discriminate, on a generated campaign?

For every oracle, a navigator that passes it in at least `pass_rate` of the runs where it
applies shows that the oracle can be passed (it is not stricter than any navigator can be), and
a navigator that passes it in at most `fail_rate` of them shows that it catches something
(discrimination). The table is computed from the campaign's run summaries only.

The navigators are every `NavigatorKind` by default, so a navigator added to the package is
measured without any change here; `--navigator` narrows the list.

    python -m harness.campaign.validity --count 10000 --workers 2 [--navigator NAME ...]
        [--oracles FILE] [--seed N] [--out DIR [--mcap none|worst|...]]

prints the table as markdown (docs/oracle_validity.md holds the 10,000-encounter one) and exits
1 if some oracle has no passing or no failing navigator.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

from harness.campaign.summary import RunSummary
from harness.oracles import default_oracles

__all__ = ["DEFAULT_FAIL_RATE", "DEFAULT_PASS_RATE", "OracleValidity", "ValidityTable", "oracle_validity"]

# The bar for "passes": at least 95% of the runs where the oracle applies.
DEFAULT_PASS_RATE = 0.95
# "Fails": fails in at least one run in five where the oracle applies, a matter of the
# navigator's behaviour rather than a rare edge case. (At one run in two, no-collision would
# have no failing navigator: the no-avoidance baseline collides only where the generated DCPA
# is inside the 0.1 nm collision range, 23% of the encounters.)
DEFAULT_FAIL_RATE = 0.8


@dataclass(frozen=True)
class OracleValidity:
    oracle: str
    counts: dict[str, tuple[int, int]]     # navigator -> (passed, applicable)
    passing: tuple[str, ...]               # navigators with pass rate >= pass_rate
    failing: tuple[str, ...]               # navigators with pass rate <= fail_rate

    def rate(self, navigator: str) -> float | None:
        passed, runs = self.counts.get(navigator, (0, 0))
        return passed / runs if runs else None

    @property
    def discriminates(self) -> bool:
        return bool(self.passing) and bool(self.failing)


@dataclass(frozen=True)
class ValidityTable:
    navigators: tuple[str, ...]
    rows: tuple[OracleValidity, ...]
    pass_rate: float
    fail_rate: float

    @property
    def complete(self) -> bool:
        return all(r.discriminates for r in self.rows)

    def row(self, oracle: str) -> OracleValidity:
        return next(r for r in self.rows if r.oracle == oracle)

    def render(self) -> str:
        header = ["oracle", *self.navigators, f"passes (>= {100 * self.pass_rate:g} %)",
                  f"fails (<= {100 * self.fail_rate:g} %)"]
        lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
        for r in self.rows:
            cells = [r.oracle]
            for nav in self.navigators:
                passed, runs = r.counts.get(nav, (0, 0))
                cells.append(f"{passed}/{runs} ({100 * passed / runs:.1f} %)" if runs else "n/a")
            cells += [", ".join(r.passing) or "**none**", ", ".join(r.failing) or "**none**"]
            lines.append("| " + " | ".join(cells) + " |")
        return "\n".join(lines)


def oracle_validity(summaries: Iterable[RunSummary], navigators: Sequence[str] | None = None, *,
                    pass_rate: float = DEFAULT_PASS_RATE, fail_rate: float = DEFAULT_FAIL_RATE
                    ) -> ValidityTable:
    """Per oracle and navigator: runs where it applied and how many passed; who passes, who fails."""
    counts: dict[str, dict[str, list[int]]] = {}
    seen: dict[str, None] = {}
    for s in summaries:
        seen[s.navigator] = None
        for v in s.oracles:
            c = counts.setdefault(v.name, {}).setdefault(s.navigator, [0, 0])
            c[0] += v.passed
            c[1] += 1
    navs = tuple(navigators) if navigators is not None else tuple(seen)
    order = [o.name.value for o in default_oracles()]
    names = [o for o in order if o in counts] + sorted(set(counts) - set(order))
    rows = []
    for name in names:
        per = {nav: tuple(counts[name][nav]) for nav in navs if nav in counts[name]}
        rate = {nav: p / n for nav, (p, n) in per.items() if n}
        rows.append(OracleValidity(
            oracle=name, counts=per,  # type: ignore[arg-type]
            passing=tuple(n for n in navs if n in rate and rate[n] >= pass_rate),
            failing=tuple(n for n in navs if n in rate and rate[n] <= fail_rate)))
    return ValidityTable(navs, tuple(rows), pass_rate, fail_rate)


def main(argv: Sequence[str] | None = None) -> int:
    from harness.campaign.runner import CampaignConfig, Profile, run_campaign
    from harness.oracles import oracle_profile_option
    from harness.storage.store import McapSelection
    from mvff.errors import InputError
    from mvff.scenario import NavigatorKind

    p = argparse.ArgumentParser(prog="python -m harness.campaign.validity", description=__doc__.split("\n\n")[0])
    p.add_argument("--count", type=int, default=10_000, help="generated encounters (default 10000)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--navigator", action="append", metavar="NAME",
                   help="navigator to measure (repeat); default every navigator of the package")
    p.add_argument("--workers", type=int)
    p.add_argument("--oracles", type=Path, metavar="FILE", help="oracle profile TOML (default: the packaged one)")
    p.add_argument("--out", type=Path, metavar="DIR", help="store the runs under DIR (a rerun resumes)")
    p.add_argument("--mcap", default=McapSelection.WORST.value, choices=[m.value for m in McapSelection],
                   help="which stored runs get an MCAP recording (default worst, as mvff campaign; "
                        "none stores only the Parquet tables, several times faster)")
    p.add_argument("--pass-rate", type=float, default=DEFAULT_PASS_RATE)
    p.add_argument("--fail-rate", type=float, default=DEFAULT_FAIL_RATE)
    args = p.parse_args(argv)
    try:
        navigators = tuple(args.navigator) if args.navigator else tuple(k.value for k in NavigatorKind)
        config = CampaignConfig(profile=Profile.NIGHTLY, seed=args.seed, count=args.count,
                                navigators=navigators, workers=args.workers, out=args.out, mcap=McapSelection(args.mcap),
                                oracles=oracle_profile_option(args.oracles))
        result = run_campaign(config, progress=sys.stderr.isatty())
    except InputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    table = oracle_validity(result.summaries, navigators, pass_rate=args.pass_rate, fail_rate=args.fail_rate)
    print(f"campaign {result.name}: {len(result.summaries)} run(s), oracle profile "
          f"{config.oracles.name} ({config.oracles.hash})\n")
    print(table.render())
    return 0 if table.complete else 1


if __name__ == "__main__":
    sys.exit(main())
