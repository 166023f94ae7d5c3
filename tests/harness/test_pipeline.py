"""harness.pipeline: run identity, the counterfactual pairing of a mixed batch, and the judging of
a small batch (one evaluation per block, the same verdicts and metrics as the oracles and
metrics computed on their own)."""

import json

import numpy as np
import pytest

import harness.oracles.evaluation as evaluation_module
import harness.pipeline as pipeline
from harness.metrics import compute_metrics
from harness.oracles import default_oracle_config, evaluate_all, run_passed
from harness.pipeline import (
    BASELINE_NAVIGATOR, HarnessContext, classify_targets, evaluate_batch, judge, judge_oracles, primary_encounter,
    run_id, simulate_with_counterfactual,
)
from mvff.fuzzy.rulebase import load_rule_base
from mvff.scenario_io import scenario_from_dict
from mvff.sim import SimContext, simulate


def head_on(navigator: str = "mvff", *, id: str = "pipe-head-on", lateral_nm: float = 0.3, seed: int = 0):
    return scenario_from_dict({
        "id": id, "duration_min": 30.0, "seed": seed,
        "own_ship": {"north_nm": 0.0, "east_nm": 0.0, "heading_deg": 0.0, "speed_kn": 15.0,
                     "waypoints": [{"north_nm": 12.0, "east_nm": 0.0}], "navigator": {"kind": navigator}},
        "obstacles": [{"id": "ho", "kind": "moving", "north_nm": 10.0, "east_nm": lateral_nm,
                       "course_deg": 180.0, "speed_kn": 15.0}],
    })


def crossing(navigator: str = "mvff"):
    return scenario_from_dict({
        "id": "pipe-crossing", "duration_min": 30.0,
        "own_ship": {"north_nm": 0.0, "east_nm": 0.0, "heading_deg": 0.0, "speed_kn": 15.0,
                     "waypoints": [{"north_nm": 12.0, "east_nm": 0.0}], "navigator": {"kind": navigator}},
        "obstacles": [{"id": "cr", "kind": "moving", "north_nm": 5.0, "east_nm": 5.0,
                       "course_deg": 270.0, "speed_kn": 15.0},
                      {"id": "rock", "kind": "static", "north_nm": 8.0, "east_nm": -3.0}],
    })


# ------------------------------------------------------------------------------------ run id


def test_run_id_is_stable_and_names_the_scenario():
    s = head_on()
    rules, profile = load_rule_base("identified").key, default_oracle_config().hash
    rid = run_id(s, rules, profile)
    assert rid == run_id(head_on(), rules, profile)
    scenario_id, _, digest = rid.partition("~")
    assert scenario_id == s.id and len(digest) == 12 and int(digest, 16) >= 0


def test_run_id_changes_with_rule_base_oracle_profile_and_scenario():
    s = head_on()
    rules, profile = load_rule_base("identified").key, default_oracle_config().hash
    base = run_id(s, rules, profile)
    other_rules = load_rule_base("ruspini").key
    other_profile = default_oracle_config().with_changes(min_passing_dist_nm=0.6).hash
    assert other_rules != rules and other_profile != profile
    assert run_id(s, other_rules, profile) != base
    assert run_id(s, rules, other_profile) != base
    assert run_id(head_on(lateral_nm=0.4), rules, profile) != base       # same id, other content
    assert run_id(head_on(seed=1), rules, profile) != base
    assert run_id(head_on("vff"), rules, profile) != base


def test_profile_name_alone_does_not_change_the_run_id():
    # the hash covers the thresholds, not the name (harness.oracles.config)
    renamed = default_oracle_config().with_changes(name="renamed")
    assert renamed.hash == default_oracle_config().hash
    assert run_id(head_on(), "r@1", renamed.hash) == run_id(head_on(), "r@1", default_oracle_config().hash)


def test_batch_run_ids_follow_the_context():
    s = head_on()
    identified = evaluate_batch([s], HarnessContext.for_rule_base("identified"))
    ruspini = evaluate_batch([s], HarnessContext.for_rule_base("ruspini"))
    strict = evaluate_batch([s], HarnessContext.default(default_oracle_config().with_changes(min_passing_dist_nm=0.6)))
    assert identified.run_ids[0] == run_id(s, load_rule_base("identified").key, default_oracle_config().hash)
    assert len({identified.run_ids[0], ruspini.run_ids[0], strict.run_ids[0]}) == 3


