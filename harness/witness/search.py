"""The witness search: for each encounter, a `manoeuvre` that passes every applicable oracle.

Each encounter is stripped of its own navigator and steered by the `manoeuvre` navigator with
the candidates of harness.witness.family, stage by stage (hold; coarse grid; full grid; the
hold and the coarse grid judged in one round, `_search`). The
candidates of all pending encounters of a stage are rows of simulator batches (no Python loop
per candidate), judged by the pipeline's own `harness.pipeline.judge_oracles` with the caller's oracle
profile, classification and rule base: the same verdicts `mvff run` gives the witness scenario.

The counterfactual (the no-avoidance run the oracles measure alterations against) depends on the
encounter only, not on the candidate, so each batch simulates it once per encounter and every
candidate of that encounter is judged against that one run (the pipeline's
`simulate_with_counterfactual` would simulate it once per candidate). Scenarios with navigating
targets, whose counterfactual traffic depends on own ship, take the pipeline's own path.

Workers: with `workers` > 1 each round after the first (the one-step runs that time stage 1,
`_start_anchors`) has its jobs (encounter, candidate), in their order, cut into `workers`
contiguous slices of near-equal cost (time steps times ships), judged by this process and
`workers` - 1 worker processes (spawn, as the campaign's) that live for the whole search and
start while this process judges the first round. A slice that cuts an
encounter simulates its counterfactual in both. Given the caller's warm worker processes instead
(`pool`, harness.campaign.pool: `mvff campaign` and `mvff nightly` keep the campaign's), every
stage, the first included, is cut into one slice per process and this process judges none.
Nothing of a job's result depends on the slice: runs of a simulator batch
are independent of each other (tests/harness/test_pipeline.py) and the ranking happens here, so
the results are the same for any number of workers (tests/harness/witness/test_witness.py).
Stages are cut whole rather than encounters dealt to workers: the search costs a few runs for an
encounter with a witness in stage 1 and the full grid for one without, so halves of the
encounters are unequal work, and smaller batches cost more per run.

The result per encounter (`WitnessResult`): the witness (the passing candidate with the largest
min-passing-distance margin, then the earliest in the family's order), or, when no candidate of
any stage passes, the closest one (fewest failed oracles, then the largest passing-distance
margin) with the oracles it fails.
"""

from __future__ import annotations

import json
import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass, field

import numpy as np

from harness.oracles import OracleName, OracleResult, run_passed
from harness.pipeline import BASELINE_NAVIGATOR, HarnessContext, evaluate_batch, judge_oracles
from harness.witness.family import DEFAULT_GRID, HOLD, N_STAGES, Anchor, WitnessGrid, candidates
from mvff.navigators.manoeuvre import Manoeuvre, ManoeuvreParams
from mvff.scenario import Scenario
from mvff.sim import simulate
from mvff.sim.simulator import build_batch, group_for_batching

__all__ = ["AVOIDABLE", "DEFAULT_BATCH_RUNS", "UNAVOIDABLE", "WitnessResult", "as_manoeuvre", "search_witnesses",
           "witness_spec"]

AVOIDABLE = "avoidable"
UNAVOIDABLE = "unavoidable"
# Below these the search stays in this process: a worker's start (spawn, imports, compiled
# kernels loaded from their cache: about 2 s) costs more than it would save, and a stage this
# small costs less than handing it out.
MIN_PARALLEL_ENCOUNTERS = 16
MIN_PARALLEL_JOBS = 64

# Runs per simulator batch: the campaign's unit size (harness.campaign.runner.DEFAULT_BATCH_SIZE),
# where the simulator's cost per run has levelled off and a batch's arrays stay near 0.3 GB.
DEFAULT_BATCH_RUNS = 500


def as_manoeuvre(scenario: Scenario, params: ManoeuvreParams) -> Scenario:
    """The scenario steered by the `manoeuvre` navigator with `params` (shared navigator fields
    and everything else kept): what `mvff run` replays."""
    nav = scenario.own_ship.navigator.model_copy(update={"kind": Manoeuvre.name,
                                                         "params": params.model_dump(mode="json")})
    return scenario.model_copy(update={"own_ship": scenario.own_ship.model_copy(update={"navigator": nav})})


