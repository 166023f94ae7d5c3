"""Compare tonight's stored runs with the baseline.

Per entry key (`<group>/<scenario id>`, harness.nightly.baseline) present in both:
- new failure: an oracle that passed in the baseline, or did not apply there, fails now;
- fixed: an oracle that failed in the baseline passes now, or no longer applies;
- drift: a metric moved by more than its tolerance, or became defined / undefined (e.g. the
  ship no longer acts at all, so there is no DCPA at action).
Keys only in tonight's runs are new scenarios, keys only in the baseline missing ones; both are
reported but do not fail the night (a smaller profile runs a subset of the baseline's generated
campaign, and a new regression file fails until it is accepted with `mvff baseline update`).

A night fails (exit 1) on any new failure or drift.
"""

from __future__ import annotations

from enum import Enum


from mvff.strict import FrozenModel
from harness.nightly.baseline import BASELINE_METRICS, Baseline, BaselineEntry

__all__ = ["BaselineStatus", "Change", "ChangeKind", "Comparison", "compare_entries",
           "no_baseline"]


class ChangeKind(str, Enum):
    NEW_FAILURE = "new-failure"
    DRIFT = "drift"
    FIXED = "fixed"
    NEW_SCENARIO = "new-scenario"
    MISSING_SCENARIO = "missing-scenario"

    @property
    def fails_night(self) -> bool:
        return self in (ChangeKind.NEW_FAILURE, ChangeKind.DRIFT)


class BaselineStatus(str, Enum):
    COMPARED = "compared"
    NO_BASELINE = "no-baseline"


class Change(FrozenModel):
    kind: ChangeKind
    key: str
    campaign: str
    scenario_id: str
    run_id: str | None             # tonight's run (None for a missing scenario)
    baseline_run_id: str | None
    item: str | None = None        # oracle or metric name
    before: float | bool | None = None
    after: float | bool | None = None
    tolerance: float | None = None

    def describe(self) -> str:
        if self.kind in (ChangeKind.NEW_FAILURE, ChangeKind.FIXED):
            word = {None: "n/a", True: "pass", False: "fail"}
            return f"{self.item}: {word[self.before]} -> {word[self.after]}"
        if self.kind is ChangeKind.DRIFT:
            fmt = lambda v: "undefined" if v is None else f"{v:.4g}"  # noqa: E731
            return f"{self.item}: {fmt(self.before)} -> {fmt(self.after)} (tolerance {self.tolerance:g})"
        return self.kind.value


class Comparison(FrozenModel):
    status: BaselineStatus
    baseline_path: str | None
    baseline_source: str | None = None
    baseline_created_utc: str | None = None
    baseline_rule_base_hashes: list[str] = []
    changes: list[Change] = []
    n_compared: int = 0

    def of_kind(self, kind: ChangeKind) -> list[Change]:
        return [c for c in self.changes if c.kind is kind]

    @property
    def failing(self) -> list[Change]:
        return [c for c in self.changes if c.kind.fails_night]

    def counts(self) -> dict[str, int]:
        return {k.value: len(self.of_kind(k)) for k in ChangeKind}


def no_baseline(path: str | None) -> Comparison:
    return Comparison(status=BaselineStatus.NO_BASELINE, baseline_path=path)


def _drifted(before: float | None, after: float | None, tol: float) -> bool:
    if before is None or after is None:
        return (before is None) != (after is None)
    # A small relative slack so that a tolerance of 0 means "bit-identical up to rounding".
    return abs(after - before) > tol + 1e-9 * max(1.0, abs(before))


def _entry_changes(key: str, base: BaselineEntry, now: BaselineEntry, baseline: Baseline) -> list[Change]:
    common = dict(key=key, campaign=now.campaign, scenario_id=now.scenario_id, run_id=now.run_id,
                  baseline_run_id=base.run_id)
    out = []
    for name in sorted(set(base.oracles) | set(now.oracles)):
        before, after = base.oracles.get(name), now.oracles.get(name)
        if after is False and before is not False:
            out.append(Change(kind=ChangeKind.NEW_FAILURE, item=name, before=before, after=after, **common))
        elif before is False and after is not False:
            out.append(Change(kind=ChangeKind.FIXED, item=name, before=before, after=after, **common))
    for metric in BASELINE_METRICS:
        before, after = base.metrics.get(metric), now.metrics.get(metric)
        tol = baseline.tolerances.of(metric)
        if _drifted(before, after, tol):
            out.append(Change(kind=ChangeKind.DRIFT, item=metric, before=before, after=after,
                              tolerance=tol, **common))
    return out


def compare_entries(baseline: Baseline, current: dict[str, BaselineEntry], *,
                    baseline_path: str | None) -> Comparison:
    changes: list[Change] = []
    for key in sorted(set(baseline.entries) | set(current)):
        base, now = baseline.entries.get(key), current.get(key)
        if base is None:
            changes.append(Change(kind=ChangeKind.NEW_SCENARIO, key=key, campaign=now.campaign,
                                  scenario_id=now.scenario_id, run_id=now.run_id, baseline_run_id=None,
                                  after=now.passed))
        elif now is None:
            changes.append(Change(kind=ChangeKind.MISSING_SCENARIO, key=key, campaign=base.campaign,
                                  scenario_id=base.scenario_id, run_id=None, baseline_run_id=base.run_id,
                                  before=base.passed))
        else:
            changes.extend(_entry_changes(key, base, now, baseline))
    return Comparison(
        status=BaselineStatus.COMPARED, baseline_path=baseline_path, baseline_source=baseline.source,
        baseline_created_utc=baseline.created_utc, baseline_rule_base_hashes=baseline.rule_base_hashes,
        changes=changes, n_compared=len(set(baseline.entries) & set(current)))
