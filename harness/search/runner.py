"""`mvff search`: an adaptive search for failures over the generator's encounter parameters.

Optimiser: optuna's TPE sampler (Tree-structured Parzen Estimator), multivariate and grouped.
Why TPE and not CMA-ES: the space is conditional and mixed (the kind is categorical, a multi
encounter has 2-3 targets each with its own type, a static target has no course or speed), and
TPE models such a space directly (`group=True` fits one model per set of co-occurring
parameters), while CMA-ES needs one fixed-length continuous vector and optuna falls back to
independent random sampling for the rest. TPE also wants no gradient, copes with a noisy,
plateau-ridden objective (most runs pass: the objective is flat there) and needs no more than
a few hundred trials to start helping. `constant_liar` makes the candidates of one generation
spread out instead of all being drawn at the same maximum of the model. `--sampler random` is
optuna's random sampler over the same space (a control).

Generations: each navigator has its own study. A generation asks `population` trials of every
study (in the calling process, in a fixed order), runs each navigator's candidates as one
simulator batch (`harness.pipeline.evaluate_batch`, the campaign's path: counterfactual,
oracles, storage), and tells the study every trial's objective before the next generation is
asked. The batches of a generation run on local worker processes (spawn) or a Dask scheduler;
what a batch holds depends on the seed and the earlier generations only, never on which worker
runs it, and results are merged in batch order, so the trials, the runs and the stored rows
are identical for every worker count and backend.

Seeding: navigator N's sampler is seeded with SeedSequence([seed, crc32(N)]); realism factors
that are not searched are drawn from (seed, trial number) like a campaign's per encounter.

Storage (`--out DIR`): the runs go to DIR/dataset like a campaign's (campaign
`search-<objective>-s<seed>-n<budget>-p<population>[-g<8 hex>]`, part
`<navigator>-g<generation>`), collisions get MCAP recordings, failures their steps; DIR/search.json
holds the configuration and DIR/trials.parquet every trial (parameters, derived geometry,
objective, severity, failed oracles), written atomically when the search ends. A rerun
re-simulates (the sampler must see every result) and stores no run twice (it says how many it
skipped).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import time
import warnings
import zlib
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from harness.campaign.generate import ALL_KINDS, parse_kinds
from harness.campaign.pool import spawn_executor
from harness.campaign.runner import DATASET_DIR, SCHEDULER_RE, _connect, mark_not_applicable, navigator_token
from harness.campaign.summary import RunSummary, summary_from_row
from harness.encounters import Encounter, GenerationConfig, encounter_to_scenario
from harness.oracles import OracleConfig, default_oracle_config
from harness.pipeline import HarnessContext, evaluate_batch, primary_encounter
from harness.search.objective import SEVERITY_OBJECTIVE, objective_value, parse_objective
from harness.search.space import ParameterSpace, encounter_of, flows_of
from mvff.errors import InputError
from mvff.navigators.registry import resolve_navigator
from mvff.scenario import Scenario

__all__ = ["SAMPLERS", "SearchConfig", "SearchResult", "Trial", "run_search"]

SOURCE = "mvff search"
SAMPLERS = ("tpe", "random")
# 20 generations for the 2,000-run budget: each generation is one batch (the simulator's cost
# per run falls with batch size, campaign runner), and TPE has 19 rounds to learn from.
DEFAULT_POPULATION = 100
SEARCH_JSON = "search.json"
TRIALS_PARQUET = "trials.parquet"


@dataclass(frozen=True)
class SearchConfig:
    """A search. navigators: specs (one study each); budget: runs per navigator; population:
    candidates per generation (the last generation may be smaller); workers: local processes
    (1 = in-process); scheduler: a Dask scheduler address instead."""

    navigators: tuple[str, ...]
    budget: int
    objective: str = SEVERITY_OBJECTIVE
    kinds: tuple[str, ...] = ALL_KINDS
    seed: int = 0
    population: int = DEFAULT_POPULATION
    sampler: str = "tpe"
    generation: GenerationConfig = field(default_factory=GenerationConfig)
    realism: Any = None
    oracles: OracleConfig = field(default_factory=default_oracle_config)
    workers: int = 1
    scheduler: str | None = None
    scheduler_timeout_s: float = 10.0
    out: Path | None = None

    def __post_init__(self) -> None:
        set_ = lambda name, value: object.__setattr__(self, name, value)  # noqa: E731  (frozen)
        for name in ("budget", "population", "workers"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise InputError(SOURCE, f"--{name}", "an integer >= 1", v)
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise InputError(SOURCE, "--seed", "an integer >= 0", self.seed)
        navs = tuple(self.navigators)
        names = [resolve_navigator(n).name for n in navs]
        if not navs or len(set(names)) != len(names):
            raise InputError(SOURCE, "--navigator", "one or more navigators with distinct names", list(navs))
        set_("navigators", navs)
        set_("objective", parse_objective(self.objective))
        set_("kinds", parse_kinds(self.kinds))
        if self.sampler not in SAMPLERS:
            raise InputError(SOURCE, "--sampler", f"one of {', '.join(SAMPLERS)}", self.sampler)
        if self.scheduler is not None and not SCHEDULER_RE.match(str(self.scheduler)):
            raise InputError(SOURCE, "--scheduler", "a Dask scheduler address tcp://HOST:PORT", self.scheduler)
        if self.out is not None:
            set_("out", Path(self.out))

    @property
    def n_generations(self) -> int:
        return -(-self.budget // self.population)

    @property
    def name(self) -> str:
        base = f"search-{self.objective}-s{self.seed}-n{self.budget}-p{self.population}"
        variant = [list(self.kinds), dataclasses.asdict(self.generation), self.oracles.hash, self.sampler,
                   None if self.realism is None else self.realism.model_dump(mode="json")]
        default = [list(ALL_KINDS), dataclasses.asdict(GenerationConfig()), default_oracle_config().hash, "tpe", None]
        if variant == default:
            return base
        return f"{base}-g{hashlib.sha256(json.dumps(variant, sort_keys=True).encode()).hexdigest()[:8]}"

    def space(self) -> ParameterSpace:
        return ParameterSpace(self.kinds, self.generation, flows_of(self.realism))

    def sampler_seed(self, navigator: str) -> int:
        name = resolve_navigator(navigator).name
        return int(np.random.SeedSequence([self.seed, zlib.crc32(name.encode())]).generate_state(1)[0])

    def describe(self) -> dict[str, Any]:
        return {"name": self.name, "navigators": list(self.navigators), "budget": self.budget,
                "objective": self.objective, "kinds": list(self.kinds), "seed": self.seed,
                "population": self.population, "sampler": self.sampler,
                "generation": dataclasses.asdict(self.generation),
                "realism": None if self.realism is None else self.realism.model_dump(mode="json"),
                "oracles_hash": self.oracles.hash}


@dataclass(frozen=True)
class Trial:
    """One searched run: the trial's parameters, its encounter and the run's summary."""

    navigator: str
    number: int
    generation: int
    kind: str
    params: dict[str, Any]
    encounter: Encounter
    objective: float
    summary: RunSummary

    @property
    def failed_oracles(self) -> tuple[str, ...]:
        return tuple(sorted({v.name for v in self.summary.oracles if not v.passed}))


@dataclass(frozen=True)
class SearchResult:
    config: SearchConfig
    trials: tuple[Trial, ...]
    runs_written: int
    runs_skipped: int
    sampler_cpu_s: float = 0.0      # not part of the fingerprint: a measurement

    def of(self, navigator: str) -> list[Trial]:
        name = resolve_navigator(navigator).name
        return [t for t in self.trials if t.navigator == name]

    def fingerprint(self) -> str:
        """A digest of every trial's parameters, run id and objective (determinism checks)."""
        rows = [(t.navigator, t.number, json.dumps(t.params, sort_keys=True), t.summary.run_id, repr(t.objective))
                for t in self.trials]
        return hashlib.sha256(json.dumps(rows).encode()).hexdigest()


