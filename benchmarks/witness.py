"""The cost of the witness search (harness.witness), beside what it is compared with, in one run.

- One encounter's search: the first encounter of each kind of the ci campaign, searched alone
  (`search_witnesses([scenario])`), beside the same encounter run once by mvff through the
  pipeline (`evaluate_batch`), so the ratio says how many "runs" a witness costs.
- Labelling the ci campaign's failures: the mvff ci campaign in-process (`run_campaign`,
  workers = 1, nothing stored) and then the labelling of its failed runs (`label_failures`, each
  encounter searched once), timed one after the other.
- The same labelling by 1 and by 2 workers, in turn (`--rounds` times), wall seconds (the
  workers' CPU is not this process's), and whether the labels are identical.

CPU seconds of this process (time.process_time), which other processes' load affects less than
wall time; wall seconds beside them. The machine is shared: compare the ratios, not the seconds.

    python -m benchmarks --only witness [--quick]
"""

from __future__ import annotations

import time
from benchmarks.config import WitnessBenchConfig
from benchmarks.results import Section


def _timed(fn):
    c0, w0 = time.process_time(), time.perf_counter()
    out = fn()
    return out, time.process_time() - c0, time.perf_counter() - w0


def run_witness(cfg: WitnessBenchConfig) -> Section:
    from harness.campaign import CampaignConfig, run_campaign
    from harness.campaign.generate import encounter_kind, generate_scenarios
    from harness.pipeline import HarnessContext, evaluate_batch
    from harness.witness import search_witnesses
    from harness.witness.label import WitnessMode, campaign_runs_to_label, label_failures

    ctx = HarnessContext.default()
    config = CampaignConfig(profile="ci", count=cfg.count, navigators=("mvff",), workers=1)
    encounters = config.encounters()
    lines = ["One encounter's search (the first encounter of each kind), beside one mvff run of it:", "",
             "| encounter | result | candidates | search CPU s | one run CPU s | search / run |",
             "|---|---|---:|---:|---:|---:|"]
    facts: dict[str, float] = {}
    for k in range(min(len(config.kinds), cfg.count)):
        kind = encounter_kind(k, config.kinds)
        scenario = generate_scenarios([encounters[k]], "mvff")[0]
        _, run_cpu, _ = _timed(lambda: evaluate_batch([scenario], ctx))
        (res,), cpu, _ = _timed(lambda: search_witnesses([scenario], ctx))
        lines.append(f"| {kind} | {res.label} | {res.n_candidates} | {cpu:.2f} | {run_cpu:.2f} | {cpu / run_cpu:.0f}x |")
        facts[f"one.{kind}.cpu_s"] = cpu
    result, camp_cpu, camp_wall = _timed(lambda: run_campaign(config))
    runs = campaign_runs_to_label(config, result, WitnessMode.FAILURES)
    labels, lab_cpu, lab_wall = _timed(lambda: label_failures(runs, ctx))
    n_av = sum(lab.witness.found for lab in labels)
    n_cand = sum({id(lab.witness): lab.witness.n_candidates for lab in labels}.values())
    lines += ["", f"Labelling the failures of the mvff campaign of {cfg.count} encounters ({len(runs)} failed, "
              f"{n_av} avoidable; {n_cand} candidate runs):", "",
              "| step | CPU s | wall s | CPU / campaign |", "|---|---:|---:|---:|",
              f"| campaign (generate, simulate, judge) | {camp_cpu:.1f} | {camp_wall:.1f} | 1.00x |",
              f"| label its failures | {lab_cpu:.1f} | {lab_wall:.1f} | {lab_cpu / camp_cpu:.2f}x |",
              "", f"{n_cand / lab_cpu:.0f} candidate runs per CPU second (each with its share of one "
              "counterfactual run per encounter).", ""]
    facts.update({"campaign.cpu_s": camp_cpu, "label.cpu_s": lab_cpu, "label.ratio": lab_cpu / camp_cpu})
    walls: dict[int, list[float]] = {1: [], 2: []}
    same = True
    for _ in range(cfg.rounds):
        for w in (2, 1):
            other, _, wall = _timed(lambda: label_failures(runs, ctx, workers=w))
            walls[w].append(wall)
            same = same and [lab.witness.to_dict() for lab in other] == [lab.witness.to_dict() for lab in labels]
    best = {w: min(v) for w, v in walls.items()}
    lines += [f"The same labelling by 1 and 2 workers, in turn, {cfg.rounds} round(s), best wall s: 1 worker "
              f"{best[1]:.1f}, 2 workers {best[2]:.1f} ({best[1] / best[2]:.2f}x); labels identical: "
              f"{'yes' if same else 'NO'}.", ""]
    facts.update({"label.wall_s.workers1": best[1], "label.wall_s.workers2": best[2], "label.workers_identical": float(same)})
    return Section(name="witness", details=tuple(lines), facts=facts)
