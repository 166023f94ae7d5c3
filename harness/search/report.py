"""What a search found, as text: per navigator, the failed runs oracle by oracle, collisions,
near misses, the closest pass and the most severe run (harness.severity's order)."""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from harness.campaign.summary import RunSummary
from harness.severity import most_severe

__all__ = ["FindingCounts", "count_findings", "summary_lines"]


@dataclass(frozen=True)
class FindingCounts:
    """Counts over a set of runs of one navigator: runs, failed runs, runs failing each oracle,
    collisions, runs passing inside near_miss_dist_nm, the closest pass and the worst run."""

    runs: int
    failed_runs: int
    by_oracle: dict[str, int]
    collisions: int
    near_misses: int
    closest_nm: float | None
    closest_run: str | None
    worst_run: str | None
    worst: str | None

    @property
    def failures_per_run(self) -> float:
        return self.failed_runs / self.runs if self.runs else 0.0


def count_findings(summaries: Iterable[RunSummary], near_miss_dist_nm: float = 0.25) -> FindingCounts:
    runs = list(summaries)
    by_oracle: Counter[str] = Counter()
    for s in runs:
        for name in {v.name for v in s.oracles if not v.passed}:
            by_oracle[name] += 1
    dists = [(s.min_dist_nm, s.run_id) for s in runs if s.min_dist_nm is not None]
    closest = min(dists) if dists else (None, None)
    worst = most_severe((s, s.severity) for s in runs if s.severity is not None)
    return FindingCounts(
        runs=len(runs), failed_runs=sum(not s.passed for s in runs), by_oracle=dict(sorted(by_oracle.items())),
        collisions=sum(s.collision for s in runs),
        near_misses=sum(1 for s in runs if not s.collision and s.min_dist_nm is not None
                        and s.min_dist_nm < near_miss_dist_nm),
        closest_nm=closest[0], closest_run=closest[1],
        worst_run=None if worst is None else worst[0].run_id,
        worst=None if worst is None else worst[1].describe())


def summary_lines(result) -> list[str]:
    lines = [f"search {result.config.name}: {result.config.budget} run(s) per navigator in "
             f"{result.config.n_generations} generation(s) of {result.config.population}"]
    for nav in result.config.navigators:
        trials = result.of(nav)
        c = count_findings([t.summary for t in trials], result.config.oracles.score.near_miss_dist_nm)
        oracles = ", ".join(f"{k} {v}" for k, v in c.by_oracle.items()) or "none"
        lines.append(f"{trials[0].navigator if trials else nav}: {c.failed_runs} of {c.runs} run(s) failed "
                     f"({oracles}); {c.collisions} collision(s), {c.near_misses} near miss(es); closest pass "
                     f"{'-' if c.closest_nm is None else f'{c.closest_nm:.3f} nm'} ({c.closest_run}); "
                     f"most severe: {c.worst} ({c.worst_run})")
    return lines


def by_navigator(summaries: Sequence[RunSummary]) -> dict[str, list[RunSummary]]:
    out: dict[str, list[RunSummary]] = {}
    for s in summaries:
        out.setdefault(s.navigator, []).append(s)
    return out
