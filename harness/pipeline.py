"""One pass of the harness over a batch: simulate, classify, judge, measure.

Everything downstream (the `run` JSON lines, stored runs, campaigns, nightlies) is built from a
`BatchResult`, so the same scenario gives the same verdicts whichever command ran it.

Run identity: a run is (scenario content including its navigator spec and seed, the navigator's
name, version and params hash, rule base name and content hash, oracle profile thresholds). Its
id is `<scenario id>~<12 hex of the SHA-256 of them>`: stable across machines and processes,
readable, and different whenever anything that could change the result changes; two
navigators, or two versions or parameter sets of one, never share a run id.

Counterfactual: every batch also simulates each scenario with the no-avoidance baseline
(`BASELINE_NAVIGATOR`, track keeping alone), in the same `simulate()` call, so the oracles
measure a course alteration as the difference from what own ship would have steered anyway
(harness.oracles.analysis). A scenario already steered by the baseline is its own
counterfactual and is simulated once. The simulator's runs are independent (a batch of N equals
N batches of one), so the extra runs do not change the runs under test.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from harness.degenerate import DegenerateTarget, degenerate_targets
from harness.degenerate import label as degenerate_label
from harness.encounters import ClassificationConfig, classify, decode_codes
from harness.metrics import STORED_TARGET_METRICS, Metrics, concat_metrics, measure
from harness.oracles import (
    OracleConfig, OracleResult, default_oracle_config, evaluation_blocks, judge_evaluation, renumber, run_passed,
)
from harness.trajectory_geometry import own_start_course_speed
from harness.oracles.evaluation import TargetCpa
from mvff import __version__
from mvff.fuzzy.rulebase import load_rule_base
from mvff.navigators.registry import navigator_identity
from mvff.scenario import NavigatorKind, Scenario
from mvff.sim import SimContext, Trajectory, group_for_batching, simulate
from mvff.sim.simulator import build_batch
from mvff.sim.traffic import navigating_slots, with_ship_navigator

NO_TARGETS = "none"
SEVERAL_TYPES = "multi"
# The no-avoidance baseline whose run is the counterfactual of every run.
BASELINE_NAVIGATOR = NavigatorKind.TRACK_KEEPING


@dataclass(frozen=True)
class HarnessContext:
    """Everything a harness run needs besides its scenarios; passed explicitly, never global."""

    sim: SimContext
    oracles: OracleConfig = field(default_factory=default_oracle_config)
    classification: ClassificationConfig = field(default_factory=ClassificationConfig)
    code_version: str = __version__

    @staticmethod
    def default(oracles: OracleConfig | None = None) -> "HarnessContext":
        return HarnessContext(sim=SimContext.default(), oracles=oracles or default_oracle_config())

    @staticmethod
    def for_rule_base(name: str | None) -> "HarnessContext":
        """The default context with `name` as the rule base of every scenario that names none."""
        return HarnessContext(sim=SimContext(rules=load_rule_base(name)))


def navigator_config_hash(scenario: Scenario) -> str:
    own = scenario.own_ship
    navigator = own.navigator.model_dump(mode="json")
    if not navigator["params"]:
        del navigator["params"]     # (an empty table hashes as before the field existed)
    data = {"navigator": navigator, "controller": own.controller.model_dump(mode="json")}
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()[:12]


def run_id(scenario: Scenario, rule_base_key: str, oracle_profile_hash: str) -> str:
    """rule_base_key: `RuleBase.key` (name@hash) of the rule base the scenario runs on;
    oracle_profile_hash: `OracleConfig.hash` of the profile that judges it."""
    navigator = scenario.own_ship.navigator
    text = (scenario.canonical_json() + rule_base_key + oracle_profile_hash
            + navigator_identity(navigator.kind, navigator.params).key)
    digest = hashlib.sha256(text.encode()).hexdigest()[:12]
    return f"{scenario.id}~{digest}"


class CounterfactualCache:
    """No-avoidance runs kept for reuse by the batches of one campaign (or night): the
    counterfactual of an encounter is the same run whichever navigator is under test, so it is
    simulated once and shared (`simulate_runs`).

    Keyed by the baseline-steered scenario's canonical content and its rule base: a cached run
    is the run that scenario would give in any batch (the simulator's runs are independent).
    Only own-ship runs are kept: the counterfactual of a navigating target's view is steered in
    traffic that holds the own ship under test. A batch's baseline rows are kept as one
    trajectory of those rows alone (not the batch with its runs under test); `clear` drops
    them (the campaign clears it after each chunk of encounters, so it holds one chunk's)."""

    def __init__(self) -> None:
        self._runs: dict[str, tuple[Trajectory, int]] = {}
        self.hits = 0           # counterfactuals taken from the cache instead of simulated

    @staticmethod
    def key(baseline_scenario: Scenario, sim: SimContext) -> str:
        return baseline_scenario.canonical_json() + "|" + sim.rule_base_of(baseline_scenario).key

    def get(self, key: str) -> tuple[Trajectory, int] | None:
        return self._runs.get(key)

    def put(self, key: str, traj: Trajectory, row: int) -> None:
        self._runs.setdefault(key, (traj, row))

    def clear(self) -> None:
        self._runs.clear()

    def __len__(self) -> int:
        return len(self._runs)


def _gather_rows(parts: Sequence[tuple[Trajectory, int]]) -> Trajectory | None:
    """One trajectory of the given (trajectory, row) rows in order; None when their time axes
    or target slots differ (the caller then simulates instead). A diagnostic or speed command
    one source lacks is NaN there, as in a batch whose navigators do not all report it."""
    first = parts[0][0]
    if any(t.n_steps != first.n_steps or t.max_targets != first.max_targets
           or not np.array_equal(t.t_min, first.t_min) for t, _ in parts):
        return None
    sources = list(dict.fromkeys(id(t) for t, _ in parts))
    by_id = {id(t): t for t, _ in parts}
    selected = {}
    for key in sources:
        rows = [i for i, (t, _) in enumerate(parts) if id(t) == key]
        selected[key] = (rows, by_id[key].select(np.array([parts[i][1] for i in rows], dtype=np.intp)))
    order = np.argsort(np.concatenate([np.array(rows) for rows, _ in selected.values()]), kind="stable")
    pieces = [sub for _, sub in selected.values()]
    if len(pieces) == 1:
        return pieces[0]
    fields = {}
    for name in first.__dict__:
        if name == "scenarios":
            flat = [s for sub in pieces for s in sub.scenarios]
            fields[name] = tuple(flat[i] for i in order)
        elif name == "t_min":
            fields[name] = first.t_min
        elif name == "diagnostics":
            names = list(dict.fromkeys(k for sub in pieces for k in sub.diagnostics))
            fields[name] = {k: np.concatenate([sub.diagnostics.get(k, np.full(sub.own_north_nm.shape, np.nan))
                                               for sub in pieces])[order] for k in names}
        elif name == "speed_cmd_kn":
            if all(sub.speed_cmd_kn is None for sub in pieces):
                fields[name] = None
            else:
                fields[name] = np.concatenate([sub.speed_cmd_kn if sub.speed_cmd_kn is not None
                                               else np.full(sub.own_north_nm.shape, np.nan) for sub in pieces])[order]
        else:
            fields[name] = np.concatenate([getattr(sub, name) for sub in pieces])[order]
    return Trajectory(**fields)


def simulate_with_counterfactual(scenarios: Sequence[Scenario], sim: SimContext
                                 ) -> tuple[Trajectory, Trajectory]:
    """(the runs, their counterfactuals): one `simulate()` batch holding the scenarios and a
    baseline-navigator copy of each one that is not already steered by the baseline.

    The runs are the scenarios, then the navigating targets' views (mvff.sim.traffic.expand).
    The counterfactual of a view is its ship steered by the baseline in the same traffic: a copy
    of the scenario with that ship's navigator swapped, seen from that ship."""
    traj, counterfactual, _ = simulate_runs(scenarios, sim)
    return traj, counterfactual


def simulate_runs(scenarios: Sequence[Scenario], sim: SimContext,
                  counterfactuals: CounterfactualCache | None = None
                  ) -> tuple[Trajectory, Trajectory, np.ndarray]:
    """`simulate_with_counterfactual`, and the given row each run row belongs to (-1: itself).

    counterfactuals: own-ship counterfactuals found there are taken from it instead of being
    simulated, and this batch's own-ship baseline runs (runs of the baseline navigator and
    counterfactual copies) are added to it. The results are the same with or without it."""
    given = list(scenarios)
    n = len(given)
    # The runs, in the order of mvff.sim.traffic.expand: each scenario's own ship (ship None),
    # then its navigating targets; each with the navigator that steers it.
    ships = [(i, None, s.own_ship.navigator.kind) for i, s in enumerate(given)]
    ships += [(i, s.obstacles[j].id, s.obstacles[j].navigator.kind)
              for i, s in enumerate(given) for j in navigating_slots(s)]
    extra: list[Scenario] = []
    cf_of: list[tuple[int, str | None]] = []     # per run: (batch scenario, ship) of its counterfactual
    cached: dict[int, tuple[Trajectory, int]] = {}   # per run (index into ships): its cached counterfactual
    keys: dict[int, str] = {}                        # batch scenario -> cache key, for own-ship baseline runs
    for r, (home, ship, kind) in enumerate(ships):
        if kind == BASELINE_NAVIGATOR.value:
            cf_of.append((home, ship))
            if counterfactuals is not None and ship is None:
                keys[home] = CounterfactualCache.key(given[home], sim)
            continue
        base = given[home]
        copy = base.with_navigator(BASELINE_NAVIGATOR) if ship is None else with_ship_navigator(base, ship, BASELINE_NAVIGATOR)
        if counterfactuals is not None and ship is None:
            key = CounterfactualCache.key(copy, sim)
            hit = counterfactuals.get(key)
            if hit is not None:
                cached[r] = hit
                cf_of.append((-1, None))
                continue
            keys[n + len(extra)] = key
        extra.append(copy)
        cf_of.append((n + len(extra) - 1, ship))
    batch = build_batch(given + extra)
    traj = simulate(batch, sim)
    parent = np.array([-1 if ship is None else home for home, ship, _ in ships], dtype=np.intp)
    if keys:
        # Only these rows are kept (a copy): not the whole batch, with the runs under test.
        kept = traj.select(np.fromiter(keys, dtype=np.intp, count=len(keys)))
        for i, key in enumerate(keys.values()):
            counterfactuals.put(key, kept, i)
    if not extra and not cached and len(ships) == n:
        return traj, traj, parent
    rows = [batch.traffic.row_of(home, ship) for home, ship, _ in ships]
    runs = traj.select(np.asarray(rows))
    if cached:
        sources = [cached[r] if r in cached else (traj, batch.traffic.row_of(*cf_of[r])) for r in range(len(ships))]
        counterfactual = _gather_rows(sources)
        if counterfactual is not None:
            counterfactuals.hits += len(cached)
            return runs, counterfactual, parent
        # Another time axis or target padding than the cached runs': simulate them here after all.
        return simulate_runs(scenarios, sim, None)
    cf_rows = [batch.traffic.row_of(home, ship) for home, ship in cf_of]
    return runs, traj.select(np.asarray(cf_rows)), parent


def classify_targets(traj: Trajectory, config: ClassificationConfig) -> np.ndarray:
    """(N, M) encounter type strings per target, from the initial situation (t = 0).

    The initial situation is what a generator constructs and what trafficgen labels; the
    classification is the encounter the scenario poses, before anyone manoeuvres. It uses own
    ship's course and speed over ground (harness.oracles.analysis.own_start_course_speed), as
    the targets' courses and speeds are over ground.
    """
    course, speed = own_start_course_speed(traj)   # over ground: with current, not the heading
    codes = classify(
        traj.own_north_nm[:, None, 0], traj.own_east_nm[:, None, 0], course[:, None], speed[:, None],
        traj.target_north_nm[..., 0], traj.target_east_nm[..., 0], traj.target_course_deg[..., 0],
        traj.target_speed_kn[..., 0], traj.target_static(), config)
    types = np.asarray(decode_codes(codes), dtype=object)
    return np.where(traj.target_present, types, None)


def primary_encounter(types: np.ndarray) -> list[str]:
    """One label per run for partitioning: its targets' type, `multi` if they differ."""
    out = []
    for row in types:
        present = {t for t in row if t is not None}
        out.append(NO_TARGETS if not present else present.pop() if len(present) == 1 else SEVERAL_TYPES)
    return out


@dataclass(frozen=True)
class BatchResult:
    trajectory: Trajectory
    encounters: np.ndarray                    # (N, M) str or None
    oracle_results: list[list[OracleResult]]  # per run
    metrics: Metrics
    run_ids: list[str]
    context: HarnessContext
    cpa: TargetCpa                            # the evaluation's CPA, what storage records
    counterfactual: Trajectory | None = None   # the no-avoidance runs, one per run
    # Per run: -1 for a scenario given, else the given run whose navigating target it is the
    # view of (mvff.sim.traffic); empty = every run was given.
    parent: tuple[int, ...] = ()
    # Per run: its targets with a degenerate start (harness.degenerate); empty = none computed.
    degenerate: tuple[tuple[DegenerateTarget, ...], ...] = ()

    @property
    def n_given(self) -> int:
        return sum(1 for p in self.parent if p < 0) if self.parent else self.trajectory.n_scenarios

    def views_of(self, i: int) -> list[int]:
        """The runs of given run i's navigating targets."""
        return [k for k, p in enumerate(self.parent) if p == i]

    def summaries_of(self, i: int) -> list[dict[str, Any]]:
        """Given run i's summary, then those of its navigating targets (what `mvff run` prints)."""
        return [self.summary(r) for r in (i, *self.views_of(i))]

    @property
    def passed(self) -> list[bool]:
        return [run_passed(r) for r in self.oracle_results]

    def degenerate_of(self, i: int) -> tuple[DegenerateTarget, ...]:
        return self.degenerate[i] if self.degenerate else ()

    def worst_margin(self, i: int) -> float:
        margins = [r.margin for r in self.oracle_results[i] if r.applicable and np.isfinite(r.margin)]
        return min(margins) if margins else float("nan")

    def summary(self, i: int) -> dict[str, Any]:
        """The JSON object `mvff run --json` prints for run i."""
        traj, per_run, per_target = self.trajectory, self.metrics.per_run, self.metrics.per_target
        scenario = traj.scenarios[i]
        targets = []
        for j, target_id in enumerate(traj.target_ids(i)):
            targets.append({
                "id": target_id,
                "encounter": self.encounters[i, j],
                "min_distance_nm": _num(per_target["min_dist_nm"][i, j]),
                "first_turn": str(per_target["first_turn"][i, j]),
                "t_first_action_min": _num(per_target["t_first_action_min"][i, j]),
                "dcpa_at_first_action_nm": _num(per_target["dcpa_at_first_action_nm"][i, j]),
                "tcpa_at_first_action_min": _num(per_target["tcpa_at_first_action_min"][i, j]),
            })
        return {
            "scenario_id": scenario.id,
            "run_id": self.run_ids[i],
            "navigator": navigator_identity(scenario.own_ship.navigator.kind, scenario.own_ship.navigator.params).name,
            "rule_base": self.context.sim.rule_base_of(scenario).name,
            "collision": bool(per_run["collision"][i]),
            "min_distance_nm": _num(per_run["min_dist_nm"][i]),
            "goal_reached": bool(per_run["goal_reached"][i]),
            "final_time_min": _num(per_run["final_time_min"][i]),
            "colregs_score": _num(per_run["colregs_score"][i]),
            "targets": targets,
            "oracles": [r.to_dict() for r in self.oracle_results[i] if r.applicable],
            "passed": run_passed(self.oracle_results[i]),
            # Targets that start where no navigator can be judged (harness.degenerate).
            "degenerate": [t.to_dict() for t in self.degenerate_of(i)],
        }

    def run_rows(self) -> list[dict[str, Any]]:
        """Rows for the `runs` table: identity, provenance, every scalar metric, the oracles."""
        rows = []
        profile = self.context.oracles
        profile_hash = profile.hash        # (a JSON dump and a SHA-256 of the thresholds: once)
        for i, scenario in enumerate(self.trajectory.scenarios):
            rules = self.context.sim.rule_base_of(scenario)
            row: dict[str, Any] = {
                "run_id": self.run_ids[i],
                "navigator_config_hash": navigator_config_hash(scenario),
                "rule_base": rules.name,
                "rule_base_hash": rules.hash,
                "code_version": self.context.code_version,
                "oracles_name": profile.name,
                "oracles_hash": profile_hash,
                "passed": run_passed(self.oracle_results[i]),
                "worst_margin": self.worst_margin(i),
            }
            for name, values in self.metrics.per_run.items():
                value = values[i]
                row[name] = bool(value) if isinstance(value, (bool, np.bool_)) else float(value)
            row["oracles"] = [r.to_dict() for r in self.oracle_results[i] if r.applicable]
            row["targets"] = self.target_rows(i)
            row["degenerate"] = degenerate_label(self.degenerate_of(i))
            rows.append(row)
        return rows


    def target_rows(self, i: int) -> list[dict[str, Any]]:
        """Run i's per-target measurements (STORED_TARGET_METRICS) with target id and encounter."""
        per_target = self.metrics.per_target
        out = []
        for j, target_id in enumerate(self.trajectory.target_ids(i)):
            row: dict[str, Any] = {"target_id": target_id, "encounter": self.encounters[i, j]}
            for name in STORED_TARGET_METRICS:
                value = per_target[name][i, j]
                row[name] = (bool(value) if isinstance(value, (bool, np.bool_))
                             else str(value) if isinstance(value, str) else _num(value))
            out.append(row)
        return out


def _num(x: Any) -> float | None:
    x = float(x)
    return x if np.isfinite(x) else None


def evaluate_batch(scenarios: Sequence[Scenario], ctx: HarnessContext,
                   counterfactuals: CounterfactualCache | None = None) -> BatchResult:
    """Simulate one batch (shared dt_min) with its counterfactual and judge it.
    counterfactuals: shared with other batches (`simulate_runs`)."""
    traj, counterfactual, parent = simulate_runs(scenarios, ctx.sim, counterfactuals)
    result = judge(traj, ctx, counterfactual)
    return dataclasses.replace(result, parent=tuple(int(p) for p in parent))


def judge(traj: Trajectory, ctx: HarnessContext, counterfactual: Trajectory | None = None) -> BatchResult:
    """Classify, judge and measure a simulated batch; `counterfactual` = its no-avoidance runs
    (without it, alterations are measured against the course held when the risk began).

    Each block of runs is evaluated once (harness.oracles.evaluation) and that one Evaluation
    is handed to every oracle and every metric."""
    encounters, results, measured, cpa = _judged(traj, ctx, counterfactual, with_metrics=True)
    profile_hash = ctx.oracles.hash
    ids = [run_id(s, ctx.sim.rule_base_of(s).key, profile_hash) for s in traj.scenarios]
    degenerate = degenerate_targets(traj, *own_start_course_speed(traj), ctx.oracles.collision_dist_nm,
                                    ctx.oracles.min_passing_dist_nm)
    return BatchResult(traj, encounters, results, concat_metrics(measured), ids, ctx, TargetCpa.concat(cpa),
                       counterfactual, degenerate=tuple(degenerate))


@dataclass(frozen=True)
class OracleVerdicts:
    """What `judge_oracles` keeps of a batch: the fields of `BatchResult` it shares, the same
    values."""

    trajectory: Trajectory
    encounters: np.ndarray                    # (N, M) str or None
    oracle_results: list[list[OracleResult]]  # per run
    cpa: TargetCpa


def judge_oracles(traj: Trajectory, ctx: HarnessContext, counterfactual: Trajectory | None = None) -> OracleVerdicts:
    """`judge` without what only storage and reports read (metrics, run ids, degenerate starts):
    the same encounter types, oracle results and CPA. The witness search judges thousands of
    candidate runs that are never stored (those parts were about a tenth of its judging)."""
    encounters, results, _, cpa = _judged(traj, ctx, counterfactual, with_metrics=False)
    return OracleVerdicts(traj, encounters, results, TargetCpa.concat(cpa))


def _judged(traj: Trajectory, ctx: HarnessContext, counterfactual: Trajectory | None, with_metrics: bool):
    encounters = classify_targets(traj, ctx.classification)
    oracle_input = np.where(traj.target_present, encounters, "no-risk")
    results: list[list[OracleResult]] = []
    measured, cpa = [], []
    for start, evaluation in evaluation_blocks(traj, oracle_input, ctx.oracles, counterfactual):
        results += renumber(judge_evaluation(evaluation), start)
        if with_metrics:
            measured.append(measure(evaluation))
        cpa.append(evaluation.cpa)
    return encounters, results, measured, cpa


def evaluate_scenarios(scenarios: Sequence[Scenario], ctx: HarnessContext,
                       max_batch: int = 2048) -> list[tuple[list[int], BatchResult]]:
    """Evaluate any list of scenarios in batches; returns (indices into `scenarios`, result) pairs."""
    return [(idx, evaluate_batch([scenarios[i] for i in idx], ctx))
            for idx in group_for_batching(scenarios, max_batch)]