# ---------------------------------------------------------------------------- counterfactual


def test_counterfactual_pairs_each_run_with_its_baseline_in_a_mixed_batch():
    scenarios = [head_on("mvff"), head_on(BASELINE_NAVIGATOR.value, id="pipe-tk"), crossing("vff")]
    ctx = SimContext.default()
    traj, cf = simulate_with_counterfactual(scenarios, ctx)
    assert traj.n_scenarios == cf.n_scenarios == 3
    assert [s.id for s in cf.scenarios] == [s.id for s in scenarios]
    assert all(s.own_ship.navigator.kind == BASELINE_NAVIGATOR.value for s in cf.scenarios)
    # the run under test equals the run simulated alone (runs in a batch are independent)
    for i, s in enumerate(scenarios):
        alone = simulate([s], ctx)
        np.testing.assert_array_equal(traj.own_heading_deg[i, :alone.n_steps], alone.own_heading_deg[0])
    # each counterfactual is its scenario steered by the baseline
    for i in (0, 2):
        alone = simulate([scenarios[i].with_navigator(BASELINE_NAVIGATOR)], ctx)
        np.testing.assert_array_equal(cf.own_heading_deg[i, :alone.n_steps], alone.own_heading_deg[0])
    # a baseline run is its own counterfactual: the same row, not a second simulation
    np.testing.assert_array_equal(cf.own_heading_deg[1], traj.own_heading_deg[1])
    np.testing.assert_array_equal(cf.own_north_nm[1], traj.own_north_nm[1])
    assert not np.array_equal(cf.own_heading_deg[0], traj.own_heading_deg[0])   # mvff avoids


def test_a_batch_of_baseline_runs_is_simulated_once():
    tk = [head_on(BASELINE_NAVIGATOR.value), crossing(BASELINE_NAVIGATOR.value)]
    traj, cf = simulate_with_counterfactual(tk, SimContext.default())
    assert traj is cf


# ------------------------------------------------------------------------------------- judge


@pytest.fixture(scope="module")
def small_batch():
    scenarios = [head_on("mvff"), crossing("mvff"), head_on(BASELINE_NAVIGATOR.value, id="pipe-tk")]
    ctx = HarnessContext.default()
    traj, cf = simulate_with_counterfactual(scenarios, ctx.sim)
    return scenarios, ctx, traj, cf


def test_judge_gives_the_verdicts_and_metrics_of_the_oracles_and_metrics_run_alone(small_batch):
    scenarios, ctx, traj, cf = small_batch
    result = judge(traj, ctx, cf)
    encounters = classify_targets(traj, ctx.classification)
    types = np.where(traj.target_present, encounters, "no-risk")
    alone = evaluate_all(traj, types, ctx.oracles, counterfactual=cf)
    assert [[r.to_dict() for r in rs] for rs in result.oracle_results] == [[r.to_dict() for r in rs] for rs in alone]
    metrics = compute_metrics(traj, types, ctx.oracles, counterfactual=cf)
    assert result.metrics.per_run.keys() == metrics.per_run.keys()
    assert result.metrics.per_target.keys() == metrics.per_target.keys()
    for key, values in metrics.per_run.items():
        np.testing.assert_array_equal(result.metrics.per_run[key], values, err_msg=key)
    for key, values in metrics.per_target.items():
        np.testing.assert_array_equal(result.metrics.per_target[key], values, err_msg=key)
    assert result.counterfactual is cf


