"""Identify the lost membership functions of Lee, Kwon & Joh (2004) from the paper's own evidence.

Run: `python -m harness.experiments.identify_rule_base` (full, writes
docs/rule_base_identification.md and, with `--write NAME`, the chosen member as the packaged rule
base NAME), or `--quick` (a smoke run of seconds: two cases, short runs, one generation; it
proves the machinery, not the result).

Evidence (and nothing else): the 12 cases of Simulations B and C in scenarios/paper/. Generated
campaigns are out-of-sample results and never enter here.

Hard constraints per case (the text's stated outcomes):
  no collision and minimum distance >= 0.5 nm; the obstacle is met (it comes inside the 4 nm
  circle: "avoiding collision with the obstacle" in every case of Fig. 21); the first avoiding
  action is to starboard (harness.metrics.target_metrics: first heading change in the encounter
  window); the ship passes to the right: for a static obstacle (which Sim. B's ships meet off
  their track), head-on (Fig. 23) and overtaking (Fig. 30) the obstacle is on its port side at
  the closest approach; in the crossings (Figs. 24-29, ship starting on its track) the ship's
  largest excursion from its track after the obstacle comes inside the circle is to starboard; it regains its track (|cross-track| <= 0.5 nm at
  some step after the closest approach); the goal is reached.
Further constraints (soft): the surviving axis ticks of Figs. 23-30 (pairing in the module
  docstring of FIGURE_AXES): while the ship's X lies inside the figure's X range, its Y lies inside
  the figure's Y range widened by half a tick spacing.

Optimiser: scipy.optimize.differential_evolution. The objective is a simulation: non-smooth
  (membership kinks, discrete readings, thresholded constraints) and without gradients, over a
  bounded box with integer dimensions (Table 1 reading, phi convention, t-norm, v_rel reading);
  DE is derivative-free, bounded, supports integrality and evaluates a whole generation at once
  (`vectorized=True`), so each generation is ONE batch of the vectorised simulator (candidates x
  cases), every candidate with its own rule base (mvff.fuzzy.stack.RuleBaseStack).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import differential_evolution

from harness.atomic_files import write_text_atomic
from harness.metrics import target_metrics
from harness.trajectory_geometry import ca_circle_entry
from mvff.fuzzy import family
from mvff.fuzzy.stack import RuleBaseStack
from mvff.scenario import Scenario
from mvff.scenario_io import load_scenario
from mvff.sim import SimContext, simulate

ROOT = Path(__file__).resolve().parents[2]
PAPER_DIR = ROOT / "scenarios" / "paper"
CASES = ("paper-b-a", "paper-b-b", "paper-b-c", "paper-b-d", "paper-c-fig23", "paper-c-fig24", "paper-c-fig25",
         "paper-c-fig26", "paper-c-fig27", "paper-c-fig28", "paper-c-fig29", "paper-c-fig30")
# Cases whose obstacle must end up on the ship's port side at the closest approach.
PORT_AT_CPA = ("paper-b-a", "paper-b-b", "paper-b-c", "paper-b-d", "paper-c-fig23", "paper-c-fig30")
MIN_DIST_NM = 0.5
TRACK_REGAINED_NM = 0.5

# Axis ticks as the text keeps them: (X first, X last, Y first, Y last, Y tick spacing), paper
# frame (X = east, Y = north). Pairing: the extraction lists the two figures of a row
# interleaved, left column first (Fig. 23 | 25, 24 | 26, 27 | 29, 28 | 30); where a row's tick
# lists differ in count the pairing is unambiguous (23: 9-10.4 step 0.2; 25: 8.5-11.5 step 0.5;
# 28: 8-13 step 1; 30: 8.5-11 step 0.5), and the X lists follow the same order (23: 38-48,
# 25: 36-50, 24: 36-48, 26: 38-52, 27: 38-52, 29: 36-52, 28: 38-48, 30: 40-55). Fig. 30's X
# range 40-55 against Fig. 28's 38-48 also fits the physics: overtaking takes longest.
# Fig. 21's ticks are NOT used: its (c) and (d) Y ranges (9-16, 8-20) exclude the start
# (15, 25) that scenarios/paper reads for all four cases, so they contradict the scenario
# reading, not the rule base (reported in docs/rule_base_identification.md).
FIGURE_AXES = {
    "paper-c-fig23": (38, 48, 9.0, 10.4, 0.2), "paper-c-fig25": (36, 50, 8.5, 11.5, 0.5),
    "paper-c-fig24": (36, 48, 8.0, 12.0, 0.5), "paper-c-fig26": (38, 52, 8.0, 12.0, 0.5),
    "paper-c-fig27": (38, 52, 8.0, 12.5, 0.5), "paper-c-fig29": (36, 52, 8.0, 12.5, 0.5),
    "paper-c-fig28": (38, 48, 8.0, 13.0, 1.0), "paper-c-fig30": (40, 55, 8.5, 11.0, 0.5),
}
CONSTRAINTS = ("min_distance", "met", "first_starboard", "passes_right", "regains_track", "goal")
INVALID = 1e6


@dataclass(frozen=True)
class Setup:
    cases: tuple[Scenario, ...]
    maxiter: int
    popsize: int
    seed: int


def load_cases(quick: bool) -> tuple[Scenario, ...]:
    scenarios = tuple(load_scenario(PAPER_DIR / f"{c}.toml") for c in CASES)
    if quick:
        # Two moving cases cut to 40 min: enough to exercise every constraint's code path.
        return tuple(s.model_copy(update={"duration_min": 40.0}) for s in scenarios
                     if s.id in ("paper-c-fig23", "paper-c-fig30"))
    return scenarios


@dataclass(frozen=True)
class Outcome:
    """Per candidate (rows) and case (columns)."""

    min_dist_nm: np.ndarray
    violations: np.ndarray    # (P, cases, constraints) in [0, 1]
    tick_excess: np.ndarray   # (P, cases) in ticks outside the axes (0 when inside or no axes)
    first_turn: np.ndarray


def simulate_candidates(members, cases: tuple[Scenario, ...], ctx: SimContext) -> Outcome:
    """Every candidate on every case in one batch per duration (the 150 min and 480 min cases)."""
    p = len(members)
    stack = RuleBaseStack.of(members)
    out = {k: np.zeros((p, len(cases))) for k in ("d", "tick")}
    viol = np.zeros((p, len(cases), len(CONSTRAINTS)))
    turns = np.empty((p, len(cases)), dtype=object)
    for duration in sorted({c.duration_min for c in cases}):
        idx = [j for j, c in enumerate(cases) if c.duration_min == duration]
        scenarios = [cases[j] for c_ in range(p) for j in idx]
        rows = np.repeat(np.arange(p), len(idx))
        traj = simulate(scenarios, dataclasses.replace(ctx, rule_stack=stack, rule_rows=rows))
        tm = target_metrics(traj)
        d = tm["min_dist_nm"][:, 0]
        met = ca_circle_entry(traj)[0][:, 0]   # the paper's 4 nm circle, not the oracles' window
        turn = tm["first_turn"][:, 0]
        active = traj.active()
        cross = np.where(active, traj.cross_track_nm, np.nan)
        dist = np.where(active, traj.target_distance_nm()[:, 0], np.inf)
        i_cpa = np.argmin(dist, axis=1)
        t_index = np.arange(traj.t_min.size)[None, :]
        after_entry = np.isfinite(dist) & (np.cumsum(dist <= 4.0, axis=1) > 0)
        stbd = np.nanmax(np.where(after_entry, cross, np.nan), axis=1, initial=-np.inf)
        port = np.nanmax(np.where(after_entry, -cross, np.nan), axis=1, initial=-np.inf)
        rel_n = traj.target_north_nm[:, 0] - traj.own_north_nm
        rel_e = traj.target_east_nm[:, 0] - traj.own_east_nm
        bearing = np.degrees(np.arctan2(rel_e, rel_n)) - traj.own_heading_deg
        theta_cpa = (np.take_along_axis(bearing, i_cpa[:, None], axis=1)[:, 0] + 180.0) % 360.0 - 180.0
        back = np.nanmin(np.where(t_index >= i_cpa[:, None], np.abs(cross), np.nan), axis=1, initial=np.inf)
        for k, j in enumerate(idx):
            sel = slice(k, None, len(idx))
            case = cases[j]
            out["d"][:, j] = d[sel]
            turns[:, j] = turn[sel]
            viol[:, j, 0] = np.clip((MIN_DIST_NM - d[sel]) / MIN_DIST_NM, 0.0, 1.0)
            viol[:, j, 1] = ~met[sel]
            viol[:, j, 2] = met[sel] & (turn[sel] != "starboard")
            if case.id in PORT_AT_CPA:
                right = theta_cpa[sel] < 0.0
            else:
                right = stbd[sel] > np.maximum(port[sel], 0.0)
            viol[:, j, 3] = met[sel] & ~right
            viol[:, j, 4] = ~(back[sel] <= TRACK_REGAINED_NM)
            viol[:, j, 5] = ~traj.goal_reached[sel]
            if case.id in FIGURE_AXES:
                x0, x1, y0, y1, tick = FIGURE_AXES[case.id]
                east, north = traj.own_east_nm[sel], traj.own_north_nm[sel]
                inside_x = active[sel] & (east >= x0) & (east <= x1)
                excess = np.maximum(y0 - tick / 2 - north, north - y1 - tick / 2)
                out["tick"][:, j] = np.clip(np.where(inside_x, excess, 0.0), 0.0, None).max(axis=1) / tick
    return Outcome(out["d"], viol, out["tick"], turns)


def score(outcome: Outcome, implausible: np.ndarray) -> np.ndarray:
    """Lexicographic in effect: hard violations, then the plausibility prior, then ticks, then the
    worst passing distance."""
    hard = outcome.violations.sum(axis=(1, 2))
    ticks = outcome.tick_excess.sum(axis=1)
    margin = np.clip(outcome.min_dist_nm.min(axis=1), 0.0, 1.5) / 1.5
    return 100.0 * hard + 50.0 * implausible + 5.0 * np.minimum(ticks, 9.0) + (1.0 - margin)


class Objective:
    """Vectorised objective for differential_evolution; logs every evaluated candidate."""

    def __init__(self, setup: Setup, ctx: SimContext):
        self.setup, self.ctx = setup, ctx
        self.log: list[dict] = []
        self.evaluations = 0
        self.simulated = 0

    def __call__(self, x: np.ndarray) -> np.ndarray:
        xs = np.atleast_2d(x.T) if x.ndim == 2 else x[None, :]
        f = np.full(len(xs), INVALID)
        members, valid = [], []
        for i, row in enumerate(xs):
            try:
                members.append(family.decode(row))
                valid.append(i)
            except ValueError:
                pass
        self.evaluations += len(xs)
        if members:
            outcome = simulate_candidates(members, self.setup.cases, self.ctx)
            self.simulated += len(members) * len(self.setup.cases)
            f[valid] = score(outcome, np.array([not prior_ok(m) for m in members], dtype=float))
            for k, i in enumerate(valid):
                self.log.append({"x": xs[i].tolist(), "f": float(f[i]),
                                 "violations": outcome.violations[k].tolist(),
                                 "tick_excess": outcome.tick_excess[k].tolist(),
                                 "min_dist_nm": outcome.min_dist_nm[k].tolist(),
                                 "first_turn": [str(t) for t in outcome.first_turn[k]]})
        return f if x.ndim == 2 else f[0]


def initial_population(n: int, rng: np.random.Generator) -> np.ndarray:
    """The Ruspini reconstruction plus uniform draws inside the bounds (integers rounded)."""
    lo, hi = family.BOUNDS[:, 0], family.BOUNDS[:, 1]
    pop = lo + rng.uniform(size=(n, lo.size)) * (hi - lo)
    pop[:, family.INTEGRALITY] = np.round(pop[:, family.INTEGRALITY])
    pop[0] = family.ruspini_vector()
    return pop


def population_from_log(log: list[dict], n: int) -> np.ndarray:
    """A restart population: a third the best members of a previous run, a third the best that
    the plausibility prior accepts, a third the best of those that meet the constraint the best
    members violate most often (so recombination can join them)."""
    ranked = sorted(log, key=lambda r: r["f"])
    best = ranked[: n // 3]
    worst_j = int(np.argmax(np.sum([np.asarray(r["violations"]).reshape(-1) > 0 for r in best], axis=0)))
    plausible = [r for r in ranked if r not in best and prior_ok(r["x"])][: n // 3]
    meeting = [r for r in ranked if np.asarray(r["violations"]).reshape(-1)[worst_j] == 0
               and r not in best and r not in plausible]
    chosen = best + plausible + meeting[: n - len(best) - len(plausible)]
    chosen += ranked[len(best): len(best) + n - len(chosen)]
    return np.array([r["x"] for r in chosen[:n]])


def identify(setup: Setup, ctx: SimContext, progress=print, init: np.ndarray | None = None
             ) -> tuple[Objective, object, float]:
    objective = Objective(setup, ctx)
    rng = np.random.default_rng(setup.seed)
    n_pop = max(5, setup.popsize) if init is None else len(init)
    start = time.perf_counter()

    def report(intermediate_result):
        progress(f"  generation: best f = {intermediate_result.fun:.3f}, evaluations = {objective.evaluations}, "
                 f"{time.perf_counter() - start:.0f} s")

    result = differential_evolution(
        objective, bounds=family.BOUNDS, integrality=family.INTEGRALITY, maxiter=setup.maxiter,
        init=initial_population(n_pop, rng) if init is None else init, seed=setup.seed, vectorized=True, updating="deferred",
        polish=False, tol=0.0, atol=0.0, mutation=(0.5, 1.0), recombination=0.7, callback=report)
    return objective, result, time.perf_counter() - start


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="smoke run: 2 cases of 40 min, 1 generation of 6")
    parser.add_argument("--maxiter", type=int, default=25)
    parser.add_argument("--popsize", type=int, default=48, help="candidates per generation (one batch)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--log", type=Path, help="write every evaluated candidate as JSON lines here")
    parser.add_argument("--write", metavar="NAME", help="write the chosen member as packaged rule base NAME")
    parser.add_argument("--report", type=Path, help="write the markdown report here "
                        "(docs/rule_base_identification.md for the full run)")
    parser.add_argument("--from-log", type=Path, nargs="+",
                        help="report on previous runs' --log files (joined) instead of optimising")
    parser.add_argument("--restart-from", type=Path, help="start from the best members of a previous --log")
    args = parser.parse_args(argv)
    setup = Setup(load_cases(args.quick), 1 if args.quick else args.maxiter, 6 if args.quick else args.popsize,
                  args.seed)
    ctx = SimContext.default()
    if args.from_log:
        objective = Objective(setup, ctx)
        wall = 0.0
        runs = []
        for path in args.from_log:
            meta = json.loads(path.with_suffix(".meta.json").read_text())
            runs.append(meta)
            objective.log += [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
            objective.evaluations += meta["evaluations"]
            objective.simulated += meta["simulated"]
            wall += meta["wall_s"]
    else:
        init = None
        if args.restart_from:
            previous = [json.loads(line) for line in args.restart_from.read_text().splitlines() if line.strip()]
            init = population_from_log(previous, setup.popsize)
        objective, result, wall = identify(setup, ctx, progress=lambda s: print(s, file=sys.stderr), init=init)
        runs = [{"evaluations": objective.evaluations, "simulated": objective.simulated, "wall_s": wall,
                 "maxiter": setup.maxiter, "popsize": setup.popsize, "seed": setup.seed,
                 "restart_from": str(args.restart_from.name) if args.restart_from else None}]
    summary = summarise(objective, setup, wall)
    summary["runs"] = runs
    print(json.dumps(summary["headline"], indent=2))
    if args.log and not args.from_log:
        write_text_atomic(args.log, "\n".join(json.dumps(r) for r in objective.log) + "\n")
        args.log.with_suffix(".meta.json").write_text(json.dumps(
            {"evaluations": objective.evaluations, "simulated": objective.simulated, "wall_s": wall,
             "maxiter": setup.maxiter, "popsize": setup.popsize, "seed": setup.seed}))
    if args.report:
        text = report_markdown(summary, setup, argv if argv is not None else sys.argv[1:], ctx)
        write_text_atomic(args.report, text)
    if args.write and summary["chosen"] is not None:
        rb = family.decode(np.array(summary["chosen"]["x"]), name=args.write)
        directory = ROOT / "mvff" / "data" / "rule_bases" / args.write
        family.write_rule_base(rb, directory, f"python -m harness.experiments.identify_rule_base (seed {args.seed})\n"
                               "A member of the family in mvff/fuzzy/family.py identified against the 12 paper cases;\n"
                               "see docs/rule_base_identification.md.")
        print(f"wrote {directory.relative_to(ROOT)}", file=sys.stderr)
    return 0


SIDE_ABEAM_DEG = 30.0   # LS / RS cores centred within 90 +- this


def prior_ok(x_or_member) -> bool:
    """The plausibility prior of Section 4 beyond ordering and symmetry (built into the family):
    "the front half is divided more precisely than the rear half" read as (i) the Side terms lie
    abeam (LS/RS core centres within 90 +- 30 deg) and (ii) the front terms LF, F, RF are on average
    narrower (support width) than the back terms LB, RB."""
    member = x_or_member if hasattr(x_or_member, "collision") else family.decode(np.asarray(x_or_member))
    theta = member.collision.inputs[2].array
    mids = theta[:, 1:3].mean(axis=1)
    width = theta[:, 3] - theta[:, 0]
    abeam = abs(abs(mids[1]) - 90.0) <= SIDE_ABEAM_DEG and abs(mids[5] - 90.0) <= SIDE_ABEAM_DEG
    return bool(abeam and width[2:5].mean() < width[[0, 6]].mean())


def summarise(objective: Objective, setup: Setup, wall_s: float) -> dict:
    log = objective.log
    cases = [c.id for c in setup.cases]
    hard = np.array([np.sum(r["violations"]) for r in log]) if log else np.zeros(0)
    feasible = [r for r, h in zip(log, hard) if h == 0]
    # Choice: the lowest objective among the members the prior finds plausible (else among all).
    pool = feasible or log
    plausible = [r for r in pool if prior_ok(r["x"])]
    chosen = min(plausible or pool, key=lambda r: r["f"]) if pool else None
    headline = {
        "cases": len(cases), "evaluations": objective.evaluations, "valid_candidates": len(log),
        "case_simulations": objective.simulated, "wall_s": round(wall_s, 1),
        "feasible": len(feasible), "best_f": chosen["f"] if chosen else None,
    }
    return {"headline": headline, "feasible": feasible, "chosen": chosen, "cases": cases, "log": log,
            "chosen_plausible": bool(plausible)}


def _pairs(cases: list[str]) -> list[tuple[str, str]]:
    return [(c, k) for c in cases for k in CONSTRAINTS]


def conflicts(log: list[dict], cases: list[str]) -> tuple[list, list]:
    """Over the evaluated members: constraints no member met, and pairs of otherwise satisfiable
    constraints no member met together (an empirical conflict set, not a proof)."""
    if not log:
        return [], []
    ok = np.array([[v == 0 for v in np.asarray(r["violations"]).reshape(-1)] for r in log])
    pairs = _pairs(cases)
    never = [pairs[j] for j in range(len(pairs)) if not ok[:, j].any()]
    joint = []
    sat = [j for j in range(len(pairs)) if ok[:, j].any()]
    for a_i, a in enumerate(sat):
        for b in sat[a_i + 1:]:
            if not (ok[:, a] & ok[:, b]).any():
                joint.append((pairs[a], pairs[b]))
    return never, joint


def _member_table(rb) -> list[str]:
    lines = ["| variable | terms: trapezoid (a, b, c, d) | max. terms firing at once |", "|---|---|---|"]
    for part in rb.collision.inputs + (rb.track_d,):
        terms = "; ".join(f"{t} ({', '.join(f'{v:.3g}' for v in tr)})" for t, tr in zip(part.terms, part.trapezoids))
        lines.append(f"| {part.name} [{part.units}] | {terms} | {part.max_firing} |")
    theta = rb.collision.inputs[2].array
    mids = theta[:, 1:3].mean(axis=1)
    front = np.abs(mids) < 90.0
    width = theta[:, 3] - theta[:, 0]
    lines.append(f"| prior: front half finer | theta: {int(front.sum())} term cores centred in the front half "
                 f"(|theta| < 90 deg), {int((~front).sum())} in the rear; mean support width front "
                 f"{width[front].mean():.0f} deg, rear {width[~front].mean():.0f} deg | |")
    lines.append(f"| reading | rows {' x '.join(rb.table1_rows)}, columns {' x '.join(rb.table1_columns)}, theta "
                 f"{rb.table1_theta_order.value}, phi {rb.table1_phi_order.value}; phi "
                 f"{'from' if rb.phi_from else 'toward'}; t-norm {rb.collision.t_norm.value}; v_rel "
                 f"{rb.v_rel_reading.value} | |")
    return lines


def _case_table(entry: dict, cases: list[str]) -> list[str]:
    lines = ["| case | min dist (nm) | first turn | violated | outside the figure's axes (ticks) |",
             "|---|---|---|---|---|"]
    for j, case in enumerate(cases):
        viol = [k for k, v in zip(CONSTRAINTS, entry["violations"][j]) if v > 0]
        lines.append(f"| {case} | {entry['min_dist_nm'][j]:.3f} | {entry['first_turn'][j]} | "
                     f"{', '.join(viol) or '-'} | {entry['tick_excess'][j]:.2f} |")
    return lines


def report_markdown(summary: dict, setup: Setup, argv: list[str], ctx: SimContext) -> str:
    cases, log = summary["cases"], summary["log"]
    lines = _intro_and_cost(summary, argv)
    ruspini = next((r for r in log if np.allclose(r["x"], family.ruspini_vector())), None)
    feasible = summary["feasible"]
    lines += _feasible_section(feasible, log, cases)
    chosen = summary["chosen"]
    if chosen is not None and not feasible:
        lines += _conflict_section(chosen, log, cases)
    if chosen is not None:
        lines += _chosen_section(summary, chosen, cases)
    if ruspini is not None:
        lines += ["## The first reconstruction (Ruspini) under the same checks", "", *_case_table(ruspini, cases), ""]
    lines += _EVIDENCE_NOTES
    return "\n".join(lines) + "\n"


def _intro_and_cost(summary: dict, argv: list[str]) -> list[str]:
    h = summary["headline"]
    # File names only: the report is committed and must not carry this machine's paths.
    shown = " ".join(Path(a).name if "/" in a else a for a in argv)
    return ["# Identifying the lost membership functions (issue 9)", "",
             "Reproduce (each run's candidates are kept as JSON lines with `--log`):", "",
             "```",
             "python -m harness.experiments.identify_rule_base --maxiter 20 --popsize 40 --seed 0 --log run1.jsonl",
             "python -m harness.experiments.identify_rule_base --maxiter 10 --popsize 36 --seed 1 "
             "--restart-from run1.jsonl --log run2.jsonl",
             "python -m harness.experiments.identify_rule_base --from-log run1.jsonl run2.jsonl --write identified "
             "--report docs/rule_base_identification.md",
             "```", "",
             f"This report: `python -m harness.experiments.identify_rule_base {shown}`. `--quick` is the "
             "seconds-long smoke run the test suite uses.", "",
             "Method, constraints, figure-axis pairing and the optimiser's justification: the docstring of "
             "`harness/experiments/identify_rule_base.py`; the family: `mvff/fuzzy/family.py`.", "",
             "## Cost", "",
             f"- {h['evaluations']} candidate evaluations ({h['valid_candidates']} valid members simulated; the rest "
             f"rejected as unordered before simulation), {h['case_simulations']} case simulations, "
             "one simulator batch per generation and duration;",
             *[f"- run {k + 1}: {r['popsize']} candidates per generation x {r['maxiter']} generations (+ the initial "
               f"population), seed {r['seed']}" + (", restarted from the best members of the previous run's log"
                                                  if r.get("restart_from") else ", initial population: the "
                                                  "`ruspini` member + uniform draws") +
               f": {r['evaluations']} evaluations, {r['wall_s']:.0f} s" for k, r in enumerate(summary.get("runs", []))],
             f"- wall time {h['wall_s']:.0f} s on a shared 2-core machine.", ""]


def _spread_table(xs: np.ndarray) -> list[str]:
    """Min .. max of each continuous parameter over the members xs, with its bounds."""
    lines = ["| parameter | min | max | bounds |", "|---|---|---|---|"]
    for k, p in enumerate(family.PARAMS):
        if not p.integer:
            lines.append(f"| {p.name} | {xs[:, k].min():.3g} | {xs[:, k].max():.3g} | {p.lo:g} .. {p.hi:g} |")
    return lines


def _feasible_section(feasible: list, log: list, cases: list[str]) -> list[str]:
    lines = ["## Feasible set", ""]
    if feasible:
        xs = np.array([r["x"] for r in feasible])
        discrete = sorted({tuple(int(round(v)) for v in x[family.INTEGRALITY]) for x in xs})
        lines += [f"{len(feasible)} of {len(log)} evaluated members satisfy every hard constraint of all "
                  f"{len(cases)} cases. Discrete choices among them (reading, phi_from, product, closing): "
                  f"{discrete}. Spread of the continuous parameters over the feasible members (min .. max):", "",
                  *_spread_table(xs)]
        lines.append("")
    else:
        never, joint = conflicts(log, cases)
        lines += [f"No evaluated member satisfies every hard constraint of all {len(cases)} cases.", "",
                  "Constraints that no evaluated member satisfies: "
                  + (", ".join(f"{c} {k}" for c, k in never) or "none") + ".", "",
                  "Pairs of (individually satisfiable) constraints no evaluated member satisfies together: "
                  + (", ".join(f"({a[0]} {a[1]}, {b[0]} {b[1]})" for a, b in joint[:30]) or "none")
                  + (f" ... ({len(joint)} pairs)" if len(joint) > 30 else "") + ".", ""]
    return lines


def _conflict_section(chosen: dict, log: list, cases: list[str]) -> list[str]:
    """The constraints the chosen (infeasible) member violates, and the set without them."""
    pairs = _pairs(cases)
    flat = np.asarray(chosen["violations"]).reshape(-1)
    lines = ["## The smallest conflicting constraint set found", ""]
    for j in np.flatnonzero(flat > 0):
        meeting = [r for r in log if np.asarray(r["violations"]).reshape(-1)[j] == 0]
        lines.append(f"- **{pairs[j][0]} {pairs[j][1]}** is violated by the chosen member; "
                     f"{len(meeting)} of {len(log)} evaluated members meet it, none together with all the "
                     "other constraints.")
        if meeting:
            best = min(meeting, key=lambda r: np.sum(r["violations"]))
            others = [f"{pairs[k][0]} {pairs[k][1]} ({np.asarray(best['violations']).reshape(-1)[k]:.2f})"
                      for k in np.flatnonzero(np.asarray(best["violations"]).reshape(-1) > 0)]
            lines.append(f"  The member meeting it with the fewest other violations violates: {', '.join(others)}; "
                         f"its minimum distances (nm): "
                         + ", ".join(f"{c} {d:.2f}" for c, d in zip(cases, best["min_dist_nm"])) + ".")
    relaxed = [r for r in log if not np.any((np.asarray(r["violations"]).reshape(-1) > 0) & (flat == 0))]
    xs = np.array([r["x"] for r in relaxed])
    discrete = sorted({tuple(int(round(v)) for v in x[family.INTEGRALITY]) for x in xs})
    lines += ["", f"**Feasible set without that constraint:** {len(relaxed)} of {len(log)} evaluated members meet "
              f"every other hard constraint ({sum(prior_ok(r['x']) for r in relaxed)} of them also the "
              f"plausibility prior). Their discrete choices (reading index into family.READINGS, phi_from, "
              f"product, closing): {discrete}; their minimum passing distance over the 12 cases ranges "
              f"{min(min(r['min_dist_nm']) for r in relaxed):.2f} .. {max(min(r['min_dist_nm']) for r in relaxed):.2f} nm. "
              "Spread of the continuous parameters (min .. max over these members):", "",
              *_spread_table(xs)]
    lines.append("")
    return lines


def _chosen_section(summary: dict, chosen: dict, cases: list[str]) -> list[str]:
    feasible = summary["feasible"]
    rb = family.decode(np.array(chosen["x"]), name="chosen")
    lines = ["## Chosen member", "",
              ("Among the " + ("feasible members" if feasible else "evaluated members (none is feasible)")
               + (", those the plausibility prior accepts (`prior_ok`: Side terms abeam, front terms narrower "
                  "than the back terms)" if summary["chosen_plausible"] else
                  " (none passes the plausibility prior)")
               + ": the one with the lowest objective (fewest hard violations, then fewest tick-axis "
                 "excursions, then the largest worst-case passing distance)."), "",
              *_member_table(rb), "", *_case_table(chosen, cases), ""]
    return lines


_EVIDENCE_NOTES = ["## Notes on the evidence", "",
              "- Figure axes. The tick lists of Figs. 23-30 are paired with the figures as in FIGURE_AXES "
              "(module docstring) and enter as a soft constraint: the ship's Y while its X is inside the "
              "figure's X range must lie inside the Y range widened by half a tick. The column shows how far "
              "a member leaves it, in ticks.",
              "- Fig. 21's ticks are not used, and they say something about the scenarios rather than the rule "
              "base: panels (c) and (d) have Y ranges 9-16 and 8-20 nm, which cannot hold a ship starting at "
              "(15, 25), the start scenarios/paper reads for all four cases of Sim. B (section 7 of "
              "docs/reconstruction.md). The text's garbled list of ship locations ((15, 25), (20, 11), (35, 10) "
              "for four cases) may have given other starts for (c) and (d); that reading is left to the "
              "scenario files and was not changed here.",
              "- Sim. B (b). The ship escapes south from (15, 25) (escape mode: perpendicular to the track, "
              "independent of the memberships) and returns to the track; the obstacle at (22, 16) lies 6 nm "
              "north of the track, so meeting it needs a track-keeping d partition under which the ship heads "
              "for the next waypoint while still far off the track. Members that do this break the static and "
              "head-on cases (above).",
              "- Only the 12 paper cases drove the identification; generated campaigns were run afterwards, "
              "for the README, and never fed back.", ""]


if __name__ == "__main__":
    raise SystemExit(main())
