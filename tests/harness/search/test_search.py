"""mvff search: seeded and deterministic for any worker count, stored like a campaign, and its
objective orders runs as harness.severity does."""

from __future__ import annotations

import json
import math

import pandas as pd
import pytest

from harness.oracles import OracleName
from harness.search import SearchConfig, objective_value, run_search
from harness.search.runner import SEARCH_JSON, TRIALS_PARQUET
from harness.severity import run_severity
from mvff.errors import InputError


def _config(**kw):
    base = dict(navigators=("mvff", "vff"), budget=12, population=6, seed=3)
    return SearchConfig(**{**base, **kw})


def _table(result):
    return [(t.navigator, t.number, t.kind, json.dumps(t.params, sort_keys=True), t.summary.run_id, t.objective,
             t.failed_oracles) for t in result.trials]


@pytest.fixture(scope="module")
def one_worker(tmp_path_factory):
    return run_search(_config(out=tmp_path_factory.mktemp("w1")))


def test_same_search_seed_and_budget_give_identical_results_with_1_and_2_workers(one_worker, tmp_path):
    two = run_search(_config(workers=2, out=tmp_path))
    assert _table(two) == _table(one_worker)
    assert two.fingerprint() == one_worker.fingerprint()
    # The stored trials and runs agree too (the same run ids, the same rows of trials.parquet).
    a = pd.read_parquet(one_worker.config.out / TRIALS_PARQUET)
    b = pd.read_parquet(tmp_path / TRIALS_PARQUET)
    pd.testing.assert_frame_equal(a, b)
    assert json.loads((tmp_path / SEARCH_JSON).read_text())["fingerprint"] == one_worker.fingerprint()


def test_another_seed_searches_elsewhere(one_worker):
    other = run_search(_config(seed=4))
    assert other.fingerprint() != one_worker.fingerprint()


def test_budget_generations_and_storage(one_worker):
    cfg = one_worker.config
    assert cfg.n_generations == 2
    for nav in cfg.navigators:
        trials = one_worker.of(nav)
        assert len(trials) == cfg.budget
        assert [t.generation for t in trials] == [0] * 6 + [1] * 6
        assert all(t.kind in cfg.kinds for t in trials)
    # Every run is stored under the search's campaign name, once.
    from harness.storage import query

    stored = query(cfg.out / "dataset", "SELECT run_id, navigator FROM runs")
    assert len(stored) >= 2 * cfg.budget
    assert {t.summary.run_id for t in one_worker.trials} <= set(stored["run_id"])
    assert (cfg.out / "failure_map.svg").exists() is False   # the command draws the map, not run_search


def test_rerun_stores_no_run_twice(one_worker):
    again = run_search(one_worker.config)
    assert again.fingerprint() == one_worker.fingerprint()
    assert again.runs_written == 0 and again.runs_skipped >= 2 * one_worker.config.budget


def _result(name, passed, margin, threshold, actual=0.0, applicable=True):
    return {"name": name, "passed": passed, "margin": margin, "threshold": threshold, "actual": actual,
            "applicable": applicable, "units": "nm", "target": "t1"}


def test_severity_objective_orders_runs_like_severity_keys():
    runs = [
        [_result("no-collision", False, -0.09, 0.1, 0.01)],                  # collision
        [_result("no-collision", False, -0.01, 0.1, 0.09)],                  # milder collision
        [_result("no-collision", True, 0.05, 0.1, 0.15)],                    # near miss
        [_result("min-passing-distance", False, -0.3, 0.5, 0.2)],            # failed oracle
        [_result("action-early", False, -2.0, 6.0, 4.0)],
        [_result("no-collision", True, 2.0, 0.1, 2.1)],                      # passed widely
    ]
    keys = [run_severity(r).key for r in runs]
    values = [objective_value("severity", r) for r in runs]
    order_by_key = sorted(range(len(runs)), key=lambda i: keys[i])
    order_by_value = sorted(range(len(runs)), key=lambda i: values[i])
    assert order_by_key == order_by_value
    assert values == sorted(values)


def test_oracle_objective_is_the_oracle_margin_and_not_applicable_scores_one():
    r = [_result("min-passing-distance", False, -0.25, 0.5), _result("no-collision", True, 1.0, 0.1)]
    assert objective_value(OracleName.MIN_PASSING_DISTANCE.value, r) == pytest.approx(math.tanh(-0.5))
    assert objective_value(OracleName.EARLY_ACTION.value, r) == 1.0
    assert objective_value(OracleName.MIN_PASSING_DISTANCE.value,
                           [_result("min-passing-distance", False, -0.25, 0.5, applicable=False)]) == 1.0


@pytest.mark.parametrize("bad", [dict(budget=0), dict(objective="no-such-oracle"), dict(sampler="cma"),
                                 dict(navigators=()), dict(kinds=("head-on", "head-on")), dict(population=-1)])
def test_bad_configuration_is_an_input_error(bad):
    with pytest.raises(InputError):
        _config(**bad)


def test_command_stores_trials_and_map_and_exit_codes(tmp_path, capsys):
    from harness.cli import main

    out = tmp_path / "s"
    code = main(["search", "--navigator", "track-keeping", "--budget", "4", "--population", "2",
                 "--types", "crossing-give-way", "--out", str(out)])
    printed = capsys.readouterr().out
    # track keeping never gives way: every crossing-give-way run fails, so exit 1
    assert code == 1 and "track-keeping: 4 of 4 run(s) failed" in printed
    assert (out / "failure_map.svg").read_text().startswith("<?xml")
    assert len(pd.read_parquet(out / TRIALS_PARQUET)) == 4
    assert main(["search", "--navigator", "mvff", "--budget", "4", "--objective", "nope"]) == 2
    assert main(["borders", "--navigator", "mvff", "--per-side", "0"]) == 2


def test_dask_local_cluster_gives_the_same_search(one_worker, tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        result = run_search(_config(scheduler=cluster.scheduler_address, out=tmp_path))
    assert _table(result) == _table(one_worker)
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / TRIALS_PARQUET),
                                  pd.read_parquet(one_worker.config.out / TRIALS_PARQUET))
