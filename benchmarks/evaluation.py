"""The cost of judging: one evaluation per block against analysing per consumer, and the CPU time
of a campaign.

Rows, each measured side by side in this run:

- judging one simulated batch (generated encounters for MVFF, with their counterfactual runs):
  the oracles and the metrics each analysing the batch on their own (`evaluate_all` then
  `compute_metrics`, which is what `harness.pipeline.judge` did before the shared Evaluation)
  against `judge` (one `harness.oracles.evaluation.Evaluation` per block for both). The two
  are checked to give the same verdicts and metrics before they are timed. CPU seconds, best
  of `repeats`, alternating the two.
- the CPU time (user + system of the campaign process and of any worker it waited for) of one
  `harness.campaign` campaign of `campaign_encounters` encounters with 1 worker, stored under a
  temporary directory, in a fresh child process (`benchmarks/cpu_child.py`, which imports
  nothing but the harness). With `--ref-tree DIR` (another checkout, such as a git worktree of
  main's commit) the same campaign also runs on that checkout's code, alternating with this
  one's, so the two CPU times are taken under the same load.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from benchmarks.results import Engine, Measure, Row, Section

THIS_TREE = Path(__file__).resolve().parents[1]
CHILD = Path(__file__).resolve().with_name("cpu_child.py")
SECTION = "evaluation: judging and campaign CPU"


@dataclass(frozen=True)
class EvaluationBenchConfig:
    batch_encounters: int = 500          # one campaign work unit (harness.campaign.DEFAULT_BATCH_SIZE)
    repeats: int = 3
    campaign_encounters: int = 1_000     # the brief (issue 13): a 1,000-encounter campaign
    campaign_repeats: int = 2
    navigators: tuple[str, ...] = ("mvff",)   # as benchmarks.config.CampaignConfig: encounters = runs
    ref_tree: Path | None = None         # another checkout to time side by side (--ref-tree)

    @staticmethod
    def quick(ref_tree: Path | None = None) -> "EvaluationBenchConfig":
        return EvaluationBenchConfig(batch_encounters=21, repeats=1, campaign_encounters=14, campaign_repeats=1,
                                     ref_tree=ref_tree)


def _judge_rows(cfg: EvaluationBenchConfig) -> tuple[list[Row], dict[str, float]]:
    import numpy as np

    from harness.campaign.generate import generate_encounters, generate_scenarios
    from harness.metrics import compute_metrics
    from harness.oracles import evaluate_all
    from harness.pipeline import HarnessContext, classify_targets, judge, simulate_with_counterfactual
    from mvff.scenario import NavigatorKind

    ctx = HarnessContext.default()
    scenarios = generate_scenarios(generate_encounters(cfg.batch_encounters, 0), NavigatorKind.MVFF)
    traj, cf = simulate_with_counterfactual(scenarios, ctx.sim)

    def separately():
        types = np.where(traj.target_present, classify_targets(traj, ctx.classification), "no-risk")
        return (evaluate_all(traj, types, ctx.oracles, counterfactual=cf),
                compute_metrics(traj, types, ctx.oracles, counterfactual=cf))

    def shared():
        result = judge(traj, ctx, cf)
        return result.oracle_results, result.metrics

    (res_a, met_a), (res_b, met_b) = separately(), shared()
    same = ([[r.to_dict() for r in rs] for rs in res_a] == [[r.to_dict() for r in rs] for rs in res_b]
            and all(np.array_equal(met_a.per_target[k], met_b.per_target[k], equal_nan=met_a.per_target[k].dtype.kind == "f")
                    for k in met_a.per_target))
    if not same:
        raise RuntimeError("judge and the separate oracles and metrics disagree")
    best = {"separate": float("inf"), "shared": float("inf")}
    for _ in range(cfg.repeats):
        for name, fn in (("separate", separately), ("shared", shared)):
            start = time.process_time()
            fn()
            best[name] = min(best[name], time.process_time() - start)
    n = traj.n_scenarios
    ratio = best["separate"] / best["shared"]
    rows = [
        Row("judge a batch: oracles and metrics analysing separately", n, "runs judged per CPU s",
            {Engine.MVFF: Measure(n / best["separate"], n)}, f"{best['separate']:.2f} CPU s"),
        Row("judge a batch: one Evaluation per block (harness.pipeline.judge)", n, "runs judged per CPU s",
            {Engine.MVFF: Measure(n / best["shared"], n)},
            f"{best['shared']:.2f} CPU s; {ratio:.2f}× the rate of analysing separately"),
    ]
    return rows, {"evaluation.judge.separate_cpu_s": best["separate"], "evaluation.judge.shared_cpu_s": best["shared"]}


def campaign_cpu(tree: Path, encounters: int, navigators: tuple[str, ...]) -> dict[str, float]:
    """One campaign on the harness of `tree` in a fresh process: {runs, wall_s, cpu_s}."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(tree)] + [p for p in sys.path if p])
    with tempfile.TemporaryDirectory(prefix="mvff-bench-cpu-") as out_dir:
        proc = subprocess.run([sys.executable, str(CHILD), str(encounters), "1", out_dir, ",".join(navigators)],
                              capture_output=True, text=True, env=env, check=False, cwd=out_dir)
    if proc.returncode != 0:
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-1:] or ["no output"]
        raise RuntimeError(f"campaign child exited with {proc.returncode}: {tail[0]}")
    data = json.loads(proc.stdout.strip().splitlines()[-1])
    if Path(data.pop("tree")).resolve() != tree.resolve():
        raise RuntimeError(f"the campaign child imported the harness of another tree than {tree.name}")
    return data


def _campaign_rows(cfg: EvaluationBenchConfig) -> tuple[list[Row], dict[str, float]]:
    trees = {"this checkout": THIS_TREE}
    if cfg.ref_tree is not None:
        trees["reference checkout (--ref-tree)"] = Path(cfg.ref_tree)
    best: dict[str, dict[str, float]] = {}
    for _ in range(cfg.campaign_repeats):
        for label, tree in trees.items():
            run = campaign_cpu(tree, cfg.campaign_encounters, cfg.navigators)
            if label not in best or run["cpu_s"] < best[label]["cpu_s"]:
                best[label] = run
    this = best["this checkout"]
    rows = []
    for label, run in best.items():
        note = f"{run['runs']:,} runs ({', '.join(cfg.navigators)}), {run['wall_s']:.1f} s wall, best of {cfg.campaign_repeats}"
        if label != "this checkout":
            note += f"; this checkout takes {this['cpu_s'] / run['cpu_s']:.3f}× its CPU time"
        rows.append(Row(f"campaign CPU time, 1 worker: {label}", cfg.campaign_encounters, "CPU s",
                        {Engine.MVFF: Measure(run["cpu_s"], int(run["runs"]))}, note))
    facts = {f"evaluation.campaign_cpu_s.{label}": run["cpu_s"] for label, run in best.items()}
    return rows, facts


def run_evaluation(cfg: EvaluationBenchConfig) -> Section:
    if cfg.ref_tree is not None and not (Path(cfg.ref_tree) / "harness" / "campaign").is_dir():
        return Section(SECTION, available=False,
                       reason=f"--ref-tree {cfg.ref_tree}: expected a checkout with harness/campaign/")
    try:
        judge_rows, judge_facts = _judge_rows(cfg)
        campaign_rows, campaign_facts = _campaign_rows(cfg)
    except RuntimeError as exc:
        return Section(SECTION, available=False, reason=str(exc))
    return Section(SECTION, tuple(judge_rows + campaign_rows), (), {**judge_facts, **campaign_facts})
