"""Which reading of Table 1 behaves like the paper's Figs. 21 and 23-30?

Table 1 prints 10 rows x 21 columns without saying which premise indexes what. 10 = 2 x 5
(d_obs x phi) and 21 = 3 x 7 (v_rel x theta); each may be nested either way, and the term
order of theta and phi may run left-to-right (as the text lists them) or mirrored. This script
simulates the paper's static and moving-obstacle cases under each of the 32 readings (and both readings of phi: the direction the obstacle comes
from, or moves toward) and prints
how each behaves: the cases without collision, with at least 0.5 nm passing distance, and with
a starboard first turn. Run: `python -m harness.experiments.table1_convention`.
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np

from harness.trajectory_geometry import ca_circle_entry
from harness.resources import paper_scenarios_dir
from mvff.fuzzy.rulebase import read_table1, table1_to_rules
from mvff.fuzzy.sugeno import SugenoController
from mvff.scenario_io import load_scenario
from mvff.sim import SimContext, simulate



def readings():
    for phi_from, rows, cols, flip_theta, flip_phi in itertools.product(
            (True, False), (("d_obs", "phi"), ("phi", "d_obs")), (("v_rel", "theta"), ("theta", "v_rel")),
            (False, True), (False, True)):
        yield phi_from, rows, cols, flip_theta, flip_phi


def context_for(base: SimContext, phi_from, rows, cols, flip_theta, flip_phi, table: np.ndarray) -> SimContext:
    parts = base.rules.collision.inputs
    terms = {p.name: p.terms for p in parts}
    if flip_theta:
        terms["theta"] = terms["theta"][::-1]
    if flip_phi:
        terms["phi"] = terms["phi"][::-1]
    consequents = table1_to_rules(table, rows, cols, terms)
    # Re-index to the partitions' own term order (a flipped reading maps printed index k to term K-1-k).
    if flip_theta:
        consequents = consequents[:, :, ::-1, :]
    if flip_phi:
        consequents = consequents[:, :, :, ::-1]
    collision = SugenoController(parts, np.ascontiguousarray(consequents), base.rules.collision.t_norm)
    return SimContext(rules=dataclasses.replace(base.rules, collision=collision, phi_from=phi_from))


def evaluate(ctx: SimContext, scenarios) -> list[tuple[str, float, str]]:
    traj = simulate(scenarios, ctx)
    dist = np.where(traj.active()[:, None, :], traj.target_distance_nm(), np.nan)
    # The navigator's own reaction from its circle entry (what the reading of Table 1 decides),
    # not the harness's judging window.
    entered, entry = ca_circle_entry(traj)
    results = []
    for i, s in enumerate(scenarios):
        d = dist[i, 0]
        turn = "none"
        if entered[i, 0]:
            k0 = int(entry[i, 0])
            change = (traj.own_heading_deg[i, k0:] - traj.own_heading_deg[i, k0] + 180.0) % 360.0 - 180.0
            big = np.flatnonzero(np.abs(change) > 5.0)
            if big.size:
                turn = "starboard" if change[big[0]] > 0 else "port"
        results.append((s.id, float(np.nanmin(d)), turn))
    return results


def main() -> None:
    base = SimContext.default()
    table = read_table1()
    table = np.where(table == 45.5, 45.0, table)
    paper_dir = paper_scenarios_dir()
    files = sorted(paper_dir.glob("paper-b-*.toml")) + sorted(paper_dir.glob("paper-c-*.toml"))
    scenarios = [load_scenario(f) for f in files]
    print(f"{'phi':>6} {'rows':>12} {'columns':>13} {'theta':>7} {'phi':>7} | ok>=0.5nm starboard worst_nm | per case min distance (nm) and first turn")
    for phi_from, rows, cols, ft, fp in readings():
        res = evaluate(context_for(base, phi_from, rows, cols, ft, fp, table), scenarios)
        moving = [r for r in res if r[0].startswith("paper-c")]
        ok = sum(r[1] >= 0.5 for r in res)
        stbd = sum(r[2] == "starboard" for r in moving)
        worst = min(r[1] for r in res)
        cases = " ".join(f"{r[1]:.2f}{r[2][0]}" for r in res)
        print(f"{'from' if phi_from else 'toward':>6} {'x'.join(rows):>12} {'x'.join(cols):>13} {'mirror' if ft else 'L->R':>7} {'mirror' if fp else 'L->R':>7} |"
              f" {ok:>2}/{len(res)} {stbd:>5}/{len(moving)} {worst:8.2f} | {cases}")


if __name__ == "__main__":
    main()
