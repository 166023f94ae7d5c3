"""The benchmark functions at tiny sizes: the structure of what they return (no timing checks)."""

import numpy as np
import pytest

from benchmarks.__main__ import agreement_failures, render
from benchmarks.campaign import resolve_runner, run_campaign_section
from benchmarks.config import BenchConfig, CampaignConfig, FuzzyConfig, SimCase, SimulatorConfig
from benchmarks.fuzzy import run_fuzzy
from benchmarks.results import EXTRAPOLATED_MARK, Engine, Measure, Row, Section, machine_info, markdown_table
from benchmarks.simulator import head_on_scenarios, run_simulator

pytestmark = pytest.mark.slow  # slow tier: benchmark sections in child processes

TINY_FUZZY = dict(batch_sizes=(1, 10), simpful_evals=3, breakpoint_grid=False, operator_check_points=2,
                  repeat_s=0.001, repeats=1)


def test_fuzzy_rows_for_each_controller_and_batch_size():
    pytest.importorskip("simpful")
    section = run_fuzzy(FuzzyConfig(libraries=(Engine.SIMPFUL,), **TINY_FUZZY))
    assert [(r.benchmark.split(" (")[0], r.size) for r in section.rows] == [
        ("fuzzy: collision avoidance", 1), ("fuzzy: collision avoidance", 10),
        ("fuzzy: track keeping alpha+beta", 1), ("fuzzy: track keeping alpha+beta", 10)]
    for row in section.rows:
        assert set(row.measures) == {Engine.MVFF, Engine.SIMPFUL}
        assert row.unit == "evals/s" and all(m.value > 0 for m in row.measures.values())
        assert not row.measures[Engine.MVFF].extrapolated
        # simpful was timed on 3 evaluations: the batch of 10 is extrapolated, the batch of 1 is not
        assert row.measures[Engine.SIMPFUL].extrapolated == (row.size > 3)
    for key in ("random_max_abs", "breakpoints_max_abs", "and_is_min_max_abs", "weighted_average_max_abs"):
        assert section.facts[f"collision.simpful.{key}"] < 1e-9
    assert not agreement_failures([section])
    assert any("simpful" in line for line in section.details)


def test_fuzzy_without_libraries_measures_mvff_alone():
    section = run_fuzzy(FuzzyConfig(libraries=(), **TINY_FUZZY))
    assert all(set(r.measures) == {Engine.MVFF} for r in section.rows)
    assert section.facts == {}


def test_simulator_counts_inner_steps_and_profiles():
    cfg = SimulatorConfig(cases=(SimCase(1, 0.3), SimCase(3, 0.2)), profile_scenarios=3, profile_top=4,
                          memory_scenarios=3, repeat_s=0.001, repeats=1)
    section = run_simulator(cfg)
    assert [r.size for r in section.rows] == [1, 3]
    # 0.3 min at dt 0.1: 4 samples, 3 integrated guidance steps, 10 inner steps each
    assert section.facts["sim.1.ship_steps"] == 1 * 3 * 10
    assert section.facts["sim.3.ship_steps"] == 3 * 2 * 10
    assert section.facts["sim.3.peak_traced_bytes"] > 0
    profile = [line for line in section.details if line.startswith("  ")]
    assert len(profile) == 4 + 1 and "cumulative shares" in profile[-1]
    assert all(r.measures[Engine.MVFF].value > 0 for r in section.rows)


def test_head_on_scenarios_cycle_a_small_pool_of_distinct_encounters():
    scenarios = head_on_scenarios(20, 1.0)
    assert len(scenarios) == 20 and len({s.obstacles[0].east_nm for s in scenarios}) > 1
    assert all(s.obstacles[0].course_deg == 180.0 and s.own_ship.heading_deg == 0.0 for s in scenarios)


def test_campaign_section_reports_a_missing_runner():
    section = run_campaign_section(CampaignConfig(runner="no_such_module_for_bench:run"))
    assert not section.available and "no_such_module_for_bench" in section.reason
    assert "not available: " in markdown_table([section])
    func, reason = resolve_runner("benchmarks.results:no_such_function")
    assert func is None and "no_such_function" in reason


def test_campaign_section_times_a_runner_in_child_processes():
    cfg = CampaignConfig(runner="bench_campaign_fake:run", encounters=6, workers=(1, 2), memory_encounters=(3, 6),
                         navigators=("mvff", "vff"))
    section = run_campaign_section(cfg)
    assert section.available, section.reason
    assert [(r.benchmark, r.size, r.unit) for r in section.rows] == [
        ("campaign: 1 worker(s)", 6, "encounters/s"), ("campaign: 2 worker(s)", 6, "encounters/s"),
        ("campaign: peak memory, 1 worker", 3, "MiB peak RSS"), ("campaign: peak memory, 1 worker", 6, "MiB peak RSS")]
    assert "12 runs" in section.rows[0].note
    assert all(r.measures[Engine.MVFF].value > 0 for r in section.rows)


