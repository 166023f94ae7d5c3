"""Failed runs labelled `avoidable` (a witness passes every applicable oracle) or `unavoidable`.

A witness belongs to the encounter, not to the navigator that failed it: the search replaces
own ship's navigator. So the failed runs are grouped by encounter (the scenario with its own
navigator set aside) and each encounter is searched once, however many navigators failed it;
every failed run of it gets that encounter's label and witness.

Sampling: by default every failed run is labelled; with `sample` = K, at most K failed runs per
navigator, drawn without replacement by a generator seeded from the campaign name and the
navigator (`np.random.default_rng`), so the sample is the same on every rerun and machine.

Workers: with `workers` > 1 each stage's candidate runs are shared among worker processes
(harness.witness.search); the labels are the same for any number of workers.

Labels are stored beside the runs (harness.witness.store) with a scenario file per witness, so
each label carries the command that replays its witness: `mvff run <file>`.
"""

from __future__ import annotations

import hashlib
from collections.abc import Collection, Sequence
from dataclasses import dataclass

import numpy as np

from harness.oracles import OracleName
from harness.pipeline import BASELINE_NAVIGATOR, HarnessContext
from harness.witness.family import DEFAULT_GRID, WitnessGrid
from harness.witness.search import WitnessResult, search_witnesses
from mvff.scenario import Scenario

__all__ = ["DEFAULT_SAMPLE", "campaign_runs_to_label", "summary_lines", "FailedRun", "WitnessLabel", "WitnessMode", "encounter_key", "label_failures", "sample_failures"]


# Runs labelled per navigator by default: all failures of a ci campaign (70 encounters), a
# sample of a nightly's thousands (a few minutes of search on 2 cores).
DEFAULT_SAMPLE = 100


class WitnessMode:
    """`--witness`: label the failed runs (the default), every run, or none."""

    FAILURES = "failures"
    ALL = "all"
    NONE = "none"
    CHOICES = (FAILURES, ALL, NONE)


@dataclass(frozen=True)
class FailedRun:
    """A stored (or just judged) run to label: its id, campaign, navigator name and scenario."""

    run_id: str
    campaign: str
    navigator: str
    scenario: Scenario
    passed: bool = False


@dataclass(frozen=True)
class WitnessLabel:
    run_id: str
    campaign: str
    navigator: str
    witness: WitnessResult


def encounter_key(scenario: Scenario) -> str:
    """The encounter a run poses, whatever navigator steered it: the content hash of its
    scenario steered by the baseline (params dropped)."""
    return scenario.with_navigator(BASELINE_NAVIGATOR).content_hash()


def sample_failures(runs: Sequence[FailedRun], sample: int | None) -> list[FailedRun]:
    """All of `runs`, or at most `sample` per (campaign, navigator), in their given order."""
    if sample is None:
        return list(runs)
    if isinstance(sample, bool) or not isinstance(sample, int) or sample < 1:
        raise ValueError(f"the witness sample must be a positive integer, got {sample!r}")
    groups: dict[tuple[str, str], list[int]] = {}
    for k, r in enumerate(runs):
        groups.setdefault((r.campaign, r.navigator), []).append(k)
    keep: set[int] = set()
    for (campaign, navigator), ks in groups.items():
        if len(ks) <= sample:
            keep.update(ks)
            continue
        seed = int.from_bytes(hashlib.sha256(f"witness:{campaign}:{navigator}".encode()).digest()[:8], "big")
        keep.update(ks[j] for j in np.random.default_rng(seed).choice(len(ks), size=sample, replace=False))
    return [r for k, r in enumerate(runs) if k in keep]


def label_failures(runs: Sequence[FailedRun], ctx: HarnessContext, *, grid: WitnessGrid = DEFAULT_GRID,
                   not_applicable: Collection[OracleName] = (), workers: int = 1,
                   pool=None) -> list[WitnessLabel]:
    """One label per run of `runs` (each encounter searched once, by `workers` processes or the
    caller's warm `pool`, harness.campaign.pool), in the given order."""
    keys = [encounter_key(r.scenario) for r in runs]
    first: dict[str, int] = {}
    for k, key in enumerate(keys):
        first.setdefault(key, k)
    order = list(first)
    results = search_witnesses([runs[first[key]].scenario for key in order], ctx, grid,
                               not_applicable=not_applicable, workers=workers, pool=pool)
    by_key = dict(zip(order, results))
    return [WitnessLabel(r.run_id, r.campaign, r.navigator, by_key[key]) for r, key in zip(runs, keys)]


def summary_lines(labels: Sequence[WitnessLabel], replay_of=None, examples: int = 3) -> list[str]:
    """The witness part of a campaign summary: per navigator, the labelled runs and the share
    avoidable; every unavoidable run with the oracles its closest candidate fails; a few
    avoidable examples with the command that replays the witness (`replay_of(label)` -> a path,
    or None when nothing was stored)."""
    lines: list[str] = []
    by_nav: dict[str, list[WitnessLabel]] = {}
    for lab in labels:
        by_nav.setdefault(lab.navigator, []).append(lab)
    for nav, labs in by_nav.items():
        n_av = sum(lab.witness.found for lab in labs)
        lines.append(f"witness: navigator {nav}: {len(labs)} run(s) labelled, {n_av} avoidable "
                     f"({100 * n_av / len(labs):.0f} %), {len(labs) - n_av} unavoidable")
        for lab in labs:
            w = lab.witness
            if not w.found:
                lines.append(f"  unavoidable {lab.run_id}: no manoeuvre among {w.n_candidates} candidates passes; "
                             f"closest {w.spec} fails {', '.join(w.failed)}")
        shown = [lab for lab in labs if lab.witness.found][:examples]
        for lab in shown:
            where = replay_of(lab) if replay_of is not None else None
            lines.append(f"  avoidable {lab.run_id}: {lab.witness.spec}"
                         + (f"; replay: mvff run {where}" if where is not None else ""))
    return lines


def campaign_runs_to_label(config, result, mode: str) -> list[FailedRun]:
    """A campaign's runs that `mode` labels (failures or all), with their scenarios regenerated
    from the campaign config (a CampaignConfig and its CampaignResult)."""
    from harness.campaign.runner import WorkUnit, unit_scenarios
    from mvff.navigators.registry import resolve_navigator

    if mode == WitnessMode.NONE:
        return []
    encounters = config.encounters()
    spec_of = {resolve_navigator(n).name: n for n in config.navigators}
    out = []
    for s in result.summaries:
        if mode == WitnessMode.FAILURES and s.passed:
            continue
        scenario = unit_scenarios(config, WorkUnit(0, spec_of[s.navigator], 0, (s.index,)), encounters)[0]
        out.append(FailedRun(s.run_id, result.name, s.navigator, scenario, s.passed))
    return out
