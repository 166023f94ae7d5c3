"""Learn the MVFF rule base from generated encounters (issue 30): memberships, consequents, or both.

Run: `python -m harness.experiments.learn_rule_base --params consequents --start learned --seed 0
--log learn.jsonl` (optimise), then `python -m harness.experiments.learn_rule_base --from-log
learn.jsonl --write learned-consequents --validate-count 1000 --report docs/rule_base_learning.md`
(choose on a held-out training-side seed, gate on the paper's 12 cases, package, measure out of
sample). `--quick` is a seconds-long smoke run of the machinery (it proves nothing).

What is learned (--params):
- `memberships`: the 32 continuous collision-avoidance parameters of the family
  (mvff/fuzzy/family.py: the trapezoids of d_obs, v_rel, theta, phi), Table 1 kept (this made
  the packaged `learned` base, from `identified`);
- `consequents`: Table 1's cells, through the 24 grouped offsets of mvff/fuzzy/consequents.py
  (one per (d_obs, theta) and per (d_obs, phi) pair; its docstring says why not 210 free cells),
  the memberships of --start kept (this made `learned-consequents`, from `learned`);
- `both`: the two together (56 numbers).
`--offset-groups d+v_rel` adds the 36 (v_rel, theta) and (v_rel, phi) offsets (60 in all; see
mvff/fuzzy/consequents.py); `--start` may name a base with learned consequents, whose cells the
offsets then shift (offsets 0 are that base: stage 3 started from `learned-consequents` so).
Held fixed: the discrete reading of Table 1, the phi convention, the t-norm, the v_rel reading,
and the track-keeping partition (so the no-avoidance counterfactual of every encounter, steered
by track keeping, is the same for every candidate and is simulated once).

Objective (minimised, per candidate, over the training runs; rates in [0, 1]):
  1000 x collision rate + 1000 x (1 - goal-reached pass rate) + 100 x (1 - min-passing-distance pass rate)
  + 10 x (1 - give-way-starboard-first pass rate) + 10 x (1 - action-readily-apparent pass rate)
  + 1 x (1 - rate of runs passing every oracle)
so collisions and voyages that never arrive dominate (the goal term was added after the first
consequent run on the training seed reached a training optimum that passed every distance oracle
by turning away for good: 19 % of its training runs never reached the goal; logs are re-scored
with the current weights when read, so every stage is compared under one objective), then the
passing distance, then starboard-first and readily-apparent
action, as the issue orders them. Hard constraints: the paper's 12 cases under the checks of
harness.experiments.identify_rule_base (no collision and >= 0.5 nm, obstacle met, starboard
first, passes to the right, regains the track, goal): a candidate may violate only what
`identified` itself violates (Sim. B (b): the obstacle never enters the circle); each further
violation adds 10,000 x its size, so an infeasible candidate never beats a feasible one.

Optimiser: CMA-ES (the `cma` package, N. Hansen's reference implementation). The objective is a
simulation (non-smooth, noisy in its parameters through thresholded oracles, no gradients);
CMA-ES is derivative-free, invariant to the parameters' scales once given per-coordinate
standard deviations, bounded (box handling), and learns the correlations of its parameters
from small populations (4 + 3 ln n: 14 for the 32 memberships, 13 for the 24 offsets), so a
short run can improve on a good start (the start is the mean of the first generation). Differential evolution, used for
the identification, needs populations of several times the dimension to do the same.

Evaluation: each generation is simulated as batches of the vectorised simulator (candidates x
training encounters; every row with its own candidate rule base, mvff.fuzzy.stack.RuleBaseStack)
and judged by the oracles (harness.pipeline.judge) against the shared counterfactuals.

Split: training encounters are campaign encounters of seeds TRAIN_SEEDS, disjoint from the ci and
nightly seed (0, harness.nightly.config.DEFAULT_SEED and CampaignConfig's default); the checked
disjointness is an error, not a warning. Out-of-sample figures (ci campaign; a prefix of the
nightly seed-0 campaign) are measured after the choice and never feed back.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import gzip
import hashlib
import json
import resource
import subprocess
import sys
import time
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from harness.atomic_files import write_text_atomic
from harness.campaign import CampaignConfig, run_campaign
from harness.campaign.generate import generate_encounters, generate_scenarios
from harness.campaign.summary import RunSummary, summary_from_row
from harness.experiments import identify_rule_base as ident
from harness.stamps import stamp as common_stamp
from harness.nightly.config import DEFAULT_SEED as NIGHTLY_SEED
from harness.storage.store import McapSelection
from harness.paper import load_paper_cases, simulate_cases_with_counterfactuals, summarise
from harness.pipeline import HarnessContext, judge, primary_encounter, simulate_with_counterfactual
from harness.campaign.generate import encounter_kind
from mvff.errors import InputError
from mvff.fuzzy import family, load_rule_base
from mvff.fuzzy.consequents import N_OFFSETS, N_OFFSETS_VREL, OFFSET_BOUND_DEG, offset_consequents
from mvff.fuzzy.stack import RuleBaseStack
from mvff.scenario import NavigatorKind
from mvff.sim import SimContext, simulate

__all__ = ["LEARNED", "OBJECTIVE_WEIGHTS", "TRAIN_SEEDS", "identified_vector", "main", "objective_value",
           "out_of_sample", "paper_check", "run_rates", "stamp"]

ROOT = Path(__file__).resolve().parents[2]
TRAFFICGEN = ROOT / "tests" / "data" / "trafficgen"
VALIDATE_SEED = 30_002
START_BASE = "identified"
TRAIN_SEEDS = (30_001,)
OUT_OF_SAMPLE_SEEDS = (NIGHTLY_SEED, CampaignConfig().seed)
# Indices into family.PARAMS that are learned: the collision-avoidance memberships.
LEARNED = tuple(i for i, p in enumerate(family.PARAMS)
                if not p.integer and p.name.split("_")[0] in ("d", "v", "th", "ph"))
OBJECTIVE_WEIGHTS = {"collision": 1000.0, "goal-reached": 1000.0, "min-passing-distance": 100.0,
                     "give-way-starboard-first": 10.0, "action-readily-apparent": 10.0, "all": 1.0}
HARD_WEIGHT = 10_000.0
HEADLINE_ORACLES = ("min-passing-distance", "give-way-starboard-first", "action-readily-apparent")
MIN_DIST_NM = 0.5


def identified_vector(name: str = START_BASE) -> np.ndarray:
    """A packaged base (by default `identified`) as a family vector: its trapezoids read back into
    the family's free numbers (checked: decoding the vector gives the packaged trapezoids, and,
    for a base with Table 1's consequents, its cells; a learned base's cells are `start_cells`)."""
    rb = load_rule_base(name)
    d, v, th, ph = (p.array for p in rb.collision.inputs)
    tk = rb.track_d.array

    def centre(t):
        return (t[1] + t[2]) / 2, (t[2] - t[1]) / 2, t[1] - t[0], t[3] - t[2]

    x = {"d_near_core": d[0, 2], "d_near_ramp": d[0, 3] - d[0, 2], "d_far_ramp": d[1, 1] - d[1, 0],
         "d_far_core": d[1, 1], "v_s_core": v[0, 2], "v_s_ramp": v[0, 3] - v[0, 2],
         "v_b_ramp": v[2, 1] - v[2, 0], "v_b_core": v[2, 1],
         "th_f_half": th[3, 2], "th_f_ramp": th[3, 3] - th[3, 2], "th_rb_ramp": th[6, 1] - th[6, 0],
         "th_rb_core": th[6, 1], "ph_f_half": ph[2, 2], "ph_f_ramp": ph[2, 3] - ph[2, 2],
         "ph_rb_ramp": ph[4, 1] - ph[4, 0], "ph_rb_core": ph[4, 1],
         "tk_near_core": tk[0, 2], "tk_near_ramp": tk[0, 3] - tk[0, 2], "tk_far_ramp": tk[2, 1] - tk[2, 0],
         "tk_far_core": tk[2, 1]}
    for prefix, t in (("v_m", v[1]), ("th_rf", th[4]), ("th_rs", th[5]), ("ph_rs", ph[3])):
        c, h, lo, hi = centre(t)
        x.update({f"{prefix}_centre": c, f"{prefix}_half": h, f"{prefix}_left": lo, f"{prefix}_right": hi})
    c, h, lo, hi = centre(tk[1])
    x.update({"tk_mid_centre": c, "tk_mid_half": h, "tk_mid_ramp": lo})
    x["reading"] = family.READINGS.index((rb.table1_rows, rb.table1_columns, rb.table1_theta_order,
                                          rb.table1_phi_order))
    x.update({"phi_from": float(rb.phi_from), "product": float(rb.collision.t_norm.value == "product"),
              "closing": float(rb.v_rel_reading.value == "closing_speed")})
    vec = np.array([x[n] for n in family.NAMES], dtype=float)
    member = family.decode(vec)
    for a, b in zip(member.collision.inputs + (member.track_d,), rb.collision.inputs + (rb.track_d,)):
        if not np.allclose(a.array, b.array, atol=1e-4):
            raise ValueError(f"the family does not reproduce {name}'s {a.name}: {a.array} vs {b.array}")
    if rb.consequents_source == "table1" and not np.array_equal(member.collision.consequents,
                                                                rb.collision.consequents):
        raise ValueError(f"the family does not reproduce {name}'s consequents")
    return vec


def start_cells(name: str | None) -> np.ndarray | None:
    """The cells learned offsets shift: None (Table 1 under the member's reading) for a start with
    Table 1's consequents, else the packaged start's own cells (a stage started from a learned
    base, e.g. stage 3 from `learned-consequents`: its offsets 0 are that base exactly)."""
    if name is None:
        return None
    rb = load_rule_base(name)
    return None if rb.consequents_source == "table1" else np.array(rb.collision.consequents)


def learned_bounds(x0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The family's bounds on the learned coordinates, widened to hold the start."""
    lo = np.minimum(family.BOUNDS[list(LEARNED), 0], x0[list(LEARNED)])
    hi = np.maximum(family.BOUNDS[list(LEARNED), 1], x0[list(LEARNED)])
    return lo, hi


def full_vector(x0: np.ndarray, z: np.ndarray) -> np.ndarray:
    x = np.array(x0, dtype=float)
    x[list(LEARNED)] = z
    return x


def member_of(x: np.ndarray, offsets, name: str = "candidate", cells: np.ndarray | None = None):
    """The rule base of a family vector x and (None, or the 24 or 60 grouped offsets of
    mvff.fuzzy.consequents) learned consequents, shifting `cells` (None: Table 1 under x's
    reading; see start_cells). Raises ValueError for unordered terms."""
    member = family.decode(np.asarray(x, dtype=float), name=name)
    if cells is not None:
        cells = np.asarray(cells, dtype=float)
        member = dataclasses.replace(member, collision=dataclasses.replace(member.collision, consequents=cells),
                                     consequents_source="learned")
    if offsets is None:
        if cells is not None:
            digest = hashlib.sha256(member.hash.encode() + cells.tobytes()).hexdigest()[:16]
            member = dataclasses.replace(member, hash=digest)
        return member
    cons = offset_consequents(member.collision.consequents, offsets)
    digest = hashlib.sha256(member.hash.encode() + np.asarray(offsets, dtype=float).tobytes()
                            + (b"" if cells is None else cells.tobytes())).hexdigest()[:16]
    return dataclasses.replace(member, collision=dataclasses.replace(member.collision, consequents=cons),
                               consequents_source="learned", hash=digest)


def split_candidate(params: str, x0: np.ndarray, z: np.ndarray, fixed_offsets=None):
    """(family vector, offsets or None) of a CMA-ES candidate under --params; fixed_offsets: the
    start's offsets, kept when only memberships are learned."""
    z = np.asarray(z, dtype=float)
    n = len(LEARNED) if params in ("memberships", "both") else 0
    x = full_vector(x0, z[:n]) if n else np.array(x0, dtype=float)
    return x, (z[n:] if params in ("consequents", "both") else fixed_offsets)


def run_rates(summaries: list[RunSummary]) -> dict[str, float]:
    """Rates over runs: collisions, each headline oracle's pass rate, every oracle passing."""
    n = max(len(summaries), 1)
    out = {"runs": len(summaries), "collision": sum(s.collision for s in summaries) / n,
           "all": sum(s.passed for s in summaries) / n}
    names = list(dict.fromkeys(v.name for s in summaries for v in s.oracles))
    for name in list(HEADLINE_ORACLES) + [m for m in names if m not in HEADLINE_ORACLES]:
        out[name] = sum(all(v.passed for v in s.oracles if v.name == name) for s in summaries) / n
    return out


def objective_value(rates: dict[str, float], hard: float, weights: dict[str, float] | None = None) -> float:
    w = OBJECTIVE_WEIGHTS if weights is None else weights
    return (w["collision"] * rates["collision"] + w["goal-reached"] * (1 - rates.get("goal-reached", 1.0))
            + w["min-passing-distance"] * (1 - rates["min-passing-distance"])
            + w["give-way-starboard-first"] * (1 - rates["give-way-starboard-first"])
            + w["action-readily-apparent"] * (1 - rates["action-readily-apparent"])
            + w["all"] * (1 - rates["all"]) + HARD_WEIGHT * hard)


@dataclass(frozen=True)
class Training:
    scenarios: tuple
    kinds: tuple[str, ...]
    counterfactual: object
    cases: tuple
    allowed: np.ndarray      # (cases, constraints) bool: violations `identified` has too
    ctx: HarnessContext


def training_set(count: int, seeds: tuple[int, ...], quick: bool) -> Training:
    clash = set(seeds) & set(OUT_OF_SAMPLE_SEEDS)
    if clash:
        raise InputError("learn_rule_base", "--train-seeds", f"seeds other than the ci/nightly seeds "
                         f"{sorted(set(OUT_OF_SAMPLE_SEEDS))}", sorted(clash))
    scenarios, kinds = [], []
    for seed in seeds:
        encounters = generate_encounters(count, seed)
        scenarios += generate_scenarios(encounters, NavigatorKind.MVFF)
        kinds += [encounter_kind(k) for k in range(count)]
    ctx = HarnessContext.for_rule_base(START_BASE)
    _, counterfactual = simulate_with_counterfactual(scenarios, ctx.sim)
    cases = ident.load_cases(quick)
    start = load_rule_base(START_BASE)
    allowed = ident.simulate_candidates([start], cases, ctx.sim).violations[0] > 0
    return Training(tuple(scenarios), tuple(kinds), counterfactual, cases, allowed, ctx)


def evaluate(members, training: Training, per_batch: int) -> tuple[list[dict], np.ndarray]:
    """Rates on the training runs and hard violations on the paper's cases, per member."""
    n = len(training.scenarios)
    rates = []
    for start in range(0, len(members), per_batch):
        group = members[start:start + per_batch]
        stack = RuleBaseStack.of(group)
        rows = np.repeat(np.arange(len(group)), n)
        sim = dataclasses.replace(training.ctx.sim, rule_stack=stack, rule_rows=rows)
        traj = simulate(list(training.scenarios) * len(group), sim)
        cf = training.counterfactual.select(np.tile(np.arange(n), len(group)))
        result = judge(traj, training.ctx, cf)
        primary = primary_encounter(result.encounters)
        summaries = [summary_from_row(row, index=i % n, kind=training.kinds[i % n], encounter=primary[i],
                                      navigator="mvff", scenario_id=training.scenarios[i % n].id)
                     for i, row in enumerate(result.run_rows())]
        rates += [run_rates(summaries[k * n:(k + 1) * n]) for k in range(len(group))]
    viol = ident.simulate_candidates(members, training.cases, training.ctx.sim).violations > 0
    hard = (viol & ~training.allowed[None]).sum(axis=(1, 2)).astype(float)
    return rates, hard


def cpu_s() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def learn(args, progress) -> list[dict]:
    import cma

    training = training_set(args.train_count, tuple(args.train_seeds), args.quick)
    weights = dict(OBJECTIVE_WEIGHTS, **{"goal-reached": args.goal_weight})
    x0 = identified_vector(args.start)
    cells = start_cells(args.start)
    n_off = N_OFFSETS_VREL if args.offset_groups == "d+v_rel" else N_OFFSETS
    off0 = np.zeros(n_off)
    if args.init_log:
        prior = min((r for r in _read_log(args.init_log)[0] if r["hard"] == 0), key=lambda r: r["f"])
        x0 = np.array(prior["x"], dtype=float)
        if prior.get("offsets") is not None:
            off0 = np.zeros(n_off)
            off0[:len(prior["offsets"])] = prior["offsets"]   # 24 from an earlier stage: the v_rel ones 0
    fixed = off0 if args.init_log and off0.any() else None
    lo, hi, z0 = np.empty(0), np.empty(0), np.empty(0)
    if args.params in ("memberships", "both"):
        lo, hi = learned_bounds(x0)
        z0 = x0[list(LEARNED)]
    if args.params in ("consequents", "both"):
        # Offsets start at 0 (the start's own Table 1 cells), bounded by two Table 1 steps.
        lo = np.concatenate([lo, np.full(n_off, -OFFSET_BOUND_DEG)])
        hi = np.concatenate([hi, np.full(n_off, OFFSET_BOUND_DEG)])
        z0 = np.concatenate([z0, off0])
    opts = cma.CMAOptions()
    # cma reads seed 0 as "seed from the clock": --seed k is cma's seed k + 1, so every --seed is reproducible.
    opts.set({"bounds": [lo.tolist(), hi.tolist()], "CMA_stds": (args.sigma * (hi - lo)).tolist(),
              "seed": args.seed + 1, "popsize": args.popsize, "verbose": -9, "maxiter": args.maxiter})
    es = cma.CMAEvolutionStrategy(z0, 1.0, opts)
    log: list[dict] = []
    t0, c0 = time.perf_counter(), cpu_s()
    # Generation 0: the start itself, so the log holds the baseline measured the same way.
    candidates = [z0]
    generation = 0
    while True:
        xs = [split_candidate(args.params, x0, z, fixed) for z in candidates]
        members, ok = [], []
        for i, (x, offsets) in enumerate(xs):
            try:
                members.append(member_of(x, offsets, cells=cells))
                ok.append(i)
            except ValueError:
                pass
        f = np.full(len(xs), 1e9)
        if members:
            rates, hard = evaluate(members, training, args.per_batch)
            for k, i in enumerate(ok):
                f[i] = objective_value(rates[k], hard[k], weights)
                log.append({"generation": generation, "x": xs[i][0].tolist(),
                            "offsets": None if xs[i][1] is None else xs[i][1].tolist(),
                            "f": float(f[i]), "hard": float(hard[k]), "rates": rates[k]})
        best = min(log, key=lambda r: r["f"]) if log else None
        progress(f"generation {generation}: {len(xs)} candidates, best f so far {best['f'] if best else None:.3f}, "
                 f"{time.perf_counter() - t0:.0f} s wall, {cpu_s() - c0:.0f} s CPU")
        if generation > 0:
            es.tell(candidates, f.tolist())
        meta = {"seed": args.seed, "params": args.params, "start": args.start, "offset_groups": args.offset_groups,
                "cells_from": args.start if cells is not None else None,
                "init_log": str(args.init_log) if args.init_log else None, "goal_weight": args.goal_weight, "train_seeds": list(args.train_seeds),
                "train_count": args.train_count,
                "popsize": args.popsize, "sigma": args.sigma, "generations": generation + 1,
                "evaluations": len(log), "runs_simulated": len(log) * (len(training.scenarios) + len(training.cases)),
                "wall_s": time.perf_counter() - t0, "cpu_s": cpu_s() - c0, "quick": args.quick}
        if args.log:
            write_text_atomic(args.log, "".join(json.dumps(r) + "\n" for r in log))
            write_text_atomic(meta_path(args.log), json.dumps(meta, indent=1))
        generation += 1
        if generation > args.maxiter or es.stop() and generation > 1 or (
                args.max_seconds and time.perf_counter() - t0 > args.max_seconds):
            break
        candidates = es.ask()
    return log


# ---- choosing, packaging, out-of-sample measurement ------------------------------------------

def _context(base) -> HarnessContext:
    """A packaged base by name, or an in-memory RuleBase (the streamlined variants)."""
    rb = load_rule_base(base) if isinstance(base, str) else base
    return HarnessContext(sim=SimContext(rules=rb))


def paper_check(base) -> tuple[int, list[str]]:
    """The paper's 12 obstacle cases as tests/harness/test_paper.py checks them: no collision,
    >= 0.5 nm, starboard first for a moving obstacle, goal reached, the circle entered (Sim. B
    (b) does not enter it under any packaged base: a known failure, reported, not counted)."""
    from harness.experiments.rule_base_tables import PAPER_CASES
    cases = load_paper_cases(ROOT / "scenarios" / "paper", only=PAPER_CASES)
    refs, cfs = simulate_cases_with_counterfactuals(cases, _context(base).sim)
    lines, ok = [], 0
    for r in summarise(cases, refs, cfs):
        holds = (not r.collision and r.min_dist_nm >= MIN_DIST_NM and r.goal_reached
                 and (r.first_turn == "starboard" or not r.id.startswith("paper-c")))
        ok += holds
        lines.append(f"| {r.id} | {r.min_dist_nm:.3f} | {r.first_turn} | {'yes' if r.goal_reached else 'no'} | "
                     f"{'yes' if r.entered_ca else 'no'} | {'holds' if holds else '**fails**'} |")
    return ok, lines


def out_of_sample(base, count: int | None, store: Path | None = None, seed: int = 0) -> tuple[dict, float]:
    """Rates on the ci campaign (count None) or the first `count` encounters of `seed` (0: out of
    sample), and the CPU s. With `store`, runs are stored there (run ids carry the rule base's
    content hash) and a rerun resumes from them instead of simulating again."""
    c0 = cpu_s()
    summaries = campaign_summaries(base, count, seed, store)
    return run_rates(summaries), cpu_s() - c0


def campaign_summaries(base, count: int | None, seed: int, store: Path | None) -> list[RunSummary]:
    """MVFF under `base` on the ci campaign (count None) or the first `count` encounters of `seed`,
    one worker, stored in `store` when given (a rerun resumes from it)."""
    # No recordings: they re-simulate a run from its stored rule base name, which an in-memory
    # candidate does not have (and the runs table is all these figures need).
    config = CampaignConfig(profile="ci", count=count, seed=seed, navigators=(NavigatorKind.MVFF,), workers=1,
                            out=store, mcap=McapSelection.NONE)
    return list(run_campaign(config, functools.partial(_context, base)).summaries)


def stamp() -> str:
    try:
        commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                                text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    return f"commit {commit}, {datetime.now(timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}"


def _rates_row(name: str, rules: int, r: dict, cpu: float) -> str:
    return (f"| `{name}` | {rules} | {r['runs']} | {r['collision'] * 100:.1f} % | {r['min-passing-distance'] * 100:.1f} % | "
            f"{r['give-way-starboard-first'] * 100:.1f} % | {r['action-readily-apparent'] * 100:.1f} % | "
            f"{r['all'] * 100:.1f} % | {cpu:.0f} |")


def by_kind(names: list[str], seed: int, count: int, store: Path | None) -> list[str]:
    """Diagnosis on a TRAINING-side seed: collisions, min-passing-distance and stand-on-course per
    generated kind, per base (which encounters a rule base changes, and which it does not)."""
    per = {name: campaign_summaries(name, count, seed, store) for name in names}
    kinds = list(dict.fromkeys(s.kind for s in per[names[0]]))
    lines = [f"Diagnosis on the training-side seed {seed} (first {count} encounters; not out of sample): "
             "collisions / min-passing-distance passing / stand-on-course passing, per generated kind.", "",
             "| kind | runs | " + " | ".join(f"`{n}`" for n in names) + " |", "|---|---|" + "---|" * len(names)]
    for kind in kinds:
        cells = []
        for name in names:
            runs = [s for s in per[name] if s.kind == kind]
            r = run_rates(runs)
            cells.append(f"{sum(s.collision for s in runs)} / {r['min-passing-distance'] * 100:.0f} % / "
                         f"{r.get('stand-on-course', 1.0) * 100:.0f} %")
        lines.append(f"| {kind} | {sum(s.kind == kind for s in per[names[0]])} | " + " | ".join(cells) + " |")
    return lines + [""]


# Bands of the initial relative speed |v_target - v_own| of an encounter's first target, kn.
V_REL_BANDS_KN = (0.0, 15.0, 25.0, 35.0, float("inf"))


def initial_relative_speed_kn(encounter) -> float:
    """|v_target - v_own| at the start, kn, of the encounter's first target (own speed for a static one)."""
    t = encounter.targets[0]
    own = np.array([np.cos(np.radians(encounter.own_heading_deg)), np.sin(np.radians(encounter.own_heading_deg))])
    if t.static or t.course_deg is None:
        return float(encounter.own_speed_kn)
    tgt = np.array([np.cos(np.radians(t.course_deg)), np.sin(np.radians(t.course_deg))]) * t.speed_kn
    return float(np.hypot(*(tgt - own * encounter.own_speed_kn)))


def by_relative_speed(names: list[str], seed: int, count: int, store: Path | None) -> list[str]:
    """Diagnosis on a TRAINING-side seed: min-passing-distance failures per generated kind and band
    of the initial relative speed (why the stage-3 offsets add v_rel groups)."""
    encounters = generate_encounters(count, seed)
    speed = [initial_relative_speed_kn(e) for e in encounters]
    per = {name: campaign_summaries(name, count, seed, store) for name in names}
    bands = list(zip(V_REL_BANDS_KN[:-1], V_REL_BANDS_KN[1:]))
    label = [f"{lo:.0f}-{hi:.0f} kn" if hi < float("inf") else f">= {lo:.0f} kn" for lo, hi in bands]
    lines = [f"min-passing-distance failures per kind and initial relative speed (first target's |v_target - "
             f"v_own|), seed {seed}, first {count} encounters (training side): failing runs / runs.", "",
             "| kind | base | " + " | ".join(label) + " |", "|---|---|" + "---|" * len(bands)]
    kinds = list(dict.fromkeys(s.kind for s in per[names[0]]))
    for kind in kinds:
        if kind == "static":
            continue
        for name in names:
            cells = []
            for lo, hi in bands:
                runs = [s for s in per[name] if s.kind == kind and lo <= speed[s.index] < hi]
                bad = sum(not all(v.passed for v in s.oracles if v.name == "min-passing-distance") for s in runs)
                cells.append(f"{bad} / {len(runs)}" if runs else "")
            lines.append(f"| {kind} | `{name}` | " + " | ".join(cells) + " |")
    return lines + [""]


def hardest_turn_probe(count: int, store: Path | None) -> list[str]:
    """What no consequent in Table 1's range can add: `learned` with every cell at 90 degrees (the
    hardest starboard turn Table 1 allows, whenever any obstacle is approaching inside the circle,
    whatever the memberships), on the nightly prefix. A probe of the structure, not a candidate."""
    base = load_rule_base("learned")
    cons = np.full_like(base.collision.consequents, 90.0)
    probe = dataclasses.replace(base, collision=dataclasses.replace(base.collision, consequents=cons),
                                name="probe-hard-starboard", consequents_source="learned",
                                hash=hashlib.sha256(b"every cell 90 degrees").hexdigest()[:16])
    r, _ = out_of_sample(probe, count, store)
    return ["## A probe: the hardest starboard turn everywhere", "",
            f"Every cell at 90 degrees (MVFF's largest Table 1 turn as soon as an approaching obstacle is inside "
            f"the circle), on the first {count} encounters of the nightly seed 0 (a probe of what the rule base "
            f"can change, not a candidate: never packaged, never chosen): {_fmt(r)}; stand-on-course "
            f"{r.get('stand-on-course', float('nan')) * 100:.1f} %. Collisions that remain under it are "
            "beyond any starboard-only rule base on these inputs in the sense that turning harder, earlier "
            "(at the circle) does not avoid them; turning less may avoid a few of them, and more so the "
            "late (multi-target, overtaking-from-behind) ones.", ""]


def trafficgen_rates(base) -> tuple[dict, float]:
    """Rates on the trafficgen / maritime-schema fixtures (tests/data/trafficgen), and the CPU s."""
    from harness.commands.common import load_inputs
    from harness.pipeline import evaluate_scenarios

    files = sorted(str(p) for p in TRAFFICGEN.glob("*.json"))
    if not files:
        raise InputError(str(TRAFFICGEN), "*.json", "the trafficgen fixtures", "no file")
    scenarios = load_inputs(files, "mvff")
    c0 = cpu_s()
    summaries = []
    for idx, result in evaluate_scenarios(scenarios, _context(base)):
        primary = primary_encounter(result.encounters)
        summaries += [summary_from_row(row, index=idx[k], kind=primary[k], encounter=primary[k], navigator="mvff",
                                       scenario_id=scenarios[idx[k]].id) for k, row in enumerate(result.run_rows())]
    return run_rates(summaries), cpu_s() - c0


def choose(log: list[dict], args) -> tuple[dict | None, list[dict]]:
    """The feasible candidate to package. With --validate-count: the start and the --validate-top
    best feasible candidates by training objective, re-measured on the first --validate-count
    encounters of the TRAINING-side seed --validate-seed, chosen by that objective (the paper's
    cases already hold for every feasible one); else the best training objective."""
    feasible = sorted((r for r in log if r["hard"] == 0), key=lambda r: r["f"])
    if not feasible or not args.validate_count:
        return (feasible[0] if feasible else None), []
    clash = {args.validate_seed} & set(OUT_OF_SAMPLE_SEEDS)
    if clash:
        raise InputError("learn_rule_base", "--validate-seed", "a seed other than the ci/nightly seeds",
                         sorted(clash))
    stages = sorted({r.get("stage", 1) for r in log})
    pool = [log[0]] + [r for k in stages for r in [q for q in feasible if q.get("stage", 1) == k][:args.validate_top]
                       if r is not log[0]]
    for r in pool:
        member = member_of(np.array(r["x"]), r.get("offsets"), name="validation", cells=start_cells(r.get("cells_from")))
        r["validation"], _ = out_of_sample(member, args.validate_count, args.store, args.validate_seed)
        r["validation_f"] = objective_value(r["validation"], 0.0)
    return min(pool, key=lambda r: r["validation_f"]), pool


def _oracle_table(names: list[str], measured: dict) -> list[str]:
    oracles = [k for k in measured[names[0]] if k not in ("runs", "collision", "all")]
    return ["", "Every oracle's pass rate (a run passes an oracle when every target's verdict passes; "
            "not-applicable counts as passed):", "",
            "| oracle | " + " | ".join(f"`{n}`" for n in names) + " |", "|---|" + "---|" * len(names),
            *[f"| {k} | " + " | ".join(f"{measured[n].get(k, float('nan')) * 100:.1f} %" for n in names) + " |"
              for k in oracles], ""]


HEADLINE = ("collision", "min-passing-distance", "give-way-starboard-first", "action-readily-apparent", "all")


def better_everywhere(new: dict, old: dict) -> bool:
    """The default-change rule: no headline figure worse, and fewer collisions."""
    no_worse = all((new[k] <= old[k]) if k == "collision" else (new[k] >= old[k]) for k in HEADLINE)
    return no_worse and new["collision"] < old["collision"]


def _read_log(path: Path) -> tuple[list[dict], dict]:
    """A --log and its meta; every candidate's f re-scored under the current OBJECTIVE_WEIGHTS."""
    text = gzip.decompress(path.read_bytes()).decode() if path.suffix == ".gz" else path.read_text()
    log = [json.loads(line) for line in text.splitlines() if line.strip()]
    if not log:
        raise InputError(str(path), "<lines>", "evaluated candidates", "none")
    meta = json.loads(meta_path(path).read_text())
    for r in log:
        r["f_logged"], r["f"] = r["f"], objective_value(r["rates"], r["hard"])
        r["cells_from"] = meta.get("cells_from")
    return log, meta


def meta_path(log: Path) -> Path:
    """learn-3.jsonl (or learn-3.jsonl.gz) -> learn-3.meta.json."""
    log = Path(log)
    return (log.with_suffix("") if log.suffix == ".gz" else log).with_suffix(".meta.json")


def _what(meta: dict) -> str:
    start = meta.get("start", START_BASE) + (f" (best of {Path(meta['init_log']).name})" if meta.get("init_log") else "")
    n = N_OFFSETS_VREL if meta.get("offset_groups", "d") == "d+v_rel" else N_OFFSETS
    groups = (f"{n} grouped consequent offsets of mvff/fuzzy/consequents.py"
              + (" (the 24 (d_obs, theta) and (d_obs, phi) groups and the 36 (v_rel, theta) and (v_rel, phi) ones)"
                 if n == N_OFFSETS_VREL else "")
              + (f", shifting the cells of `{meta['cells_from']}`" if meta.get("cells_from") else ""))
    return {"memberships": f"the 32 collision-avoidance memberships of `{start}` (its consequents kept)",
            "consequents": f"the {groups} (memberships of `{start}` kept)",
            "both": f"the 32 memberships and the {groups}, from `{start}`"
            }[meta.get("params", "memberships")]


# Why stage 3 adds the v_rel groups: the diagnosis made before it (training seeds only).
STAGE3_WHY = [
    "Why stage 3 adds v_rel groups. Before it, `learned-consequents` was run on 2,000 encounters of each of the "
    "training seeds 30001, 30003 and 30004 (6,000 runs; never seed 0, never the ci campaign): min-passing-distance "
    "failed in 689 runs (11.5 %) and 64 collided (1.07 %). The failures were not spread evenly: crossing-stand-on "
    "290 of 858 (34 %, 40 collisions), crossing-give-way 137 (16 %, 12 collisions), multi 133 (16 %, 12 "
    "collisions), overtaking-give-way 100 (12 %), head-on 29 (3 %), overtaking-stand-on and static none. Within "
    "the kinds they split by the relative speed: crossing-stand-on failed in 61 % of its runs at 10-15 kn and "
    "21-27 % above 25 kn (the target converging from the port bow at 45-90 degrees of relative course, passing "
    "astern of own ship without action: a starboard turn brings own ship toward its course, the relative speed "
    "falls further and the close quarters last); crossing-give-way failed in 7 % at 10-15 kn and 34 % at 30-40 kn; "
    "overtaking-give-way only below 10 kn, head-on only above 30 kn. The 24 groups of stages 1 and 2 shift a "
    "cell by its (d_obs, theta) and (d_obs, phi) only, so a learned turn could follow the relative speed only "
    "through Table 1's own columns; the (v_rel, theta) and (v_rel, phi) groups give it that freedom. They are "
    "consequents, which the paper gives as Table 1 and the issue asks to learn; nothing the paper fixes is "
    "added: the 4 nm circle (the paper's r), acting only inside it and only while the obstacle approaches "
    "(Section 4's rule 3), the largest turn of several obstacles, starboard-only turns (Table 1's 0 to 90 "
    "degrees) and the absence of roles (the stand-on vessel turns like the give-way one) all stay. The same "
    "breakdown, for the bases before and after stage 3, on the validation seed:", ""]


# Stages 1 and 2 (they packaged `learned-consequents`): their logs were not kept, so their commands and
# figures are those of the report generated from them (docs/rule_base_learning.md at commit 533decb).
EARLIER_STAGES = (
    ("python -m harness.experiments.learn_rule_base --seed 0 --params consequents --start learned --goal-weight 0 "
     "--train-seeds 30001 --train-count 280 --popsize 12 --sigma 0.12 --maxiter 40 --log learn-1.jsonl",
     "the 24 grouped consequent offsets (memberships of `learned` kept); 280 encounters of seed 30001 plus the "
     "paper's 12 cases; CMA-ES seed 0, 12 candidates per generation, 41 generations, 481 candidate evaluations, "
     "140452 simulated runs; 760 CPU s (1483 s wall); in sample: start f = 87.46 (collisions 4.3 %, "
     "min-passing-distance 60.7 %), best feasible f = 22.15 (collisions 0.7 %, min-passing-distance 87.5 %)."),
    ("python -m harness.experiments.learn_rule_base --seed 1 --params both --start learned --init-log learn-1.jsonl "
     "--goal-weight 1000 --train-seeds 30001 30003 --train-count 160 --popsize 14 --sigma 0.05 --maxiter 22 "
     "--log learn-2.jsonl",
     "the 32 memberships and the 24 grouped consequent offsets, from the best of stage 1; 160 encounters of each "
     "of seeds 30001 and 30003 plus the paper's 12 cases; CMA-ES seed 1, 14 candidates per generation, 23 "
     "generations, 309 candidate evaluations, 102588 simulated runs; 594 CPU s (1086 s wall); in sample: start "
     "f = 26.59 (collisions 0.3 %, min-passing-distance 88.4 %), best feasible f = 15.52 (collisions 0.3 %, "
     "min-passing-distance 90.3 %). Its candidate generation 17, chosen on seed 30002 (1000 encounters), is "
     "`learned-consequents`."),
)
EARLIER_COST = (1353.0, 790)   # 760 + 594 CPU s unrounded: 1353


def report(args, argv) -> int:
    stages = [_read_log(p) for p in args.from_log]
    first = args.first_stage
    if first not in (1, len(EARLIER_STAGES) + 1):
        raise InputError("learn_rule_base", "--first-stage", f"1, or {len(EARLIER_STAGES) + 1} (after the "
                         f"{len(EARLIER_STAGES)} stages whose logs were not kept)", first)
    for k, (log, _) in enumerate(stages):
        for r in log:
            r["stage"] = first + k
    log = [r for stage, _ in stages for r in stage]
    metas = [m for _, m in stages]
    start = log[0]
    chosen, pool = choose(log, args)
    meta = metas[chosen["stage"] - first] if chosen else metas[0]
    params, what = meta.get("params", "memberships"), _what(meta)
    shown = " ".join(Path(a).name if "/" in a else a for a in argv)
    lines = ["# Learning the rule base from generated encounters (issue 30)", "",
             common_stamp(f"python -m harness.experiments.learn_rule_base {shown}"), "",
             "Reproduce the learning from its seed (one CMA-ES run per stage; a later stage starts from the best "
             "feasible candidate of the earlier one's log, or from the base an earlier stage packaged):", "", "```"]
    if first > 1:
        lines += [cmd for cmd, _ in EARLIER_STAGES]
    for k, m in enumerate(metas):
        lines.append(f"python -m harness.experiments.learn_rule_base --seed {m['seed']} --params "
                     f"{m.get('params', 'memberships')} --start {m.get('start', START_BASE)}"
                     + (f" --offset-groups {m['offset_groups']}" if m.get("offset_groups", "d") != "d" else "")
                     + (f" --init-log learn-{first + k - 1}.jsonl" if m.get("init_log") else "")
                     # A log without goal_weight predates the goal term: it ran with none.
                     + f" --goal-weight {m.get('goal_weight', 0):g}"
                     + f" --train-seeds {' '.join(map(str, m['train_seeds']))} --train-count {m['train_count']} "
                     f"--popsize {m['popsize']} --sigma {m['sigma']} --maxiter {m['generations'] - 1} "
                     f"--log learn-{first + k}.jsonl")
    kept = []
    for k, path in enumerate(args.from_log):
        try:
            kept.append(f"stage {first + k}: `{Path(path).resolve().relative_to(ROOT)}`")
        except ValueError:
            pass          # a log outside the repository: not named
    lines += ["```", "", *([f"Logs kept in the repository (every evaluated candidate, its figures and the meta "
                            f"of its run; `--from-log` reads them): {', '.join(kept)}.", ""] if kept else []),
              "Method, objective weights, hard constraints and the optimiser's justification: the docstrings of "
              "`harness/experiments/learn_rule_base.py` and `mvff/fuzzy/consequents.py`. The earlier `learned` "
              "base (memberships only, from `identified`, Table 1 kept) is measured below beside the new one.", "",
              "## Training budget and cost", ""]
    if first > 1:
        lines += [f"Stages {' and '.join(map(str, range(1, first)))} packaged `learned-consequents`; their logs were not kept (they were "
                  "written outside the repository), so their figures below are those of the report generated from "
                  "them at commit 533decb, not re-read here, and their candidates are not in the choice below.", ""]
        for k, (_, text) in enumerate(EARLIER_STAGES):
            lines += [f"Stage {k + 1}: {text}", ""]
    for k, (stage, m) in enumerate(stages):
        feasible = [r for r in stage if r["hard"] == 0]
        lines += [f"Stage {first + k}: {_what(m)}.", "",
                  f"- training set: {m['train_count']} encounters of each campaign seed of {m['train_seeds']} "
                  f"({m['train_count'] * len(m['train_seeds'])} in all; "
                  f"every kind; disjoint from the ci and nightly seed {sorted(set(OUT_OF_SAMPLE_SEEDS))}), plus the "
                  f"paper's {len(ident.CASES)} cases as hard constraints;",
                  f"- CMA-ES, seed {m['seed']}, {m['popsize']} candidates per generation, {m['generations']} "
                  f"generations including generation 0 (the start alone); {m['evaluations']} candidate "
                  f"evaluations, {m['runs_simulated']} simulated runs (plus the counterfactuals once);",
                  f"- cost: {m['cpu_s']:.0f} CPU s ({m['wall_s']:.0f} s wall, 1 process under nice on a shared "
                  "2-core machine);",
                  f"- training figures (in sample): start f = {stage[0]['f']:.2f} ({_fmt(stage[0]['rates'])}); best "
                  f"feasible f = {min(r['f'] for r in feasible):.2f}"
                  + (f" ({_fmt(min(feasible, key=lambda r: r['f'])['rates'])})." if feasible else "."), ""]
    earlier_cpu, earlier_evals = (EARLIER_COST if first > 1 else (0.0, 0))
    lines += [f"Total: {earlier_cpu + sum(m['cpu_s'] for m in metas):.0f} CPU s, "
              f"{earlier_evals + sum(m['evaluations'] for m in metas)} candidate evaluations"
              + (f" (stages {' and '.join(map(str, range(1, first)))}: {earlier_cpu:.0f} CPU s, {earlier_evals})" if first > 1 else "") + ".", ""]
    if pool:
        lines += [f"Choice on a held-out TRAINING-side seed ({args.validate_seed}, its first {args.validate_count} "
                  f"encounters; never seed 0): the start and the {args.validate_top} best feasible candidates by "
                  "training objective of each stage, re-measured there; the lowest objective is packaged.", "",
                  "| candidate | stage | generation | training f | validation f | validation figures |",
                  "|---|---|---|---|---|---|"]
        lines += [f"| {'**chosen**' if r is chosen else ('start' if r is start else '')} | {r['stage']} | "
                  f"{r['generation']} | {r['f']:.2f} | {r['validation_f']:.2f} | {_fmt(r['validation'])} |"
                  for r in pool]
        lines.append("")
    status = 0
    names = list(args.bases)
    paper = {name: paper_check(name) for name in names}
    if chosen is not None and args.write:
        member = member_of(np.array(chosen["x"]), chosen.get("offsets"), name=args.write,
                           cells=start_cells(chosen.get("cells_from")))
        target = ROOT / "mvff" / "data" / "rule_bases" / args.write
        header = (f"python -m harness.experiments.learn_rule_base (seed {meta['seed']}, --params {params}, stage "
                  f"{chosen['stage']})\nLearned on generated encounters (seeds {meta['train_seeds']}): {what}.\n"
                  "See docs/rule_base_learning.md.")
        family.write_rule_base(member, target, header)
        paper[args.write] = paper_check(args.write)
        ok, ok_new = paper[START_BASE][0] if START_BASE in paper else paper_check(START_BASE)[0], paper[args.write][0]
        if ok_new < ok:
            import shutil
            shutil.rmtree(target)
            lines += [f"The chosen member holds {ok_new} of the paper's 12 cases against `identified`'s {ok}: "
                      "not packaged.", ""]
            status = 1
        elif args.write not in names:
            names.append(args.write)
    names += [n for n in args.also if n not in names]
    paper.update({n: paper_check(n) for n in names if n not in paper})
    lines += ["## The paper's 12 cases (as tests/harness/test_paper.py checks them)", ""]
    for name in names:
        ok, rows = paper[name]
        entered = sum(row.split(" | ")[4] == "yes" for row in rows)
        rb = load_rule_base(name)
        lines += [f"**`{name}`** ({rb.key}, {rb.rule_count} rules): {ok}/12 hold (no collision, >= 0.5 nm, "
                  f"starboard first when moving, goal); the obstacle enters the 4 nm circle in {entered}/12 "
                  "(paper-b-b never does under any packaged base: the strict xfail of test_paper.py).", "",
                  "| case | min dist (nm) | first turn | goal | enters 4 nm circle | checks |", "|---|---|---|---|---|---|",
                  *rows, ""]
    head = ["| rule base | rules | runs | collisions | min-passing-distance | give-way-starboard-first | "
            "action-readily-apparent | every oracle | CPU s (this run; runs resumed from --store cost only their "
            "reading) |", "|---|---|---|---|---|---|---|---|---|"]
    results = {}
    sets = [("ci campaign (70 encounters, seed 0)", "ci", lambda n: out_of_sample(n, None, args.store))]
    if args.oos_count:
        sets.append((f"nightly campaign, seed 0, its first {args.oos_count} encounters", "nightly",
                     lambda n: out_of_sample(n, args.oos_count, args.store)))
    if args.fresh_seed is not None and args.oos_count:
        tuned = {args.validate_seed, *(s for m in metas for s in m["train_seeds"]), *(
            s for s in (30_001, 30_002, 30_003) if first > 1)}       # stages 1-2 trained and chose on these
        if args.fresh_seed in tuned | set(OUT_OF_SAMPLE_SEEDS):
            raise InputError("learn_rule_base", "--fresh-seed", f"a seed nothing was tuned or measured on (not "
                             f"{sorted(tuned | set(OUT_OF_SAMPLE_SEEDS))})", args.fresh_seed)
        sets.append((f"a fresh seed, {args.fresh_seed}, its first {args.oos_count} encounters (no stage trained, "
                     "chose or was diagnosed on it)", "fresh",
                     lambda n: out_of_sample(n, args.oos_count, args.store, args.fresh_seed)))
    sets.append(("the trafficgen fixtures (tests/data/trafficgen, 8 situations)", "trafficgen", trafficgen_rates))
    # The fresh seed measures the default, the chosen stage's start and the written base (cost).
    fresh = [n for n in names if n in (START_BASE, meta.get("cells_from"), args.write)]
    for title, key, measure in sets:
        lines += [f"## Out of sample: {title}", ""]
        if key == "nightly" and first > 1:
            lines += ["This is the learning's second look at the nightly seed 0: the first was the report of "
                      "stages 1 and 2 (`learned-consequents` missing both targets there), which is why a stage 3 "
                      "was run; stage 3 trained, chose and was diagnosed on training-side seeds only, and its "
                      "choice was fixed and packaged before this table was measured. The fresh seed below is "
                      "the first look at its encounters.", ""]
        lines += head
        measured = {}
        shown_names = fresh if key == "fresh" else names
        for name in shown_names:
            r, cpu = measure(name)
            measured[name] = r
            lines.append(_rates_row(name, load_rule_base(name).rule_count, r, cpu))
        results[key] = measured
        lines += _oracle_table(shown_names, measured)
    if args.validate_count:
        lines += ["## Where the collisions are (training-side diagnosis)", "",
                  *by_kind(names, args.validate_seed, args.validate_count, args.store)]
        if args.speed_bands:
            lines += [*STAGE3_WHY, *by_relative_speed(args.speed_bands, args.validate_seed, args.validate_count,
                                                     args.store)]
    if args.probe and args.oos_count:
        lines += hardest_turn_probe(args.oos_count, args.store)
    lines += _decision(names, results, paper, args.oos_count, args.write)
    nightly = ("" if args.oos_count >= 10_000 else
               f"The nightly 10,000 (seed 0) is measured on its first {args.oos_count} encounters only. ")
    lines += [line.replace("{nightly}", nightly) for line in _LIMITS]
    if args.report:
        write_text_atomic(args.report, "\n".join(lines) + "\n")
    else:
        print("\n".join(lines))
    return status


def _decision(names, results, paper, oos_count, best: str | None = None) -> list[str]:
    """The default-change rule applied to the measured figures, and the issue's targets."""
    if "nightly" not in results or START_BASE not in names:
        return []
    out = ["## The default and the targets", "",
           "Headline figures: collisions, min-passing-distance, give-way-starboard-first, action-readily-apparent "
           "and every oracle, on the nightly prefix and on the ci campaign, and the paper's 12 cases. The default "
           f"changes only for a base no worse than `{START_BASE}` on each of them (both campaigns), with fewer "
           "collisions, and 12/12.", ""]
    for name in names:
        if name == START_BASE or name == "ruspini":
            continue
        out += _targets(name, results, paper)
    if best and best in results["nightly"]:
        b = results["nightly"][best]
        for name in names:
            if name == best or load_rule_base(name).rule_count > 100:
                continue
            n = results["nightly"][name]
            rel = {k: (n[k] - b[k]) / b[k] if b[k] else float("inf") for k in HEADLINE}
            ok = all(abs(v) <= 0.10 for v in rel.values())
            out.append(f"- streamlined target: `{name}` ({load_rule_base(name).rule_count} rules) against `{best}` on "
                       "the nightly, relative differences: " + ", ".join(
                           f"{'every oracle' if k == 'all' else k} {n[k] * 100:.2f} vs {b[k] * 100:.2f} % "
                           f"({rel[k] * 100:+.1f} %)" for k in HEADLINE)
                       + f": {'within' if ok else 'not within'} 10 % on every headline figure.")
    return out + [""]


def _targets(name, results, paper) -> list[str]:
    out = []
    for key in ("nightly", "fresh"):
        if key not in results or name not in results[key]:
            continue
        n, i = results[key][name], results[key][START_BASE]
        wins = (better_everywhere(n, i) and better_everywhere(results["ci"][name], results["ci"][START_BASE])
                and paper[name][0] == 12)
        worse = [k for k in HEADLINE if (n[k] > i[k] if k == "collision" else n[k] < i[k])]
        where = "the nightly" if key == "nightly" else "the fresh seed"
        out.append(f"- `{name}`: {'better' if wins else 'not better'} on every headline figure ({where} and the ci "
                   "campaign" + (f"; {where} worse on: {', '.join(worse)}" if worse else "") + f"); targets on {where}: "
                   f"collisions {n['collision'] * 100:.2f} % (target < 1 %: {'met' if n['collision'] < 0.01 else 'not met'}), "
                   f"min-passing-distance {n['min-passing-distance'] * 100:.1f} % (target >= 90 %: "
                   f"{'met' if n['min-passing-distance'] >= 0.9 else 'not met'}), every oracle {n['all'] * 100:.1f} % "
                   f"against `{START_BASE}`'s {i['all'] * 100:.1f} % ({'met' if n['all'] >= i['all'] else 'not met'}), "
                   f"paper cases {paper[name][0]}/12.")
    return out


def _fmt(r: dict) -> str:
    return (f"collisions {r['collision'] * 100:.1f} %, min-passing-distance {r['min-passing-distance'] * 100:.1f} %, "
            f"starboard-first {r['give-way-starboard-first'] * 100:.1f} %, readily-apparent "
            f"{r['action-readily-apparent'] * 100:.1f} %, goal-reached {r.get('goal-reached', 1.0) * 100:.1f} %, "
            f"every oracle {r['all'] * 100:.1f} %")


_LIMITS = ["## What the method cannot do", "",
           "MVFF has no notion of roles: it avoids whatever enters its circle (4 nm), whoever has the right of way, "
           "and only once it is inside. The oracles it cannot pass by construction are the stand-on ones that ask "
           "it to hold its course (stand-on-course, Rule 17(a)(i)): when a give-way vessel comes inside the circle "
           "before the stand-on window closes, MVFF turns, whatever its memberships or consequents; a learned base "
           "that turns earlier and harder for give-way encounters turns for stand-on ones too, so stand-on-course "
           "falls as min-passing-distance rises. stand-on-speed passes only because MVFF never changes speed. Every "
           "oracle stays in the per-oracle tables above and in `every oracle`.", "",
           "Where the collisions left are: the training-side diagnosis above (not seed 0) puts most of those "
           "of the learned bases in crossing-stand-on encounters, where the other vessel comes from port and "
           "the rules leave MVFF only starboard turns; the probe shows how far turning harder everywhere goes, "
           "and what it costs (goal-reached, readily-apparent).", "",
           "Nor can a rule base act before an obstacle enters the circle, nor weigh two obstacles (the guidance "
           "takes the largest turn any one of them asks for), nor turn to port (Table 1's range, kept by the "
           "learned consequents: 0 to 90 degrees).", "",
           "## What was not reached", "",
           "- {nightly}The targets of the issue that the section above marks `not met`.",
           "- The default stays `identified` in this branch even where the rule above is met: a learned base "
           "that turns harder also fails more stand-on-course and reaches its goal in fewer runs (goal-reached, "
           "in the per-oracle tables), and switching re-baselines the regression fixtures "
           "(scenarios/regressions/*.expected.json) and every page measured under the default; the switch is "
           "one line (DEFAULT_RULE_BASE in mvff/fuzzy/rulebase.py), left to a separate change.",
           "- Learning budget: one CMA-ES run per stage, on 280 to 600 training encounters; the 210 cells are "
           "learned through grouped offsets (24 in stages 1 and 2, 60 in stage 3), not one by one, and stage 3 "
           "kept the memberships of `learned-consequents`.", ""]


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smoke run: 7 encounters, 2 cases, 1 generation of 3")
    parser.add_argument("--seed", type=int, default=0, help="the optimiser's seed")
    parser.add_argument("--params", choices=("memberships", "consequents", "both"), default="memberships",
                        help="what is learned: the 32 memberships, the 24 grouped consequent offsets, or both")
    parser.add_argument("--goal-weight", type=float, default=OBJECTIVE_WEIGHTS["goal-reached"],
                        help="weight of (1 - goal-reached rate) while optimising (0 reproduces runs made before it)")
    parser.add_argument("--start", default=START_BASE, help="packaged base (Table 1 consequents) to start from")
    parser.add_argument("--train-seeds", type=int, nargs="+", default=list(TRAIN_SEEDS))
    parser.add_argument("--train-count", type=int, default=140, help="encounters per training seed")
    parser.add_argument("--popsize", type=int, default=14)
    parser.add_argument("--sigma", type=float, default=0.08, help="initial step, as a fraction of each bound range")
    parser.add_argument("--maxiter", type=int, default=30)
    parser.add_argument("--offset-groups", choices=("d", "d+v_rel"), default="d",
                        help="consequent offsets: the 24 (d_obs, theta) and (d_obs, phi) groups, or those and the "
                             "36 (v_rel, theta) and (v_rel, phi) groups (60; mvff/fuzzy/consequents.py)")
    parser.add_argument("--max-seconds", type=float, default=0.0, help="stop after this wall time (0: none)")
    parser.add_argument("--per-batch", type=int, default=4, help="candidates per simulator batch")
    parser.add_argument("--log", type=Path, help="every evaluated candidate as JSON lines (+ .meta.json)")
    parser.add_argument("--from-log", type=Path, nargs="+",
                        help="choose from previous --log files (stages) instead of optimising")
    parser.add_argument("--init-log", type=Path,
                        help="start from the best feasible candidate of this --log (a second stage)")
    parser.add_argument("--fresh-seed", type=int,
                        help="also measure the first --oos-count encounters of this seed (one nothing was tuned on)")
    parser.add_argument("--first-stage", type=int, default=1,
                        help=f"number of the first --from-log stage: 1, or {len(EARLIER_STAGES) + 1} to follow the "
                             "earlier stages whose logs were not kept (their commands and figures are quoted)")
    parser.add_argument("--write", metavar="NAME", help="package the chosen member as rule base NAME")
    parser.add_argument("--report", type=Path, help="write the markdown report here")
    parser.add_argument("--bases", nargs="+", default=[START_BASE, "learned", "ruspini"],
                        help="packaged bases measured beside the written one")
    parser.add_argument("--also", nargs="*", default=[], help="packaged bases measured after the written one")
    parser.add_argument("--validate-seed", type=int, default=VALIDATE_SEED, help="training-side choice seed")
    parser.add_argument("--validate-count", type=int, default=0, help="its encounters (0: choose by training f)")
    parser.add_argument("--validate-top", type=int, default=5)
    parser.add_argument("--store", type=Path, help="store campaign runs here; a rerun resumes from them")
    parser.add_argument("--speed-bands", nargs="*", default=[],
                        help="bases broken down by kind and initial relative speed on the validation seed")
    parser.add_argument("--probe", action="store_true", help="also measure the every-cell-90-degrees probe")
    parser.add_argument("--oos-count", type=int, default=1000,
                        help="encounters of the nightly seed-0 campaign measured out of sample (0: none)")
    args = parser.parse_args(argv)
    if args.quick:
        args.train_count, args.popsize, args.maxiter = 7, 3, 1
    if args.from_log:
        return report(args, argv)
    log = learn(args, progress=lambda s: print(s, file=sys.stderr))
    best = min(log, key=lambda r: r["f"])
    print(json.dumps({"evaluations": len(log), "best_f": best["f"], "start_f": log[0]["f"],
                      "best_rates": best["rates"], "best_hard": best["hard"]}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