def witness_spec(params: ManoeuvreParams) -> str:
    """`manoeuvre {json params}`: the navigator and its params table, one line."""
    return f"{Manoeuvre.name} " + json.dumps(params.model_dump(mode="json"), sort_keys=True, separators=(",", ":"))


@dataclass(frozen=True)
class WitnessResult:
    """One encounter's search. `params` is the witness when `found`, else the closest candidate;
    `margins` the worst margin per applicable oracle of that candidate (oracle units); `failed`
    the oracles it fails (empty when found)."""

    scenario_id: str
    found: bool
    n_candidates: int
    params: ManoeuvreParams
    margins: dict[str, float]
    failed: tuple[str, ...]
    scenario: Scenario = field(repr=False)

    @property
    def label(self) -> str:
        return AVOIDABLE if self.found else UNAVOIDABLE

    @property
    def spec(self) -> str:
        return witness_spec(self.params)

    def margins_json(self) -> str:
        return json.dumps({k: (v if math.isfinite(v) else None) for k, v in self.margins.items()},
                          sort_keys=True, separators=(",", ":"), allow_nan=False)

    def to_dict(self) -> dict:
        return {"scenario_id": self.scenario_id, "label": self.label, "found": self.found,
                "n_candidates": self.n_candidates, "witness_spec": self.spec,
                "params": self.params.model_dump(mode="json"), "margins": json.loads(self.margins_json()),
                "failed_oracles": list(self.failed)}


@dataclass
class _Best:
    key: tuple
    params: ManoeuvreParams
    results: list[OracleResult]
    passed: bool


def _passing_margin(results: Sequence[OracleResult]) -> float:
    m = [r.margin for r in results if r.applicable and r.name is OracleName.MIN_PASSING_DISTANCE
         and math.isfinite(r.margin)]
    return min(m) if m else math.inf


def _rank(order: int, results: Sequence[OracleResult]) -> tuple:
    """Smaller is better: passing first, then fewer failed oracles, a larger passing margin, the
    family's order."""
    failed = {r.name for r in results if r.applicable and not r.passed}
    return (len(failed), -_passing_margin(results), order)


def _margins(results: Sequence[OracleResult]) -> dict[str, float]:
    out: dict[str, float] = {}
    for r in results:
        if r.applicable:
            m = float(r.margin) if math.isfinite(r.margin) else math.nan
            out[r.name.value] = m if r.name.value not in out or not math.isfinite(out[r.name.value]) \
                else min(out[r.name.value], m)
    return out


def _stand_alone(scenario: Scenario) -> bool:
    return not any(o.navigator is not None for o in scenario.obstacles)