def test_judge_classifies_identifies_and_summarises_each_run(small_batch):
    scenarios, ctx, traj, cf = small_batch
    result = judge(traj, ctx, cf)
    assert list(result.encounters[0, :1]) == ["head-on"]
    assert list(result.encounters[1]) == ["crossing-give-way", "no-risk"]   # the rock is off the course
    assert result.encounters[0, 1] is None                                  # padding slot
    assert primary_encounter(result.encounters) == ["head-on", "multi", "head-on"]
    assert result.run_ids == [run_id(s, ctx.sim.rule_base_of(s).key, ctx.oracles.hash) for s in scenarios]
    assert result.passed == [run_passed(rs) for rs in result.oracle_results]
    # the baseline never turns: it fails the give-way checks against its own counterfactual
    first = {o["name"]: o for o in result.summary(2)["oracles"]}
    assert first["give-way-starboard-first"]["passed"] is False
    assert result.summary(2)["targets"][0]["first_turn"] == "none"
    rows = result.run_rows()
    assert [r["run_id"] for r in rows] == result.run_ids
    assert all(r["oracles_hash"] == ctx.oracles.hash and r["rule_base"] == "identified" for r in rows)
    assert [t["target_id"] for t in rows[1]["targets"]] == ["cr", "rock"]
    assert rows[0]["passed"] == result.passed[0]


def test_each_block_is_analysed_once_for_oracles_and_metrics(small_batch, monkeypatch):
    _, ctx, traj, cf = small_batch
    calls = []
    real = evaluation_module.analyse

    def counting(*args, **kwargs):
        calls.append(args[0].n_scenarios)
        return real(*args, **kwargs)

    monkeypatch.setattr(evaluation_module, "analyse", counting)
    judge(traj, ctx, cf)
    assert calls == [traj.n_scenarios]


def test_blocks_do_not_change_the_results(small_batch, monkeypatch):
    _, ctx, traj, cf = small_batch
    whole = judge(traj, ctx, cf)
    real_blocks = evaluation_module.evaluation_blocks
    monkeypatch.setattr(pipeline, "evaluation_blocks",
                        lambda *a, **k: real_blocks(*a, **{**k, "block_runs": 1}))
    blocked = judge(traj, ctx, cf)
    assert [[r.to_dict() for r in rs] for rs in blocked.oracle_results] == \
        [[r.to_dict() for r in rs] for rs in whole.oracle_results]
    for key, values in whole.metrics.per_target.items():
        np.testing.assert_array_equal(blocked.metrics.per_target[key], values, err_msg=key)
    # NaN margins compare unequal as floats: compare the rows as text
    assert json.dumps(blocked.run_rows(), sort_keys=True) == json.dumps(whole.run_rows(), sort_keys=True)
    np.testing.assert_array_equal(blocked.cpa.tcpa_min, whole.cpa.tcpa_min)
    np.testing.assert_array_equal(blocked.cpa.dcpa_nm, whole.cpa.dcpa_nm)


def test_judge_oracles_gives_the_encounters_verdicts_and_cpa_of_judge(small_batch):
    """The witness search's lighter judging: the same values as `judge` for what it keeps."""
    _, ctx, traj, cf = small_batch
    full, light = judge(traj, ctx, cf), judge_oracles(traj, ctx, cf)
    assert light.trajectory is traj
    np.testing.assert_array_equal(light.encounters, full.encounters)
    assert [[r.to_dict() for r in rs] for rs in light.oracle_results] == \
        [[r.to_dict() for r in rs] for rs in full.oracle_results]
    assert any(not r.passed for rs in light.oracle_results for r in rs)     # verdicts of both kinds
    np.testing.assert_array_equal(light.cpa.tcpa_min, full.cpa.tcpa_min)
    np.testing.assert_array_equal(light.cpa.dcpa_nm, full.cpa.dcpa_nm)


def test_the_batch_carries_the_cpa_its_oracles_judged_by(small_batch):
    """What storage records (BatchResult.cpa) is the analysis's CPA, over ground, NaN where a
    slot is padding or a run has ended."""
    from harness.oracles.analysis import analyse

    _, ctx, traj, cf = small_batch
    result = judge(traj, ctx, cf)
    analysis = analyse(traj, ctx.oracles, cf)
    np.testing.assert_array_equal(result.cpa.tcpa_min, analysis.tcpa_min)
    np.testing.assert_array_equal(result.cpa.dcpa_nm, analysis.dcpa_nm)
    valid = traj.target_present[:, :, None] & traj.active()[:, None, :]
    assert result.cpa.dcpa_nm.shape == valid.shape
    assert np.isfinite(result.cpa.dcpa_nm[valid]).all() and np.isnan(result.cpa.dcpa_nm[~valid]).all()