# --------------------------------------------------------------------------------- one batch


@dataclass(frozen=True)
class SearchBatch:
    """One navigator's candidates of one generation: scenarios in trial order."""

    index: int
    navigator: str
    generation: int
    numbers: tuple[int, ...]
    kinds: tuple[str, ...]
    scenarios: tuple[Scenario, ...]

    @property
    def part_name(self) -> str:
        return f"{navigator_token(self.navigator)}-g{self.generation:04d}"


@dataclass(frozen=True)
class BatchOutcome:
    index: int
    summaries: tuple[RunSummary, ...]
    oracle_dicts: tuple[tuple[dict, ...], ...]
    written: int
    skipped: int


def evaluate_search_batch(batch: SearchBatch, config: SearchConfig,
                          ctx_factory: Callable[[], HarnessContext] = HarnessContext.default) -> BatchOutcome:
    """Simulate, judge (and store) one batch; runs in a worker. Module-level: picklable."""
    ctx = dataclasses.replace(ctx_factory(), oracles=config.oracles)
    result = mark_not_applicable(evaluate_batch(list(batch.scenarios), ctx), ())
    rows = result.run_rows()
    primary = primary_encounter(result.encounters)
    written = skipped = 0
    if config.out is not None:
        from harness.storage import RunDataset
        from harness.storage.store import McapSelection, StepsSelection, run_columns, store_batch

        dataset = RunDataset(config.out / DATASET_DIR, run_columns=run_columns(rows))
        stored = store_batch(config.out, dataset, result, campaign=config.name, part_name=batch.part_name,
                             mcap=McapSelection.COLLISIONS_AND_WORST, worst_n=10, rows=rows,
                             steps=StepsSelection.FAILURES, defer_worst=True)
        written, skipped = stored.runs_written, stored.runs_skipped
    name = resolve_navigator(batch.navigator).name
    # The first len(scenarios) rows are own ship's runs; navigating targets' runs follow.
    summaries = tuple(
        summary_from_row(rows[i], index=number, kind=kind, encounter=primary[i], navigator=name,
                         scenario_id=batch.scenarios[i].id)
        for i, (number, kind) in enumerate(zip(batch.numbers, batch.kinds)))
    oracle_dicts = tuple(tuple(rows[i]["oracles"]) for i in range(len(batch.scenarios)))
    return BatchOutcome(batch.index, summaries, oracle_dicts, written, skipped)


