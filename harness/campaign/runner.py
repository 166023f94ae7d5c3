"""Campaigns: many generated encounters per navigator, simulated in work units on any backend.

A work unit is (navigator, chunk of encounter indices; chunks group encounters of similar
duration, see `CampaignConfig.units`). It builds its scenarios from its encounters (sent with it
by the campaign's process, or generated from (seed, indices)), simulates them as one batch
(`harness.pipeline.evaluate_batch`), stores its part files when `out` is set and returns only
compact `RunSummary` records, so only encounter specs and summaries cross process boundaries
and memory does not grow with trajectories.

Backends: in-process (workers = 1), local processes (`ProcessPoolExecutor`, spawn context) or a
Dask distributed scheduler (`distributed.Client(address).get_executor()`). The units are planned
in the calling process, a unit's batch is the same whatever runs it, and results are merged in a
fixed order, so the summaries and the stored rows are identical for every backend and worker
count (for one count and batch_size).

Resume: units whose runs are all committed to the campaign in `out`, and whose selected MCAP
recordings are all on disk, are not simulated again; their summaries are read back from the
stored runs table. A unit is complete only when all its files are: one whose recordings are
missing (killed between its runs and its recordings, or rerun asking for more recordings, e.g.
`--mcap all`) is simulated again and writes just the missing recordings. A unit that was only partly committed
(interrupted between its part files) is simulated again as a whole, so its batch, and hence
every stored value, is exactly what an uninterrupted campaign would have stored, and only its
missing runs are written (`store_batch` skips committed ones).

Campaign name `<profile>-s<seed>-n<count>` (plus `-g<8 hex>` when the encounter kinds, the
generation config, the oracles taken as not applicable or the oracle profile's thresholds differ
from the defaults): a path-safe token naming the Hive partition `campaign=<name>` of the stored
runs.

The oracle profile (`CampaignConfig.oracles`) travels with the config, so every unit, on any
backend, judges with it whatever context `ctx_factory` builds.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import re
import sys
from collections.abc import Callable, Collection, Iterator, Mapping, Sequence
from concurrent.futures import FIRST_COMPLETED, Future, wait
from dataclasses import dataclass, field
from enum import Enum
from pathlib import Path
from typing import TYPE_CHECKING, Any

from harness.campaign.generate import ALL_KINDS, generate_encounters, generate_scenarios, parse_kinds
from harness.campaign.pool import WorkerPool, spawn_executor
from harness.campaign.summary import RunSummary, matrix_kind, summary_from_row
from harness.encounters import GenerationConfig
from harness.oracles import OracleConfig, OracleName, OracleResult, default_oracle_config
from harness.pipeline import (BatchResult, CounterfactualCache, HarnessContext, OracleVerdicts, evaluate_batch,
                              primary_encounter, run_id)
from harness.storage.store import McapSelection, StepsSelection, missing_recordings, run_columns, store_batch
from mvff.errors import InputError, Verbatim
from mvff.navigators.registry import resolve_navigator
from mvff.scenario import NavigatorKind, Scenario
from mvff.sim.simulator import NavigatorStepError

if TYPE_CHECKING:
    from harness.campaign.generation_profile import Realism

__all__ = [
    "DATASET_DIR",
    "DEFAULT_BATCH_SIZE",
    "DEFAULT_NOT_APPLICABLE",
    "MAX_DEFAULT_WORKERS",
    "PROFILE_COUNTS",
    "CampaignConfig",
    "CampaignResult",
    "Profile",
    "UnitResult",
    "UnitsFailed",
    "WorkUnit",
    "default_workers",
    "run_campaign",
    "run_unit",
]

SOURCE = "mvff campaign"
# The layout `mvff run --out DIR` uses too: DIR/dataset (Parquet), DIR/mcap (recordings).
DATASET_DIR = "dataset"


class Profile(str, Enum):
    CI = "ci"
    NIGHTLY = "nightly"


# ci: 10 encounters of each of the 7 kinds, a few seconds per navigator; nightly: 10,000
# encounters (about 1,430 per kind), enough to see 1-in-1000 failures per kind.
PROFILE_COUNTS: dict[Profile, int] = {Profile.CI: 10 * len(ALL_KINDS), Profile.NIGHTLY: 10_000}
# Runs per work unit. The simulator's cost per run falls with batch size up to a few hundred
# runs (its per-step overhead is shared) and was measured at 28, 15 and 13 ms per run for
# batches of 200, 500 and 1000 generated encounters (2 cores); 500 keeps a unit's arrays near
# 0.3 GB and gives 20 units per navigator in a nightly for load balance.
DEFAULT_BATCH_SIZE = 500
# Default worker processes = the CPUs available, at most this many: the simulator is
# single-threaded numpy, so processes scale with cores, while each holds one unit's batch.
MAX_DEFAULT_WORKERS = 8
# Oracles a campaign can set aside (marked not applicable, with a note). None by default:
# generated encounters put the goal where own ship arrives shortly before the run ends
# (harness.encounters.situation.GOAL_SLACK_MIN), so goal-reached is a real check.
DEFAULT_NOT_APPLICABLE: tuple[OracleName, ...] = ()
NOT_APPLICABLE_NOTE = "set aside for this campaign (CampaignConfig.not_applicable)"
SCHEDULER_RE = re.compile(r"^(tcp|tls)://[^\s/]+:\d{1,5}$")


def default_workers() -> int:
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:  # not on every platform
        cpus = os.cpu_count() or 1
    return max(1, min(MAX_DEFAULT_WORKERS, cpus))


def enum_value(kind: type[Enum], value: Any, field_name: str, source: str = SOURCE) -> Any:
    """`value` (a member or its value) as a member of `kind`; else an InputError naming
    `source`, the field and every allowed value (the nightly's config checks its own this way)."""
    try:
        return kind(getattr(value, "value", value))
    except ValueError:
        raise InputError(source, field_name, "one of " + ", ".join(m.value for m in kind), value) from None


def _positive_int(value: Any, field_name: str, *, allow_zero: bool = False) -> int:
    low = 0 if allow_zero else 1
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise InputError(SOURCE, field_name, f"an integer >= {low}", value)
    return value


@dataclass(frozen=True)
class WorkUnit:
    """Some encounters (ascending indices) for one navigator; `index` orders units when merging.

    navigator: the navigator's spec string (mvff.navigators.registry), never a class: each
    worker process resolves it, so it runs what was named or fails, on every backend."""

    index: int
    navigator: str
    chunk: int
    indices: tuple[int, ...]

    @property
    def navigator_name(self) -> str:
        return resolve_navigator(self.navigator).name

    @property
    def part_name(self) -> str:
        return f"{navigator_token(self.navigator)}-c{self.chunk:04d}"


def navigator_token(spec: str) -> str:
    """A path-safe token for a navigator spec: a registered name is its own token; a module or
    file spec is its navigator's name and 8 hex of the spec (two files may share a name)."""
    if ":" not in spec:
        return spec
    return f"{resolve_navigator(spec).name}-{hashlib.sha256(spec.encode()).hexdigest()[:8]}"


def _navigator_spec(value: Any) -> str:
    spec = getattr(value, "value", value)
    if not isinstance(spec, str):
        raise InputError(SOURCE, "navigator", "a navigator spec (a name, package.module:Class or file.py:Class)", value)
    resolve_navigator(spec)          # NavigatorLoadError (exit 2) lists what is available
    return spec


# The navigators a campaign runs when none is named: MVFF and its two baselines. SB-MPC is
# selected with --navigator sbmpc (it costs about 300x MVFF per guidance step, benchmarks).
DEFAULT_NAVIGATORS = (NavigatorKind.MVFF.value, NavigatorKind.TRACK_KEEPING.value, NavigatorKind.VFF.value)


@dataclass(frozen=True)
class CampaignConfig:
    """A campaign. Every default is documented where it is defined (module constants above).

    profile: `ci` (PROFILE_COUNTS: 70 encounters) or `nightly` (10,000); sets the default count.
    seed: 0. Encounter k is drawn from np.random.default_rng([seed, k]).
    count: None = the profile's count.
    navigators: all three (mvff, track-keeping, vff), each run on the same encounters.
    batch_size: DEFAULT_BATCH_SIZE encounters per work unit.
    workers: None = default_workers(); 1 = in-process. Ignored with a scheduler (Dask decides).
    scheduler: None, or a Dask scheduler address `tcp://HOST:PORT`.
    scheduler_timeout_s: 10 s to connect to the scheduler before giving up (InputError).
    out: None = nothing stored; else runs under out/dataset, recordings under out/mcap.
    mcap: which runs get an MCAP recording with `out` (store.py): by default `collisions+worst`,
        every collision and the mcap_worst_n most severe runs of the campaign per navigator
        (issue 23's bounded set; MVFF's 10,000-encounter campaign of seed 11: 652 recordings,
        110 MB). The nightly keeps `most-severe`, the mcap_worst_n most severe alone (collisions
        rank first), for its 20 MB night (harness.nightly.NightlyConfig.mcap). Any other stored
        run is recorded later with `mvff record`;
    mcap_worst_n: 10 (per navigator and campaign for `collisions+worst` and `most-severe`, per
        unit otherwise).
    steps: whose steps tables are stored with `out`: by default `most-severe`, each unit's 10
        most severe runs (store.STEPS_WORST_N; among them the campaign's recorded ones);
        `failures` adds every run that failed a safety check. The others have their trajectory
        digest, to be re-simulated on demand (`mvff record`).
    kinds: ALL_KINDS (five COLREG types, static, multi), cycled k % len(kinds).
    generation: GenerationConfig() (harness.encounters.construct documents its defaults).
    not_applicable: DEFAULT_NOT_APPLICABLE, oracles whose results are marked not applicable
        (with a note) before judging and storing.
    oracles: the oracle profile that judges every run (default: the packaged default profile).
    realism: None; a generation profile's realism factors (harness.campaign.generation_profile).
    """

    profile: Profile = Profile.CI
    seed: int = 0
    count: int | None = None
    navigators: tuple[str, ...] = DEFAULT_NAVIGATORS
    batch_size: int = DEFAULT_BATCH_SIZE
    workers: int | None = None
    scheduler: str | None = None
    scheduler_timeout_s: float = 10.0
    out: Path | None = None
    mcap: McapSelection = McapSelection.COLLISIONS_AND_WORST
    mcap_worst_n: int = 10
    kinds: tuple[str, ...] = ALL_KINDS
    generation: GenerationConfig = field(default_factory=GenerationConfig)
    not_applicable: tuple[OracleName, ...] = DEFAULT_NOT_APPLICABLE
    oracles: OracleConfig = field(default_factory=default_oracle_config)
    # Current, wind drift, sensors and ship size drawn per encounter (a generation profile's
    # [realism]); None = still water, exact sensors, point ships.
    realism: Realism | None = None
    steps: StepsSelection = StepsSelection.MOST_SEVERE

    def __post_init__(self) -> None:
        set_ = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731  (frozen)
        set_("profile", enum_value(Profile, self.profile, "profile"))
        _positive_int(self.seed, "seed", allow_zero=True)
        if self.count is not None:
            _positive_int(self.count, "count")
        navs = tuple(_navigator_spec(n) for n in self.navigators)
        names = [resolve_navigator(n).name for n in navs]
        if not navs or len(set(names)) != len(names):
            # Summaries and the matrix are per navigator name: two specs of one name would merge.
            raise InputError(SOURCE, "navigator", "one or more navigators with distinct names",
                             [f"{n} ({name})" for n, name in zip(navs, names)])
        set_("navigators", navs)
        _positive_int(self.batch_size, "batch_size")
        if self.workers is not None:
            _positive_int(self.workers, "workers")
        if self.scheduler is not None and not SCHEDULER_RE.match(str(self.scheduler)):
            raise InputError(SOURCE, "scheduler", "a Dask scheduler address tcp://HOST:PORT", self.scheduler)
        if not (isinstance(self.scheduler_timeout_s, (int, float)) and self.scheduler_timeout_s > 0):
            raise InputError(SOURCE, "scheduler_timeout_s", "a positive number of seconds", self.scheduler_timeout_s)
        if self.out is not None:
            set_("out", Path(self.out))
        set_("mcap", enum_value(McapSelection, self.mcap, "mcap"))
        set_("steps", enum_value(StepsSelection, self.steps, "steps"))
        _positive_int(self.mcap_worst_n, "mcap_worst_n", allow_zero=True)
        set_("kinds", parse_kinds(self.kinds))
        if not isinstance(self.generation, GenerationConfig):
            raise InputError(SOURCE, "generation", "a GenerationConfig", type(self.generation).__name__)
        set_("not_applicable", tuple(enum_value(OracleName, o, "not_applicable") for o in self.not_applicable))
        if not isinstance(self.oracles, OracleConfig):
            raise InputError(SOURCE, "oracles", "an oracle profile (OracleConfig)", type(self.oracles).__name__)

    @property
    def n_encounters(self) -> int:
        return self.count if self.count is not None else PROFILE_COUNTS[self.profile]

    @property
    def name(self) -> str:
        base = f"{self.profile.value}-s{self.seed}-n{self.n_encounters}"
        variant = (self.kinds, dataclasses.asdict(self.generation), [o.value for o in self.not_applicable])
        default = (ALL_KINDS, dataclasses.asdict(GenerationConfig()), [o.value for o in DEFAULT_NOT_APPLICABLE])
        if self.oracles.hash != default_oracle_config().hash:
            variant += (self.oracles.hash,)     # (a default-profile name keeps the old names)
        if self.realism is not None and not self.realism.is_empty():
            variant += (self.realism.model_dump(mode="json"),)
        if variant == default:
            return base
        digest = hashlib.sha256(json.dumps(variant, sort_keys=True).encode()).hexdigest()[:8]
        return f"{base}-g{digest}"

    def encounters(self) -> list[Any]:
        """Every encounter of the campaign, in index order."""
        return generate_encounters(self.n_encounters, self.seed, types=self.kinds, config=self.generation)

    @property
    def n_workers(self) -> int:
        return self.workers if self.workers is not None else default_workers()

    def units(self, encounters: Sequence[Any] | None = None) -> list[WorkUnit]:
        """The work units: encounters ordered by their longest TCPA (hence run duration), cut
        into chunks of batch_size, the same chunks for every navigator.

        A batch is simulated to the end of its longest run and a run that has ended still costs
        its share of every step, so batches of similar durations are cheaper: measured 40% less
        CPU than contiguous index ranges for 2,000 encounters in batches of 500. `encounters`:
        the campaign's (`generate_encounters`), generated here when not given; results do not
        depend on the chunking.
        """
        n, size = self.n_encounters, self.batch_size
        if encounters is None:
            encounters = self.encounters()
        order = sorted(range(n), key=lambda k: (longest_tcpa_min(encounters[k]), k))
        chunks = [tuple(sorted(order[s:s + size])) for s in range(0, n, size)]
        return [WorkUnit(index=v * len(chunks) + c, navigator=nav, chunk=c, indices=chunk)
                for v, nav in enumerate(self.navigators) for c, chunk in enumerate(chunks)]


@dataclass(frozen=True)
class UnitResult:
    unit: int
    summaries: tuple[RunSummary, ...]
    runs_written: int = 0
    mcap_files: int = 0
    runs_skipped: int = 0           # already stored in `out` under the same run id: kept as stored
    error: str | None = None        # the unit failed (its navigator raised): nothing stored for it
    counterfactuals_shared: int = 0  # counterfactuals taken from another navigator's unit (`run_chunk`)


# --------------------------------------------------------------------------------- one unit


def mark_not_applicable(result: BatchResult | OracleVerdicts, names: Collection[OracleName],
                        note: str = NOT_APPLICABLE_NOTE) -> BatchResult | OracleVerdicts:
    """The batch (or its verdicts alone) with the named oracles' results marked not applicable
    (passed vacuously)."""
    if not names:
        return result

    def mark(r: OracleResult) -> OracleResult:
        if r.name not in names or not r.applicable:
            return r
        return dataclasses.replace(r, applicable=False, passed=True, actual=math.nan, margin=math.nan,
                                   t_min=None, note=note)

    return dataclasses.replace(result, oracle_results=[[mark(r) for r in rs] for rs in result.oracle_results])


def unit_scenarios(config: CampaignConfig, unit: WorkUnit, encounters: Sequence[Any] | Mapping[int, Any] | None = None
                   ) -> list[Scenario]:
    """The scenarios of a work unit: its encounters for its navigator, with the realism of the
    generation profile drawn per encounter (harness.campaign.generation_profile). `encounters`:
    the campaign's or its chunk's by index, when the caller has them (see `_unit_encounters`)."""
    encounters = _unit_encounters(config, unit, encounters)
    scenarios = generate_scenarios(encounters, unit.navigator)
    if config.realism is None or config.realism.is_empty():
        return scenarios
    from harness.campaign.generation_profile import realism_fields, with_realism

    return [with_realism(s, realism_fields(config.realism, config.seed, k, len(e.targets)))
            for s, e, k in zip(scenarios, encounters, unit.indices)]


def run_unit(config: CampaignConfig, unit: WorkUnit,
             ctx_factory: Callable[[], HarnessContext] = HarnessContext.default,
             encounters: Sequence[Any] | Mapping[int, Any] | None = None,
             counterfactuals: CounterfactualCache | None = None) -> UnitResult:
    """Generate, simulate, judge (and store) one work unit; return its compact summaries.

    The context is built here, per unit: it takes milliseconds against seconds of simulation,
    and keeps workers free of process-global state. `encounters`: the campaign's, when the
    caller has them (in-process, or those of its chunk sent to a worker: `_chunk_encounters`);
    without them, the unit's are generated here.
    `counterfactuals`: shared with the other navigators' units of its chunk (`run_chunk`).
    """
    ctx = dataclasses.replace(ctx_factory(), oracles=config.oracles)
    indices = unit.indices
    scenarios = unit_scenarios(config, unit, encounters)
    hits = counterfactuals.hits if counterfactuals is not None else 0
    result = mark_not_applicable(evaluate_batch(scenarios, ctx, counterfactuals), config.not_applicable)
    hits = counterfactuals.hits - hits if counterfactuals is not None else 0
    rows = result.run_rows()
    primary = primary_encounter(result.encounters)
    written = n_mcap = skipped = 0
    if config.out is not None:
        from harness.storage import RunDataset

        dataset = RunDataset(config.out / DATASET_DIR, run_columns=run_columns(rows))
        stored = store_batch(config.out, dataset, result, campaign=config.name, part_name=unit.part_name,
                             mcap=config.mcap, worst_n=config.mcap_worst_n, rows=rows, steps=config.steps,
                             defer_worst=True)
        written, n_mcap, skipped = stored.runs_written, len(stored.mcap_files), stored.runs_skipped
    summaries = tuple(
        summary_from_row(row, index=k, kind=matrix_kind(scenarios[i].id, primary[i]), encounter=primary[i],
                         navigator=unit.navigator_name, scenario_id=scenarios[i].id)
        for i, (k, row) in enumerate(zip(indices, rows)))
    return UnitResult(unit.index, summaries, written, n_mcap, skipped, counterfactuals_shared=hits)


def run_unit_guarded(config: CampaignConfig, unit: WorkUnit,
                     ctx_factory: Callable[[], HarnessContext] = HarnessContext.default,
                     encounters: Sequence[Any] | Mapping[int, Any] | None = None,
                     counterfactuals: CounterfactualCache | None = None) -> UnitResult:
    """`run_unit`, with a failure of the navigator under test (it raised inside step, or sent a
    malformed command) returned as the unit's error instead of raised, so the other units of
    the campaign still run and are stored; the campaign reports every failed unit at the end."""
    try:
        return run_unit(config, unit, ctx_factory, encounters, counterfactuals)
    except NavigatorStepError as exc:
        return UnitResult(unit.index, (), error=f"work unit {unit.part_name} ({len(unit.indices)} run(s)): {exc}")


def longest_tcpa_min(encounter) -> float:
    """The encounter's longest TCPA, which sets its run's duration (`CampaignConfig.units`)."""
    return max(t.params.tcpa_min for t in encounter.targets)


def longest_first(groups: Sequence[tuple[WorkUnit, ...]], encounters: Sequence[Any] | None) -> list[tuple[WorkUnit, ...]]:
    """The chunk groups in the order a pool should start them: the dearest first, so that the
    last to finish are cheap and no worker waits long for another at the end (the chunks
    ascend in duration, and in index order the dearest ran last, alone: 8 of the sbmpc 10,000
    campaign's 110 s at half the cores). A chunk's cost is its batch's duration (its longest
    TCPA: a batch runs to its longest run) times its ships; without the encounters, the chunk
    index (`CampaignConfig.units` orders chunks by duration)."""
    def cost(group: tuple[WorkUnit, ...]) -> float:
        indices = group[0].indices
        if encounters is None:
            return float(group[0].chunk)
        ships = sum(1 + len(encounters[k].targets) for k in indices)
        return max(longest_tcpa_min(encounters[k]) for k in indices) * ships

    return sorted(groups, key=lambda g: (-cost(g), g[0].chunk))


def chunk_groups(units: Sequence[WorkUnit]) -> list[tuple[WorkUnit, ...]]:
    """The units by chunk (the same encounters), each chunk's baseline-navigator unit first: its
    runs are the counterfactuals of the others'. Chunks in order of their first unit."""
    groups: dict[int, list[WorkUnit]] = {}
    for u in units:
        groups.setdefault(u.chunk, []).append(u)
    baseline = NavigatorKind.TRACK_KEEPING.value
    return [tuple(sorted(g, key=lambda u: (u.navigator != baseline, u.index))) for g in groups.values()]


def run_chunk(config: CampaignConfig, units: Sequence[WorkUnit],
              ctx_factory: Callable[[], HarnessContext] = HarnessContext.default,
              encounters: Sequence[Any] | Mapping[int, Any] | None = None) -> list[UnitResult]:
    """The units of one chunk (one per navigator, `chunk_groups`) in one worker, sharing one
    `CounterfactualCache`: each encounter's no-avoidance run is simulated once for all of the
    campaign's navigators (or taken from the baseline navigator's own runs) instead of once
    per navigator. Every unit's results are those of `run_unit_guarded` alone."""
    cache = CounterfactualCache()
    try:
        return [run_unit_guarded(config, u, ctx_factory, encounters, cache) for u in units]
    finally:
        cache.clear()


def _chunk_encounters(group: Sequence[WorkUnit], encounters: Sequence[Any] | None) -> dict[int, Any] | None:
    """The encounters of a chunk (its units share them) by index, sent with it to a worker:
    unpickling a unit's 500 takes about 7 ms, generating them again about 100 ms (py-spy: the
    workers' generation was 2 % of a 10,000-encounter campaign's samples). The same objects
    either way: encounter k depends on the seed and k alone."""
    if encounters is None:
        return None
    return {k: encounters[k] for k in group[0].indices}


def _unit_encounters(config: CampaignConfig, unit: WorkUnit, encounters: Sequence[Any] | Mapping[int, Any] | None
                     ) -> list[Any]:
    if encounters is not None:
        return [encounters[k] for k in unit.indices]
    return generate_encounters(config.n_encounters, config.seed, types=config.kinds,
                               config=config.generation, indices=unit.indices)


# --------------------------------------------------------------------------------- resume


def _stored_units(config: CampaignConfig, units: Sequence[WorkUnit],
                  ctx_factory: Callable[[], HarnessContext],
                  encounters: Sequence[Any] | None = None) -> dict[int, UnitResult]:
    """Units whose runs are all committed to this campaign, with summaries read back."""
    from harness.storage import RunDataset, query

    root = config.out / DATASET_DIR
    if not RunDataset(root).existing_run_ids(config.name):
        return {}
    stored = query(root, "SELECT run_id, encounter, collision, min_dist_nm, colregs_score, oracles_json "
                         f"FROM runs WHERE campaign = '{config.name}'")
    rows = {r["run_id"]: r for r in stored.to_dict("records")}
    sim, oracles_hash = ctx_factory().sim, config.oracles.hash
    done: dict[int, UnitResult] = {}
    for unit in units:
        scenarios = unit_scenarios(config, unit, encounters)
        ids = [run_id(s, sim.rule_base_of(s).key, oracles_hash) for s in scenarios]
        if all(i in rows for i in ids) and not missing_recordings(
                config.out, config.name, ids, [json.loads(rows[i]["oracles_json"]) for i in ids],
                config.mcap, config.mcap_worst_n, config.oracles.score.near_miss_dist_nm, defer_worst=True):
            done[unit.index] = UnitResult(unit.index, tuple(
                summary_from_row(rows[rid], index=k, kind=matrix_kind(s.id, rows[rid]["encounter"]),
                                 encounter=rows[rid]["encounter"], navigator=unit.navigator_name,
                                 scenario_id=s.id)
                for k, rid, s in zip(unit.indices, ids, scenarios)))
    return done


# --------------------------------------------------------------------------------- backends


def _connect(config: CampaignConfig):
    from distributed import Client

    try:
        return Client(config.scheduler, timeout=f"{config.scheduler_timeout_s}s", set_as_default=False)
    except (OSError, TimeoutError) as exc:
        raise InputError("--scheduler", "scheduler", "a reachable Dask scheduler (tcp://HOST:PORT)",
                         f"{config.scheduler} ({type(exc).__name__}: {exc})") from None


def _as_completed(executor, config: CampaignConfig, units: Sequence[WorkUnit],
                  ctx_factory: Callable[[], HarnessContext],
                  encounters: Sequence[Any] | None = None) -> Iterator[UnitResult]:
    from concurrent.futures.process import BrokenProcessPool

    chunk_of: dict[Future, tuple[WorkUnit, ...]] = {
        executor.submit(run_chunk, config, g, ctx_factory, _chunk_encounters(g, encounters)): g
        for g in longest_first(chunk_groups(units), encounters)}
    futures: set[Future] = set(chunk_of)
    try:
        while futures:
            finished, futures = wait(futures, return_when=FIRST_COMPLETED)
            for f in finished:
                try:
                    results = f.result()
                except BrokenProcessPool:
                    raise _worker_died(chunk_of[f], [u for g in futures for u in chunk_of[g]]) from None
                yield from results
    finally:
        for f in futures:  # on error or Ctrl-C: drop what has not started; committed parts stay
            f.cancel()


def _worker_died(chunk: Sequence[WorkUnit], pending: Sequence[WorkUnit]) -> InputError:
    """A campaign worker process ended abruptly (os._exit in a navigator, a crash in native
    code): the navigator under test is the usual cause, so this is bad input (exit 2) naming
    the chunk's units and their navigators (a worker runs every navigator's unit of one chunk,
    `run_chunk`); the pool cannot tell which of its running units killed it."""
    also = f"; {len(pending)} other unit(s) were not finished" if pending else ""
    where = "; ".join(f"work unit {u.part_name} ({len(u.indices)} run(s), navigator {u.navigator})" for u in chunk)
    return InputError(where,
                      "worker", "a campaign worker that returns its unit's results (the navigator must not end "
                      "the process: os._exit, a crash in native code)",
                      Verbatim(f"the worker process died abruptly{also}; committed units are kept and a rerun "
                               "resumes"))


def _execute(config: CampaignConfig, units: Sequence[WorkUnit],
             ctx_factory: Callable[[], HarnessContext],
             encounters: Sequence[Any] | None = None, pool: WorkerPool | None = None) -> Iterator[UnitResult]:
    if config.scheduler is not None:
        client = _connect(config)
        try:
            yield from _as_completed(client.get_executor(pure=False), config, units, ctx_factory, encounters)
        finally:
            client.close()
        return
    groups = chunk_groups(units)
    if pool is not None and groups:
        # The caller's processes, warm already (harness.campaign.pool); they outlive the units.
        yield from _as_completed(pool.executor, config, units, ctx_factory, encounters)
        return
    workers = min(config.n_workers, len(groups))
    if workers <= 1:
        for group in groups:
            yield from run_chunk(config, group, ctx_factory, encounters)
        return
    executor = spawn_executor(workers)
    try:
        yield from _as_completed(executor, config, units, ctx_factory, encounters)
    finally:
        executor.shutdown(wait=True, cancel_futures=True)


# --------------------------------------------------------------------------------- campaign


@dataclass(frozen=True)
class CampaignResult:
    """Summaries of every run of the selected units, by navigator (config order), then encounter."""

    name: str
    config: CampaignConfig
    summaries: tuple[RunSummary, ...]
    units_total: int
    units_run: int
    units_from_store: int
    runs_written: int
    mcap_files: int
    runs_skipped: int = 0    # already in `out` under the same run id (units read back included)

    @property
    def complete(self) -> bool:
        return self.units_run + self.units_from_store == self.units_total

    @property
    def passed(self) -> bool:
        return all(s.passed for s in self.summaries)

    def matrix(self):
        from harness.campaign.matrix import compliance_matrix

        return compliance_matrix(self.summaries)


def run_campaign(config: CampaignConfig, ctx_factory: Callable[[], HarnessContext] = HarnessContext.default,
                 *, progress: bool = False, only_units: Collection[int] | None = None,
                 pool: WorkerPool | None = None) -> CampaignResult:
    """Run a campaign (resuming from `config.out` when it holds some of its runs).

    ctx_factory: builds the HarnessContext in each unit (must be picklable for the process and
    Dask backends: a module-level function or HarnessContext.default).
    progress: a tqdm bar over units, with ETA, on stderr.
    only_units: run only these unit indices (the others are left for a later run, which then
        resumes); None = all.
    pool: worker processes started by the caller (`harness.campaign.pool.WorkerPool`, started
        before this generates the encounters, and kept for the witness search after it) in
        place of the campaign's own; not with a scheduler. The results are the same.
    """
    from tqdm import tqdm

    if config.out is not None:
        from harness.atomic_files import remove_stale_temporaries

        remove_stale_temporaries(config.out)  # left by a killed run; never a live writer's
    encounters = config.encounters()    # once: planning, resume and in-process units share them
    all_units = config.units(encounters)
    units = all_units
    if only_units is not None:
        wanted = set(only_units)
        units = [u for u in units if u.index in wanted]
    done = _stored_units(config, units, ctx_factory, encounters) if config.out is not None else {}
    pending = [u for u in units if u.index not in done]
    results = dict(done)
    with tqdm(total=len(pending), desc=config.name, unit="unit", file=sys.stderr, disable=not progress,
              dynamic_ncols=True) as bar:
        for res in _execute(config, pending, ctx_factory, encounters, pool):
            results[res.unit] = res
            bar.update(1)
    ordered = [results[u.index] for u in units]
    failures = [r.error for r in ordered if r.error is not None]
    if failures:
        raise UnitsFailed(failures, len(ordered))
    nav_rank = {resolve_navigator(nav).name: i for i, nav in enumerate(config.navigators)}
    summaries = sorted((s for r in ordered for s in r.summaries), key=lambda s: (nav_rank[s.navigator], s.index))
    campaign_recordings = 0
    if (config.out is not None and only_units is None and config.mcap_worst_n > 0
            and config.mcap in (McapSelection.COLLISIONS_AND_WORST, McapSelection.MOST_SEVERE)):
        campaign_recordings = record_most_severe(config, summaries)
    return CampaignResult(
        name=config.name, config=config, summaries=tuple(summaries),
        units_total=len(all_units), units_run=len(pending), units_from_store=len(done),
        runs_written=sum(r.runs_written for r in ordered),
        mcap_files=sum(r.mcap_files for r in ordered) + campaign_recordings,
        runs_skipped=sum(r.runs_skipped for r in ordered) + sum(len(r.summaries) for r in done.values()))


def record_most_severe(config: CampaignConfig, summaries: Sequence[RunSummary]) -> int:
    """The campaign's `mcap_worst_n` most severe runs per navigator, recorded from the stored
    runs once every unit is stored (`harness.storage.record`: re-simulated, digest-checked;
    recordings on disk are kept). Returns how many were written."""
    from harness.storage.record import most_severe, record_stored, stored_runs
    from harness.storage.runs import mcap_file

    # A run recorded already is kept as it is (record_stored), so only the others are read
    # from the store: the query opens the whole dataset (about 0.5 s of the command's serial
    # tail), and an mvff campaign's most severe runs are collisions its units recorded.
    ids = [i for i in most_severe(summaries, config.mcap_worst_n)
           if not mcap_file(config.out, config.name, i).is_file()]
    if not ids:
        return 0
    rows = stored_runs(config.out, run_ids=ids, campaign=config.name)
    return sum(r.written for r in record_stored(config.out, rows))


class UnitsFailed(InputError):
    """Work units whose navigator failed (exit 2). Raised after every other unit has run and
    been stored, so a rerun resumes with just the failed ones."""

    def __init__(self, failures: Sequence[str], n_units: int):
        from mvff.errors import RULE_BROKEN

        self.failures = tuple(failures)
        listing = "\n  ".join(failures[:10]) + (f"\n  ... and {len(failures) - 10} more" if len(failures) > 10 else "")
        super().__init__(SOURCE, "navigator",
                         f"{len(failures)} of {n_units} work unit(s) failed; the others are complete (and stored "
                         f"with --out):\n  {listing}", RULE_BROKEN)