def _judge_candidates(bases: Sequence[Scenario], jobs: Sequence[tuple[int, ManoeuvreParams]],
                      ctx: HarnessContext, not_applicable: Collection[OracleName],
                      batch_runs: int) -> list[tuple[list[OracleResult], list[Anchor]]]:
    """(oracle results, the run's targets as anchors) of every job (encounter index into `bases`,
    params), in job order.

    Jobs of one encounter stay in one batch with its single counterfactual run."""
    from harness.campaign.runner import mark_not_applicable

    out: list[tuple[list[OracleResult], list[Anchor]] | None] = [None] * len(jobs)
    by_encounter: dict[int, list[int]] = {}
    for k, (i, _) in enumerate(jobs):
        by_encounter.setdefault(i, []).append(k)
    order = sorted(by_encounter)
    groups = group_for_batching([bases[i] for i in order])   # (shared dt_min and inner steps)
    for group in groups:
        # Longest first, so that each batch holds runs of near one duration: a batch steps until
        # its longest run ends, and in index order the stage's batches mixed 39 and 105 min
        # runs (100 encounters of an mvff campaign: 16.4-17.1 against 19.5-20.6 CPU s, the
        # same results; a batch's runs are independent of each other, tests/harness/test_pipeline.py).
        encs = sorted((order[g] for g in group), key=lambda i: -bases[i].duration_min)
        batch: list[list[int]] = [[]]
        for i in encs:
            if batch[-1] and sum(len(by_encounter[e]) + 1 for e in batch[-1]) + len(by_encounter[i]) + 1 > batch_runs:
                batch.append([])
            batch[-1].append(i)
        for chunk in batch:
            plain = [i for i in chunk if _stand_alone(bases[i])]
            for i in chunk:
                if i not in plain:   # navigating targets: the pipeline's own counterfactual per run
                    ks = by_encounter[i]
                    res = evaluate_batch([as_manoeuvre(bases[i], jobs[k][1]) for k in ks], ctx)
                    res = mark_not_applicable(res, not_applicable)
                    for row, k in enumerate(ks):
                        out[k] = (res.oracle_results[row], _anchors_of(res, row))
            if not plain:
                continue
            ks = [k for i in plain for k in by_encounter[i]]
            runs = [as_manoeuvre(bases[jobs[k][0]], jobs[k][1]) for k in ks]
            cf_row = {i: len(runs) + n for n, i in enumerate(plain)}
            cfs = [bases[i].with_navigator(BASELINE_NAVIGATOR) for i in plain]
            traj = simulate(build_batch(runs + cfs), ctx.sim)
            cf = traj.select(np.array([cf_row[jobs[k][0]] for k in ks], dtype=np.intp))
            res = mark_not_applicable(judge_oracles(traj.select(np.arange(len(runs))), ctx, cf), not_applicable)
            for row, k in enumerate(ks):
                out[k] = (res.oracle_results[row], _anchors_of(res, row))
    return [r if r is not None else ([], []) for r in out]


def _cost(scenario: Scenario) -> float:
    """A run's relative cost, for cutting a stage into equal work: its time steps, each carrying
    own ship and every target through the simulation and the oracles."""
    return scenario.duration_min / scenario.dt_min * (1 + len(scenario.obstacles))


def _cuts(costs: Sequence[float], parts: int) -> list[int]:
    """Boundaries of `parts` contiguous slices of `costs` whose sums are near equal."""
    total = np.cumsum(costs)
    # Each slice ends with the job that brings its running sum to its share.
    inner = (np.searchsorted(total, total[-1] * np.arange(1, parts) / parts) + 1).clip(0, len(costs)).tolist()
    return [0, *inner, len(costs)]


def _warm_up(scenario: Scenario, ctx: HarnessContext) -> None:
    """A worker's first task, while this process judges the first round alone (the one-step
    runs of `_start_anchors`): its imports and its compiled kernels' first load, by judging one
    hold run (about 1.5 s)."""
    _judge_candidates([scenario], [(0, HOLD)], ctx, (), 1)