def _execute(config: SearchConfig, batches: Sequence[SearchBatch],
             ctx_factory: Callable[[], HarnessContext], pool) -> list[BatchOutcome]:
    """The outcomes in batch order, whoever ran them."""
    if pool is None:
        return [evaluate_search_batch(b, config, ctx_factory) for b in batches]
    futures = [pool.submit(evaluate_search_batch, b, config, ctx_factory) for b in batches]
    return sorted((f.result() for f in futures), key=lambda o: o.index)


def _make_pool(config: SearchConfig):
    if config.scheduler is not None:
        client = _connect(config)
        return client, client.get_executor(pure=False)
    if config.workers <= 1:
        return None, None
    pool = spawn_executor(config.workers)
    return pool, pool


# --------------------------------------------------------------------------------- the search


def _sampler(config: SearchConfig, navigator: str):
    import optuna

    seed = config.sampler_seed(navigator)
    if config.sampler == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    with warnings.catch_warnings():
        # multivariate, group and constant_liar are marked experimental by optuna.
        warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
        return optuna.samplers.TPESampler(
            seed=seed, multivariate=True, group=True, constant_liar=True,
            # the first generation is a uniform random draw: the model starts from it
            n_startup_trials=min(config.population, config.budget))


def _scenario(encounter: Encounter, navigator: str, config: SearchConfig, number: int) -> Scenario:
    scenario = encounter_to_scenario(encounter, navigator=navigator)
    if config.realism is None or config.realism.is_empty():
        return scenario
    from harness.campaign.generation_profile import realism_fields, with_realism

    fields = realism_fields(config.realism, config.seed, number, len(encounter.targets))
    return with_realism(scenario, fields)


def _with_flows(fields: dict[str, Any], values: dict[str, Any], flows) -> dict[str, Any]:
    if not flows:
        return fields
    env = dict(fields.get("environment", {}))
    for name in flows:
        env[name] = {"set_deg": round(values[f"{name}.set_deg"], 1) % 360.0,
                     "drift_kn": round(values[f"{name}.drift_kn"], 2)}
    return {**fields, "environment": env}


def _scenario_with_search_flows(encounter: Encounter, navigator: str, config: SearchConfig, number: int,
                                values: dict[str, Any]) -> Scenario:
    space_flows = flows_of(config.realism)
    if not space_flows:
        return _scenario(encounter, navigator, config, number)
    from harness.campaign.generation_profile import realism_fields, with_realism

    fields = realism_fields(config.realism, config.seed, number, len(encounter.targets))
    return with_realism(encounter_to_scenario(encounter, navigator=navigator),
                        _with_flows(fields, values, space_flows))