def test_table_has_ratio_columns_and_marks_extrapolation():
    row = Row("bench", 1000, "evals/s", {Engine.MVFF: Measure(2e6, 1000),
                                         Engine.SIMPFUL: Measure(100.0, 10, extrapolated=True)})
    table = markdown_table([Section("s", (row,)), Section("gone", available=False, reason="because")])
    lines = table.splitlines()
    assert lines[0].count("|") == lines[1].count("|") == lines[2].count("|")
    cells = [c.strip() for c in lines[2].strip("|").split("|")]
    assert cells[:5] == ["bench", "1,000", "evals/s", "2,000,000", f"100{EXTRAPOLATED_MARK}"]
    assert cells[6] == "—" and cells[7] == "—"  # sbmpc and colregs columns
    assert cells[8] == "20,000×" and cells[9] == "—" and cells[10] == "—" and cells[11] == "—"
    assert "not available: because" in table and EXTRAPOLATED_MARK + " timed on fewer" in table
    report = render([Section("s", (row,), details=("a detail",))], "quick", 1.0, machine_info())
    assert "numpy" in report and "a detail" in report and report.count("| bench |") == 1


def test_agreement_failures_flag_a_simpful_disagreement():
    bad = Section("fuzzy", facts={"collision.simpful.random_max_abs": 1e-3, "collision.skfuzzy.vs_mvff_max_abs": 5.0})
    assert len(agreement_failures([bad])) == 1


def test_quick_config_is_smaller_than_the_full_one():
    full, quick = BenchConfig(), BenchConfig.quick()
    assert max(quick.fuzzy.batch_sizes) < max(full.fuzzy.batch_sizes)
    assert max(c.scenarios for c in quick.simulator.cases) < max(c.scenarios for c in full.simulator.cases)
    assert full.fuzzy.batch_sizes == (1, 1_000, 1_000_000)
    assert [c.scenarios for c in full.simulator.cases] == [1, 100, 10_000, 100_000]
    assert np.isfinite(quick.simulator.repeat_s)


def test_navigator_section_times_mvff_and_sbmpc_side_by_side():
    from benchmarks.config import NavigatorBenchConfig
    from benchmarks.navigators import run_navigators

    section = run_navigators(NavigatorBenchConfig(batch_sizes=(1, 3), repeat_s=0.001, repeats=1))
    assert [r.size for r in section.rows] == [1, 3]
    for row in section.rows:
        assert set(row.measures) == {Engine.MVFF, Engine.SBMPC, Engine.COLREGS}
        assert all(m.value > 0 for m in row.measures.values())
    assert "mvff ÷ sbmpc" in markdown_table([section]) and "colregs ÷ sbmpc" in markdown_table([section])


def test_evaluation_rows_compare_judging_and_time_a_reference_checkout(tmp_path):
    from benchmarks.evaluation import THIS_TREE, EvaluationBenchConfig, run_evaluation

    cfg = EvaluationBenchConfig(batch_encounters=7, repeats=1, campaign_encounters=7, campaign_repeats=1,
                                ref_tree=THIS_TREE)
    section = run_evaluation(cfg)
    assert section.available, section.reason
    assert [r.benchmark.split(":")[0] for r in section.rows] == ["judge a batch"] * 2 + ["campaign CPU time, 1 worker"] * 2
    assert section.rows[2].measures[Engine.MVFF].timed == 7
    for key in ("evaluation.judge.separate_cpu_s", "evaluation.judge.shared_cpu_s",
                "evaluation.campaign_cpu_s.this checkout", "evaluation.campaign_cpu_s.reference checkout (--ref-tree)"):
        assert section.facts[key] > 0
    bad = run_evaluation(EvaluationBenchConfig(batch_encounters=7, repeats=1, campaign_encounters=7,
                                               campaign_repeats=1, ref_tree=tmp_path))
    assert not bad.available and "expected a checkout" in bad.reason


def test_fuzzy_engines_compare_each_rule_base_and_a_high_overlap_one_with_the_first_windowed_engine():
    from benchmarks.fuzzy_engines import run_fuzzy_engines, wide_overlap
    from mvff.fuzzy import load_rule_base
    from mvff.fuzzy.rulebase import rule_base_names

    assert max(wide_overlap(p).max_firing for p in load_rule_base("ruspini").collision.inputs) == 4
    section = run_fuzzy_engines(FuzzyConfig(batch_sizes=(1, 300), repeat_s=0.0, repeats=1))
    names = {r.benchmark.split(", ")[1].split(" (")[0] for r in section.rows}
    assert names == set(rule_base_names()) | {"overlap-4"} and {r.size for r in section.rows} == {1, 300}
    for name in names:
        assert section.facts[f"engines.{name}.v1_vs_windowed_max_abs"] == 0.0
        assert section.facts[f"engines.{name}.v2_vs_windowed_identical"] == 1.0
        assert section.facts[f"engines.{name}.compiled_vs_windowed_identical"] == 1.0
        assert section.facts[f"engines.{name}.dense_vs_windowed_max_abs"] < 1e-9
    assert all("x the numpy engine" in r.note for r in section.rows)