class _Judges:
    """Where a stage's jobs are judged: here alone, or here and in `workers` - 1 spawned
    processes, this process taking the first slice (module doc); or, given the caller's warm
    `pool`, in its processes alone, every stage, one slice per process (the pool's processes
    fill the cores; in `mvff campaign` this process has loaded no kernels)."""

    def __init__(self, workers: int, bases: Sequence[Scenario], ctx: HarnessContext, pool=None):
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise ValueError(f"the witness search's workers must be a positive integer, got {workers!r}")
        self.external = pool is not None
        self.workers = pool.workers if self.external else (workers if len(bases) >= MIN_PARALLEL_ENCOUNTERS else 1)
        self._first = (bases[0], ctx) if bases else None
        self._pool = pool.executor if self.external else None
        self._calls = 0

    def __enter__(self) -> "_Judges":
        if self.workers > 1 and not self.external:
            from harness.campaign.pool import spawn_executor

            # Started now, so the workers' start overlaps the first round, judged here alone (the
            # one-step runs: the merged round's slices then wait for the workers still starting).
            self._pool = spawn_executor(self.workers - 1)
            for _ in range(self.workers - 1):
                self._pool.submit(_warm_up, *self._first)
        return self

    def __exit__(self, *exc) -> None:
        if self._pool is not None and not self.external:
            self._pool.shutdown(wait=True, cancel_futures=True)

    def judge(self, bases: Sequence[Scenario], jobs: Sequence[tuple[int, ManoeuvreParams]], ctx: HarnessContext,
              not_applicable: Collection[OracleName], batch_runs: int):
        self._calls += 1
        small = len(jobs) < MIN_PARALLEL_JOBS
        if not self.external and (self._pool is None or self._calls == 1 or small):
            return _judge_candidates(bases, jobs, ctx, not_applicable, batch_runs)
        # Without the caller's pool this process judges the first slice itself.
        here = 0 if self.external else 1
        slices = self._slices(bases, jobs, 1 if small else self.workers)
        futures = [self._pool.submit(_judge_candidates, b, j, ctx, tuple(not_applicable), batch_runs)
                   for b, j in slices[here:]]
        first = _judge_candidates(*slices[0], ctx, not_applicable, batch_runs) if here else []
        return first + [r for f in futures for r in f.result()]

    @staticmethod
    def _slices(bases: Sequence[Scenario], jobs: Sequence[tuple[int, ManoeuvreParams]], parts: int):
        """`parts` contiguous slices of `jobs` of near-equal cost, each with only its encounters
        (renumbered)."""
        cuts = _cuts([_cost(bases[i]) for i, _ in jobs], parts)
        slices = []
        for lo, hi in zip(cuts, cuts[1:]):
            if lo == hi:
                continue
            # Each slice carries only its encounters, renumbered.
            mine = sorted({i for i, _ in jobs[lo:hi]})
            local = {i: n for n, i in enumerate(mine)}
            slices.append(([bases[i] for i in mine], [(local[i], p) for i, p in jobs[lo:hi]]))
        return slices


def search_witnesses(scenarios: Sequence[Scenario], ctx: HarnessContext, grid: WitnessGrid = DEFAULT_GRID, *,
                     not_applicable: Collection[OracleName] = (), batch_runs: int = DEFAULT_BATCH_RUNS,
                     stages: int = N_STAGES, workers: int = 1, pool=None) -> list[WitnessResult]:
    """One `WitnessResult` per scenario (its own navigator is replaced; see the module doc),
    the same for any number of `workers`. pool: the caller's warm worker processes
    (`harness.campaign.pool.WorkerPool`), used in place of `workers` for every stage."""
    bases = list(scenarios)
    with _Judges(workers, bases, ctx, pool) as judges:
        return _search(bases, ctx, grid, not_applicable, batch_runs, stages, judges)