def run_search(config: SearchConfig, ctx_factory: Callable[[], HarnessContext] = HarnessContext.default,
               *, progress: Callable[[str], None] | None = None) -> SearchResult:
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    if config.out is not None:
        from harness.atomic_files import remove_stale_temporaries

        remove_stale_temporaries(config.out)
    space = config.space()
    studies = {nav: optuna.create_study(direction="minimize", sampler=_sampler(config, nav))
               for nav in config.navigators}
    near_miss = config.oracles.score.near_miss_dist_nm
    trials: list[Trial] = []
    written = skipped = 0
    # CPU seconds of this process spent asking and telling the sampler and building the scenarios
    # of each generation (the rest is simulation and judging, in this process or the workers):
    # reported in search.json, never asserted.
    sampler_cpu_s = 0.0
    owner, pool = _make_pool(config)
    try:
        for g in range(config.n_generations):
            size = min(config.population, config.budget - g * config.population)
            batches, asked = [], []
            t0 = time.process_time()
            for v, nav in enumerate(config.navigators):
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
                    ots = [studies[nav].ask() for _ in range(size)]
                    values = [space.suggest(t) for t in ots]
                encounters = [encounter_of(val, config.generation) for val in values]
                numbers = tuple(t.number for t in ots)
                scenarios = tuple(_scenario_with_search_flows(e, nav, config, n, val)
                                  for e, n, val in zip(encounters, numbers, values))
                batches.append(SearchBatch(v, nav, g, numbers, tuple(val["kind"] for val in values), scenarios))
                asked.append((nav, ots, values, encounters))
            sampler_cpu_s += time.process_time() - t0
            outcomes = _execute(config, batches, ctx_factory, pool)
            t0 = time.process_time()
            for (nav, ots, values, encounters), outcome in zip(asked, outcomes):
                written += outcome.written
                skipped += outcome.skipped
                for ot, val, enc, summ, odicts in zip(ots, values, encounters, outcome.summaries,
                                                      outcome.oracle_dicts):
                    value = objective_value(config.objective, odicts, near_miss)
                    studies[nav].tell(ot, value)
                    trials.append(Trial(summ.navigator, ot.number, g, val["kind"], val, enc, value, summ))
            sampler_cpu_s += time.process_time() - t0
            if progress is not None:
                done = (g + 1) * config.population if g + 1 < config.n_generations else config.budget
                progress(f"generation {g + 1}/{config.n_generations}: {done} run(s) per navigator")
    finally:
        if owner is not None:
            if config.scheduler is not None:
                owner.close()
            else:
                owner.shutdown(wait=True, cancel_futures=True)
    result = SearchResult(config, tuple(trials), written, skipped, sampler_cpu_s)
    if config.out is not None:
        write_search_output(result)
    return result


# --------------------------------------------------------------------------------- stored output


def trial_rows(trials: Sequence[Trial]) -> list[dict[str, Any]]:
    """One row per trial (trials.parquet): identity, parameters, geometry, outcome."""
    rows = []
    for t in trials:
        s = t.summary
        sev = s.severity
        targets = [{"id": x.id, "type": x.intended_type.value, "rel_bearing_deg": x.params.rel_bearing_deg,
                    "rel_course_deg": x.params.rel_course_deg, "speed_ratio": x.params.speed_ratio,
                    "tcpa_min": x.params.tcpa_min, "dcpa_nm": x.params.dcpa_nm, "range_nm": x.params.range_nm}
                   for x in t.encounter.targets]
        rows.append({
            "navigator": t.navigator, "trial": t.number, "generation": t.generation, "kind": t.kind,
            "run_id": s.run_id, "scenario_id": s.scenario_id, "objective": t.objective,
            "passed": s.passed, "collision": s.collision, "min_dist_nm": s.min_dist_nm,
            "severity_label": None if sev is None else sev.label,
            "severity_rank": None if sev is None else sev.rank,
            "severity_ratio": None if sev is None else sev.ratio,
            "failed_oracles": json.dumps(list(t.failed_oracles)),
            "params_json": json.dumps(t.params, sort_keys=True),
            "targets_json": json.dumps(targets),
            "own_heading_deg": t.encounter.own_heading_deg, "own_speed_kn": t.encounter.own_speed_kn,
        })
    return rows


def write_search_output(result: SearchResult) -> None:
    import pandas as pd

    from harness.atomic_files import atomic_write_via_path, write_json_atomic

    out = result.config.out
    frame = pd.DataFrame(trial_rows(result.trials))
    atomic_write_via_path(out / TRIALS_PARQUET, lambda p: frame.to_parquet(p, index=False))
    write_json_atomic(out / SEARCH_JSON, {**result.config.describe(), "fingerprint": result.fingerprint(),
                                          "trials": len(result.trials),
                                          "sampler_cpu_s": round(result.sampler_cpu_s, 2)})
