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
from typing import Any

from pydantic import model_validator

from mvff.strict import FrozenModel
from harness.nightly.baseline import BASELINE_METRICS, Baseline, BaselineEntry, entry_key

__all__ = ["BaselineStatus", "Change", "ChangeKind", "Comparison", "comparison_file", "compare_entries",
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


_SCENARIO_KINDS = (ChangeKind.NEW_SCENARIO, ChangeKind.MISSING_SCENARIO)


class Comparison(FrozenModel):
    """Every change against the baseline. On disk (comparison.json, `comparison_file`) the new and
    missing scenarios are columns per (kind, group, campaign) under `scenario_changes`: a night
    compared with a baseline of another profile has ~10,000 of them, which as one object each
    were 3.4 MB a night; read back they are the same Change objects."""

    status: BaselineStatus
    baseline_path: str | None
    baseline_source: str | None = None
    baseline_created_utc: str | None = None
    baseline_rule_base_hashes: list[str] = []
    changes: list[Change] = []
    n_compared: int = 0

    @model_validator(mode="before")
    @classmethod
    def _expand_scenario_changes(cls, data: Any) -> Any:
        if not isinstance(data, dict) or "scenario_changes" not in data:
            return data
        data = dict(data)
        blocks = data.pop("scenario_changes")
        if not isinstance(blocks, list):
            raise ValueError("scenario_changes: expected a list of column blocks")
        changes = list(data.get("changes", []))
        for block in blocks:
            changes += _block_changes(block)
        # The file keeps key order (sorted by key, as compare_entries made them).
        data["changes"] = sorted(changes, key=lambda c: (c["key"] if isinstance(c, dict) else c.key))
        return data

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


def _block_changes(block: Any) -> list[dict[str, Any]]:
    """The Change dicts of one scenario_changes block (see `comparison_file`)."""
    try:
        kind = ChangeKind(block["kind"])
        group, campaign = str(block["group"]), str(block["campaign"])
        ids, tails, passed = block["scenario_id"], block["run_id_tail"], block["passed"]
        whole = {int(k): (None if v is None else str(v)) for k, v in block.get("run_id_whole", {}).items()}
    except (KeyError, TypeError, ValueError) as exc:
        raise ValueError(f"scenario_changes: a block without kind, group, campaign and its columns ({exc})") from None
    if kind not in _SCENARIO_KINDS or not len(ids) == len(tails) == len(passed):
        raise ValueError(f"scenario_changes: block {kind.value}/{group}: expected a scenario kind and columns "
                         f"of one length, got {len(ids)}, {len(tails)}, {len(passed)}")
    out = []
    for i, (sid, tail, ok) in enumerate(zip(ids, tails, passed)):
        run = whole[i] if i in whole else f"{sid}{tail}"
        side = {"run_id": run, "baseline_run_id": None, "after": ok} if kind is ChangeKind.NEW_SCENARIO else \
            {"run_id": None, "baseline_run_id": run, "before": ok}
        out.append({"kind": kind.value, "key": entry_key(group, sid), "campaign": campaign, "scenario_id": sid, **side})
    return out


def comparison_file(comparison: Comparison) -> dict[str, Any]:
    """comparison.json's content: as model_dump, with the new and missing scenarios as columns
    per (kind, group, campaign): scenario ids, each run id as what follows its scenario id in it
    (`<scenario id>~<hash>`; `run_id_whole` by index where it does not start with it), and the
    verdict (tonight's for a new scenario, the baseline's for a missing one)."""
    data = comparison.model_dump(mode="json")
    blocks: dict[tuple[str, str, str], dict[str, Any]] = {}
    kept = []
    for c in comparison.changes:
        if c.kind not in _SCENARIO_KINDS:
            kept.append(c.model_dump(mode="json"))
            continue
        group = c.key[: len(c.key) - len(c.scenario_id) - 1]
        if entry_key(group, c.scenario_id) != c.key:      # not '<group>/<scenario id>': keep it whole
            kept.append(c.model_dump(mode="json"))
            continue
        block = blocks.setdefault((c.kind.value, group, c.campaign), {
            "kind": c.kind.value, "group": group, "campaign": c.campaign, "scenario_id": [], "run_id_tail": [],
            "passed": [], "run_id_whole": {}})
        run = c.run_id if c.kind is ChangeKind.NEW_SCENARIO else c.baseline_run_id
        if run is not None and run.startswith(c.scenario_id):
            block["run_id_tail"].append(run[len(c.scenario_id):])
        else:
            block["run_id_whole"][str(len(block["scenario_id"]))] = run
            block["run_id_tail"].append("")
        block["scenario_id"].append(c.scenario_id)
        block["passed"].append(c.after if c.kind is ChangeKind.NEW_SCENARIO else c.before)
    data["changes"] = kept
    data["scenario_changes"] = list(blocks.values())
    return data