def _search(bases: list[Scenario], ctx: HarnessContext, grid: WitnessGrid, not_applicable: Collection[OracleName],
            batch_runs: int, stages: int, judges: _Judges, *, merge_first: bool = True) -> list[WitnessResult]:
    """Stage 0 (hold) and stage 1 (the coarse grid) are judged together, in one round: stage
    1's candidates are timed on the anchors the hold run gives, and those come from its first
    sample alone (`_anchors_of`), so a run of each encounter's first guidance step gives them
    (`_start_anchors`). An encounter whose hold passes keeps the hold, and its stage-1 runs are
    left unread: the results are those of the stage-by-stage search. Why: stage 0 is one run
    and a counterfactual per encounter, batches small enough that the simulator's cost per step
    rather than per run sets their time (1.1 to 1.2 s of wall for 100 encounters on 2 workers,
    about as long as stage 1's 511 candidates took at twice the rate), and a hold that passes
    is rare among failed runs (none of an mvff campaign's 100 sampled failures). merge_first:
    False judges stage by stage, the reference tests/harness/witness/test_witness.py compares with."""
    n = len(bases)
    best: list[_Best | None] = [None] * n
    tried = [0] * n
    pending = list(range(n))
    merged = merge_first and stages >= 2 and n > 0
    anchors = _start_anchors(bases, ctx, not_applicable, batch_runs, judges) if merged else [[] for _ in range(n)]

    def take(i: int, params: ManoeuvreParams, res: list[OracleResult]) -> None:
        key = _rank(tried[i], res)
        tried[i] += 1
        if best[i] is None or key < best[i].key:
            best[i] = _Best(key, params, res, run_passed(res))

    stage = 0
    if merged:
        jobs = [(i, p) for i in pending for p in (HOLD, *candidates(1, anchors[i], grid))]
        results = judges.judge(bases, jobs, ctx, not_applicable, batch_runs)
        hold_passed, retimed = [False] * n, [False] * n
        for (i, params), (res, seen) in zip(jobs, results):
            if params == HOLD:      # each encounter's first job; stage 1 holds no hold
                # The premise of the merged round; should the full hold ever disagree, its
                # stage 1 is judged again on the hold's own anchors (below), as stage by stage.
                retimed[i] = seen != anchors[i]
                anchors[i] = seen
                take(i, params, res)
                hold_passed[i] = best[i].passed
            elif not hold_passed[i] and not retimed[i]:   # after a passing hold, stage 1 is not tried
                take(i, params, res)
        again = [(i, p) for i in pending if retimed[i] and not hold_passed[i] for p in candidates(1, anchors[i], grid)]
        if again:
            for (i, params), (res, _) in zip(again, judges.judge(bases, again, ctx, not_applicable, batch_runs)):
                take(i, params, res)
        pending = [i for i in pending if not best[i].passed]
        stage = 2
    for stage in range(stage, stages):
        jobs = [(i, p) for i in pending for p in candidates(stage, anchors[i], grid)]
        if not jobs:
            break
        results = judges.judge(bases, jobs, ctx, not_applicable, batch_runs)
        for (i, params), (res, seen) in zip(jobs, results):
            if stage == 0:
                anchors[i] = seen
            take(i, params, res)
        pending = [i for i in pending if not best[i].passed]
        if not pending:
            break
    out = []
    for i, s in enumerate(bases):
        b = best[i]
        failed = tuple(sorted({r.name.value for r in b.results if r.applicable and not r.passed}))
        out.append(WitnessResult(s.id, b.passed, tried[i], b.params, _margins(b.results), failed,
                                 as_manoeuvre(s, b.params)))
    return out


def _start_anchors(bases: Sequence[Scenario], ctx: HarnessContext, not_applicable: Collection[OracleName],
                   batch_runs: int, judges: _Judges) -> list[list[Anchor]]:
    """Each encounter's anchors as its hold run gives them: the hold judged on a copy of the
    encounter that lasts one guidance step. `_anchors_of` reads the run's first sample only
    (own ship's role towards each target, classified from the initial situation, and the TCPA
    predicted at t = 0), which is the scenario's initial state whatever steers it and however
    long it lasts; `_search` checks each against its full hold run (and, should one ever differ,
    judges that encounter's stage 1 again on the hold's own anchors)."""
    probes = [s.model_copy(update={"duration_min": s.dt_min}) for s in bases]
    return [seen for _, seen in judges.judge(probes, [(i, HOLD) for i in range(len(probes))], ctx, not_applicable,
                                             batch_runs)]


def _anchors_of(res, row: int) -> list[Anchor]:
    """A run's targets as anchors: own ship's role towards each (its encounter type at t = 0) and
    the time of its CPA predicted at t = 0 (targets keep course and speed; own ship holds)."""
    out = []
    t0 = float(res.trajectory.t_min[0])
    for j in range(res.encounters.shape[1]):
        role = res.encounters[row, j]
        if role in (None, "no-risk") or not res.trajectory.target_present[row, j]:
            continue
        tcpa0 = float(res.cpa.tcpa_min[row, j, 0])
        if math.isfinite(tcpa0) and tcpa0 > 0.0:
            out.append(Anchor(str(role), round(t0 + tcpa0, 1)))
    return out
